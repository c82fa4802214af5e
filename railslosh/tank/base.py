"""Tank-geometry interface: liquid regions below a plane, fill <-> height, grid fractions.

Tank frame (docs/conventions.md): x forward, y right, z DOWN, origin at the shell centre.
The liquid under effective gravity g_hat (unit vector) with free-surface level ``level``
is {r inside the tank : g_hat . r >= level}; at rest g_hat = (0, 0, 1) and the liquid is
the part with z >= level (below the plane, since z points down).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

REST = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Region:
    """Mass properties (per unit density) of a region of liquid.

    volume: m^3; centroid: (3,) m, tank frame; second_moment: (3, 3) m^5,
    int (|r-c|^2 I - (r-c)(r-c)^T) dV about the centroid (the inertia tensor per unit density).
    """

    volume: float
    centroid: np.ndarray
    second_moment: np.ndarray

    @staticmethod
    def from_raw(
        volume: float, first: np.ndarray, raw2: np.ndarray, fallback: np.ndarray
    ) -> Region:
        """Region from V, int r dV and int r r^T dV about the origin (J = tr(S_c) I - S_c,
        S_c = S - V c c^T). ``fallback`` is the centroid reported for an empty region."""
        if volume <= 0.0:
            return Region(0.0, np.asarray(fallback, float).copy(), np.zeros((3, 3)))
        c = np.asarray(first, float) / volume
        sc = np.asarray(raw2, float) - volume * np.outer(c, c)
        sc = 0.5 * (sc + sc.T)
        return Region(float(volume), c, np.trace(sc) * np.eye(3) - sc)


@dataclass(frozen=True)
class Opening:
    """A baffle plate between two compartments and its opening (tank frame).

    baffle: index in TankConfig.baffles; x: plate mid-plane, m; thickness: m;
    kind: 'none' | 'circle' | 'segment'; size: circle radius or segment height above the
    shell bottom, m; area: open area, m^2; rear / front: indices of the compartments on
    the -x / +x side. ``points`` (M, 3): the opening's edge sampled in its mid-plane (empty
    for 'none'); ``arc`` (radius, t0, t1): the circular part of the edge, angle t from +y
    towards +z; both give :meth:`deepest` / :meth:`shallowest` exactly.
    """

    baffle: int
    x: float
    thickness: float
    kind: str
    size: float
    area: float
    rear: int
    front: int
    points: np.ndarray = field(repr=False)
    arc: tuple[float, float, float] | None = None

    def _extreme(self, g: np.ndarray, sign: float) -> float:
        vals = sign * (self.points @ g)
        best = float(np.max(vals))
        if self.arc is not None:  # exact extreme on the circular part of the edge
            r, t0, t1 = self.arc
            s = np.hypot(g[1], g[2])
            if s > 0:
                t = np.arctan2(sign * g[2], sign * g[1])
                t = t0 + np.mod(t - t0, 2 * np.pi)
                if t <= t1:
                    best = max(best, sign * g[0] * self.x + s * r)
        return sign * best

    def deepest(self, g_hat: np.ndarray) -> float:
        """max of g_hat . r over the opening (-inf if closed). Liquid on one side of the
        baffle reaches the opening iff its level < deepest(g_hat) (liquid: g.r >= level)."""
        if self.points.size == 0:
            return -np.inf
        return self._extreme(np.asarray(g_hat, float), 1.0)

    def shallowest(self, g_hat: np.ndarray) -> float:
        """min of g_hat . r over the opening (+inf if closed): at a level below this the
        whole opening is submerged."""
        if self.points.size == 0:
            return np.inf
        return self._extreme(np.asarray(g_hat, float), -1.0)


@dataclass(frozen=True)
class Compartment:
    """A part of the tank between consecutive baffles (or a head), as a tank of its own.

    index: position from the rear (-x) end; x_lo, x_hi: its extent along x, m;
    shape: a TankShape for this compartment alone (region_below, level_for_volume, ...);
    openings: the Opening objects of the baffles bounding it (0, 1 or 2).
    """

    index: int
    x_lo: float
    x_hi: float
    shape: TankShape
    openings: tuple[Opening, ...]

    @property
    def volume(self) -> float:
        """Internal volume of the compartment, m^3."""
        return self.shape.volume


class TankShape(ABC):
    """Internal space of a tank in the tank frame (x forward, y right, z down)."""

    # ------------------------------------------------------------------ abstract

    @property
    @abstractmethod
    def volume(self) -> float:
        """Total internal volume, m^3."""

    @abstractmethod
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """lo (3,), hi (3,) of the internal space, m."""

    @abstractmethod
    def contains(self, p: np.ndarray) -> np.ndarray:
        """p (N, 3) -> bool (N,): inside the internal space (baffle plates excluded)."""

    @abstractmethod
    def signed_distance(self, p: np.ndarray) -> np.ndarray:
        """p (N, 3) -> (N,) signed distance to the wall, m, negative inside."""

    @abstractmethod
    def region_below(self, g_hat: np.ndarray, level: float) -> Region:
        """The liquid {r inside : g_hat . r >= level} (one free surface, all compartments)."""

    @abstractmethod
    def support(self, g_hat: np.ndarray) -> float:
        """max of g_hat . r over the internal space (the deepest point along g_hat)."""

    @abstractmethod
    def cell_fractions(
        self, lo: np.ndarray, dx: np.ndarray | float, shape: tuple[int, int, int]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Open volume fraction of each cell and open area fraction of each face.

        Cell (i, j, k) spans lo + [i, i+1] dx[0] (and likewise in y, z). Returns
        vol (nx, ny, nz), ax (nx+1, ny, nz), ay (nx, ny+1, nz), az (nx, ny, nz+1).
        """

    @abstractmethod
    def compartments(self) -> list[Compartment]:
        """The liquid compartments separated by baffles, rear (-x) to front (+x)."""

    # ------------------------------------------------------------------ generic

    def level_range(self, g_hat: np.ndarray) -> tuple[float, float]:
        """(full, empty): levels at which region_below is the whole tank / empty."""
        g = _unit(g_hat)
        return -self.support(-g), self.support(g)

    def _volume_below(self, g_hat: np.ndarray, level: float) -> float:
        return self.region_below(g_hat, level).volume

    def level_for_volume(self, g_hat: np.ndarray, volume: float) -> float:
        """The level d with region_below(g_hat, d).volume == volume (Brent's method on
        the monotone V(d); relative tolerance ~1e-13 of the tank size)."""
        g = _unit(g_hat)
        vt = self.volume
        full, empty = self.level_range(g)
        if not (-1e-12 * vt <= volume <= vt * (1 + 1e-12)):
            raise ValueError(f"volume {volume} outside [0, {vt}]")
        if volume <= 0.0:
            return empty
        if volume >= vt:
            return full
        scale = max(empty - full, 1e-300)
        return float(
            brentq(
                lambda d: self._volume_below(g, d) - volume,
                full,
                empty,
                xtol=1e-15 * scale,
                rtol=4 * np.finfo(float).eps,
                maxiter=200,
            )
        )

    def height_for_fill(self, fill: float) -> float:
        """Depth at rest above the lowest internal point (max z) holding fill * volume, m."""
        level = self.level_for_volume(REST, fill * self.volume)
        return float(self.bounds()[1][2] - level)

    def fill_for_height(self, h: float) -> float:
        """Fill fraction of the liquid at rest with depth h above the lowest point."""
        zmax = self.bounds()[1][2]
        return self._volume_below(REST, zmax - h) / self.volume

    def liquid_at_rest(self, fill: float) -> Region:
        """The liquid region at rest (g_hat = (0, 0, 1)) for the given fill fraction."""
        return self.region_below(REST, self.level_for_volume(REST, fill * self.volume))


def _unit(g: np.ndarray) -> np.ndarray:
    g = np.asarray(g, float).reshape(3)
    n = np.linalg.norm(g)
    if not n > 0:
        raise ValueError("g_hat must be a non-zero vector")
    return g / n


def unit(g: np.ndarray) -> np.ndarray:
    """g / |g| as a float (3,) array."""
    return _unit(g)
