"""Tanks described by their cross-sections along x (shared by the cylinder and the box).

Every cross-section is ``disc(rho(x)) ∩ rectangle`` in the (y, z) plane: the cylinder's
shell is a disc (rectangle unbounded), the box's a rectangle (rho = inf); the plate of a
thick baffle leaves only its opening (a smaller disc, a disc clipped at z >= z_c, or a
clipped rectangle). The internal space is a sequence of x-pieces, each with one such
section (constant, or with rho(x) varying smoothly on the piece: dished heads).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from .base import Compartment, Opening, TankShape
from .heads import conic_rho
from .sections import chord_overlap, cos_map_rule, disc_quadrant_area, disc_rect_area

HEAD_NODES = 6  # cos-mapped Gauss nodes per (head piece ∩ grid column) in cell_fractions


@dataclass(frozen=True)
class Piece:
    """x0 <= x <= x1 with section disc(rho) ∩ [ylo, yhi] x [zlo, zhi] (rho may be inf).

    conic (a, B, C, x_c), if given, makes the radius vary on the piece (dished heads):
    rho(x) = a + sqrt(B - C (x - x_c)^2), concave; rho is then its maximum.
    """

    x0: float
    x1: float
    rho: float
    rect: tuple[float, float, float, float]
    conic: tuple[float, float, float, float] | None = None

    @property
    def rho_fn(self) -> Callable[[np.ndarray], np.ndarray] | None:
        if self.conic is None:
            return None
        return lambda x: conic_rho(self.conic, x)

    def radius(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, float)
        if self.conic is None:
            return np.full(x.shape, self.rho)
        return conic_rho(self.conic, x)

    def area(self, x: np.ndarray) -> np.ndarray:
        ylo, yhi, zlo, zhi = self.rect
        return disc_rect_area(self.radius(x), ylo, yhi, zlo, zhi)


@dataclass(frozen=True)
class Plate:
    """A baffle plate: mid-plane x, thickness, opening section disc(rho) ∩ rect (shell
    section already intersected), opening kind and size as configured."""

    index: int
    x: float
    thickness: float
    kind: str
    size: float
    rho: float
    rect: tuple[float, float, float, float]
    boundary: np.ndarray  # (M, 2) (y, z) points on the opening's edge
    arc: tuple[float, float, float] | None = None  # circular part of the edge (r, t0, t1)


def clip_rect(a: tuple, b: tuple) -> tuple[float, float, float, float]:
    """Intersection of two (ylo, yhi, zlo, zhi) rectangles."""
    return (max(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), min(a[3], b[3]))


class SectionedTank(TankShape):
    """Common machinery: pieces along x, thick-plate carving, contains, cell fractions,
    compartments. Subclasses provide region_below, support, signed_distance."""

    def __init__(self, pieces: list[Piece], plates: list[Plate], x_clip: tuple | None = None):
        self.plates = sorted(plates, key=lambda p: p.x)
        pcs = carve_plates(pieces, self.plates)
        if x_clip is not None:
            pcs = clip_pieces(pcs, *x_clip)
        self.pieces = pcs
        self.x_clip = x_clip

    # ------------------------------------------------------------------ geometry

    @property
    def volume(self) -> float:
        if not hasattr(self, "_volume"):
            tot = 0.0
            for pc in self.pieces:
                if pc.rho_fn is None:
                    tot += float(pc.area(np.array([pc.x0]))[0]) * (pc.x1 - pc.x0)
                else:
                    x, w = cos_map_rule(pc.x0, pc.x1, 48)
                    tot += float(np.sum(w * pc.area(x)))
            self._volume = tot
        return self._volume

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        x0 = min(p.x0 for p in self.pieces)
        x1 = max(p.x1 for p in self.pieces)
        r = max(min(p.rho, max(abs(v) for v in p.rect)) for p in self.pieces)
        ylo = max(min(p.rect[0] for p in self.pieces), -r)
        yhi = min(max(p.rect[1] for p in self.pieces), r)
        zlo = max(min(p.rect[2] for p in self.pieces), -r)
        zhi = min(max(p.rect[3] for p in self.pieces), r)
        return np.array([x0, ylo, zlo]), np.array([x1, yhi, zhi])

    def section_at(self, x: np.ndarray, side: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(rho (N,), rect (N, 4)) of the section at x (empty: rho = 0). side = -1 / +1 picks
        the piece just below / above x at a piece boundary; 0 the intersection of both."""
        x = np.asarray(x, float)
        if side == 0:
            r1, q1 = self.section_at(x, -1)
            r2, q2 = self.section_at(x, +1)
            rect = np.stack(
                [
                    np.maximum(q1[:, 0], q2[:, 0]),
                    np.minimum(q1[:, 1], q2[:, 1]),
                    np.maximum(q1[:, 2], q2[:, 2]),
                    np.minimum(q1[:, 3], q2[:, 3]),
                ],
                axis=1,
            )
            return np.minimum(r1, r2), rect
        rho = np.zeros(x.shape)
        rect = np.zeros(x.shape + (4,))
        for pc in self.pieces:
            m = (x > pc.x0) & (x <= pc.x1) if side < 0 else (x >= pc.x0) & (x < pc.x1)
            if np.any(m):
                rho[m] = pc.radius(np.clip(x[m], pc.x0, pc.x1))
                rect[m] = pc.rect
        return rho, rect

    def contains(self, p: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(np.asarray(p, float))
        out = np.zeros(len(p), bool)
        for pc in self.pieces:
            m = (p[:, 0] >= pc.x0) & (p[:, 0] <= pc.x1)
            if not np.any(m):
                continue
            q = p[m]
            r = pc.radius(q[:, 0])
            ylo, yhi, zlo, zhi = pc.rect
            ok = (q[:, 1] ** 2 + q[:, 2] ** 2 <= r * r) | ~np.isfinite(r)
            ok &= (q[:, 1] >= ylo) & (q[:, 1] <= yhi) & (q[:, 2] >= zlo) & (q[:, 2] <= zhi)
            out[m] |= ok
        return out

    # ------------------------------------------------------------------ grid

    def cell_fractions(self, lo, dx, shape):
        """Open volume / face-area fractions of a Cartesian grid (see TankShape).

        Per grid column the x-integral of the section is exact for constant sections (shell,
        box, thick-plate slabs) and uses HEAD_NODES cos-mapped Gauss nodes on dished heads;
        the (y, z) part is the exact disc ∩ rectangle area / chord length. x-faces take
        the intersection of the sections on both sides (a face on a flat head is closed);
        a baffle plate closes its face(s) except for the opening.
        """
        lo = np.asarray(lo, float).reshape(3)
        d = np.broadcast_to(np.asarray(dx, float), (3,)).astype(float)
        nx, ny, nz = (int(n) for n in shape)
        xf = lo[0] + d[0] * np.arange(nx + 1)
        yf = lo[1] + d[1] * np.arange(ny + 1)
        zf = lo[2] + d[2] * np.arange(nz + 1)

        cols, wts, rhos, rects = self._column_samples(xf)
        vol = np.zeros((nx, ny, nz))
        ay = np.zeros((nx, ny + 1, nz))
        az = np.zeros((nx, ny, nz + 1))
        if len(cols):
            # distinct sections once (the shell of a flat cylinder is one section)
            key = np.column_stack([rhos, rects])
            ukey, inv = np.unique(key, axis=0, return_inverse=True)
            inv = inv.ravel()
            urho, urect = ukey[:, 0], ukey[:, 1:]
            yc = np.clip(yf[None, :], urect[:, 0:1], urect[:, 1:2])  # (U, ny+1)
            zc = np.clip(zf[None, :], urect[:, 2:3], urect[:, 3:4])  # (U, nz+1)
            r3 = urho[:, None, None]
            area = _node_area(urho, yc, zc)  # exact disc ∩ rectangle areas
            # y-faces: the z-chord at y = yf inside the section (faces on a wall: closed)
            yin = (yf[None, :] > urect[:, 0:1]) & (yf[None, :] < urect[:, 1:2])
            ly = chord_overlap(r3, yf[None, :, None], zc[:, None, :-1], zc[:, None, 1:])
            ly = ly * yin[:, :, None]
            zin = (zf[None, :] > urect[:, 2:3]) & (zf[None, :] < urect[:, 3:4])
            lz = chord_overlap(r3, zf[None, None, :], yc[:, :-1, None], yc[:, 1:, None])
            lz = lz * zin[:, None, :]
            starts = np.flatnonzero(np.r_[True, cols[1:] != cols[:-1]])
            ucol = cols[starts]
            for out, arr, scale in (
                (vol, area, d[0] * d[1] * d[2]),
                (ay, ly, d[0] * d[2]),
                (az, lz, d[0] * d[1]),
            ):
                if len(ukey) == 1:
                    wsum = np.add.reduceat(wts, starts)
                    out[ucol] = wsum[:, None, None] * (arr[0] / scale)[None]
                else:
                    out[ucol] = (
                        np.add.reduceat(wts[:, None, None] * arr[inv], starts, axis=0) / scale
                    )

        # x-faces: intersection of the sections on both sides of the face
        rho_f, rect_f = self.section_at(xf, 0)
        rho_f = rho_f.copy()
        rect_f = rect_f.copy()
        for pl in self.plates:
            half = 0.5 * pl.thickness
            inside = np.flatnonzero((xf > pl.x - half) & (xf < pl.x + half))
            if inside.size == 0:
                i = int(np.rint((pl.x - lo[0]) / d[0]))
                inside = np.array([i]) if 0 <= i <= nx else np.array([], int)
            for i in inside:
                rho_f[i] = min(rho_f[i], pl.rho)
                rect_f[i] = clip_rect(tuple(rect_f[i]), pl.rect)
        ukey, inv = np.unique(np.column_stack([rho_f, rect_f]), axis=0, return_inverse=True)
        yc = np.clip(yf[None, :], ukey[:, 1:2], ukey[:, 2:3])
        zc = np.clip(zf[None, :], ukey[:, 3:4], ukey[:, 4:5])
        ax = (_node_area(ukey[:, 0], yc, zc) / (d[1] * d[2]))[inv.ravel()]
        return (
            np.clip(vol, 0.0, 1.0),
            np.clip(ax, 0.0, 1.0),
            np.clip(ay, 0.0, 1.0),
            np.clip(az, 0.0, 1.0),
        )

    def _column_samples(self, xf: np.ndarray):
        """x-samples (column index, weight, rho, rect) integrating each piece over each
        grid column [xf[i], xf[i+1]]."""
        cols, wts, rhos, rects = [], [], [], []
        nx = len(xf) - 1
        for pc in self.pieces:
            i0 = max(int(np.searchsorted(xf, pc.x0, side="right")) - 1, 0)
            i1 = min(int(np.searchsorted(xf, pc.x1, side="left")), nx)
            if i1 <= i0:
                continue
            ii = np.arange(i0, i1)
            a = np.maximum(xf[ii], pc.x0)
            b = np.minimum(xf[ii + 1], pc.x1)
            ok = b > a
            ii, a, b = ii[ok], a[ok], b[ok]
            if pc.rho_fn is None:
                cols.append(ii)
                wts.append(b - a)
                rhos.append(np.full(ii.shape, pc.rho))
                rects.append(np.tile(pc.rect, (len(ii), 1)))
            else:
                x, w = cos_map_rule(a, b, HEAD_NODES)
                cols.append(np.repeat(ii, HEAD_NODES))
                wts.append(w.ravel())
                rhos.append(pc.radius(x.ravel()))
                rects.append(np.tile(pc.rect, (x.size, 1)))
        if not cols:
            return np.zeros(0, int), np.zeros(0), np.zeros(0), np.zeros((0, 4))
        cols_a = np.concatenate(cols)
        order = np.argsort(cols_a, kind="stable")
        return (
            cols_a[order],
            np.concatenate(wts)[order],
            np.concatenate(rhos)[order],
            np.concatenate(rects)[order],
        )

    # ------------------------------------------------------------------ compartments

    def _sub_tank(self, x_lo: float, x_hi: float) -> TankShape:
        """This tank restricted to x_lo <= x <= x_hi (its plates removed)."""
        raise NotImplementedError

    def compartments(self) -> list[Compartment]:
        """Compartments between consecutive plates (rear to front); see docs/tank.md.

        Each is a tank of its own (``shape``) from the rear face of one plate to the front
        face of the previous one; ``openings`` describe the plates that bound it.
        """
        lo, hi = self.bounds()
        edges = [(lo[0], None)]
        for pl in self.plates:
            edges.append((pl.x, pl))
        edges.append((hi[0], None))
        openings = []
        for k, pl in enumerate(self.plates):
            pts = (
                np.column_stack([np.full(len(pl.boundary), pl.x), pl.boundary])
                if pl.boundary.size
                else np.zeros((0, 3))
            )
            area = float(disc_rect_area(pl.rho, *pl.rect)) if pl.kind != "none" else 0.0
            openings.append(
                Opening(
                    pl.index,
                    pl.x,
                    pl.thickness,
                    pl.kind,
                    pl.size,
                    area,
                    k,
                    k + 1,
                    pts,
                    pl.arc,
                )
            )
        out = []
        for k in range(len(edges) - 1):
            (xa, pa), (xb, pb) = edges[k], edges[k + 1]
            xa = xa + (0.5 * pa.thickness if pa is not None else 0.0)
            xb = xb - (0.5 * pb.thickness if pb is not None else 0.0)
            ops = tuple(o for o in openings if o.rear == k or o.front == k)
            out.append(Compartment(k, float(xa), float(xb), self._sub_tank(xa, xb), ops))
        return out


def _node_area(rho: np.ndarray, yc: np.ndarray, zc: np.ndarray) -> np.ndarray:
    """Areas (S, ny, nz) of disc(rho[s]) ∩ cell rectangles whose corners are the clipped
    node coordinates yc (S, ny+1), zc (S, nz+1): inclusion-exclusion of the quadrant
    areas G evaluated once per node; rho = inf: plain rectangle areas."""
    S = len(rho)
    out = np.empty((S, yc.shape[1] - 1, zc.shape[1] - 1))
    fin = np.isfinite(rho)
    if np.any(~fin):
        out[~fin] = np.diff(yc[~fin], axis=1)[:, :, None] * np.diff(zc[~fin], axis=1)[:, None, :]
    if np.any(fin):
        G = disc_quadrant_area(yc[fin][:, :, None], zc[fin][:, None, :], rho[fin][:, None, None])
        out[fin] = np.maximum(G[:, 1:, 1:] - G[:, :-1, 1:] - G[:, 1:, :-1] + G[:, :-1, :-1], 0.0)
    return out


def carve_plates(pieces: list[Piece], plates: list[Plate]) -> list[Piece]:
    """Replace the slab of each thick plate by the plate's opening section."""
    out = list(pieces)
    for pl in plates:
        if pl.thickness <= 0:
            continue
        a, b = pl.x - 0.5 * pl.thickness, pl.x + 0.5 * pl.thickness
        new = []
        for pc in out:
            if pc.x1 <= a or pc.x0 >= b:
                new.append(pc)
                continue
            if pc.x0 < a:
                new.append(replace(pc, x1=a))
            lo_, hi_ = max(pc.x0, a), min(pc.x1, b)
            if pl.kind != "none" and pc.rho_fn is None:
                new.append(Piece(lo_, hi_, min(pc.rho, pl.rho), clip_rect(pc.rect, pl.rect)))
            if pc.x1 > b:
                new.append(replace(pc, x0=b))
        out = new
    return out


def clip_pieces(pieces: list[Piece], xa: float, xb: float) -> list[Piece]:
    """Pieces restricted to [xa, xb]."""
    out = []
    for pc in pieces:
        a, b = max(pc.x0, xa), min(pc.x1, xb)
        if b > a:
            out.append(replace(pc, x0=a, x1=b))
    return out
