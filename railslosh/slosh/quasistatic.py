"""Quasi-static liquid (``slosh.model = "quasi_static"``): the free surface is always the plane
normal to the current effective gravity (Rakheja et al. 1988; Kang et al. 2002, refs 3-4 of
the paper).

At every state the liquid is the region {r : g_hat . r >= level} of the tank (or of each
separate body of liquid, below) with g_hat = g_eff / |g_eff| and ``level`` the one that holds
the liquid's volume (``TankShape.level_for_volume``). The loads are those of that region as a
rigid body, ``rigid_loads(RigidBody(rho V, c, rho J), state)``: F = m (g_eff - alpha x c -
omega x (omega x c)), M = c x F - (J alpha + omega x J omega). Under a steady deceleration a
this is exact: surface angle atan(a / g), force m a, centroid of the tilted liquid.

Baffles: compartments whose openings are submerged at rest (``Opening.deepest(g) > level``)
share one free surface (liquid flows through, quasi-statically); otherwise each keeps the
volume it holds at rest and its own tilted surface. Spilling over a baffle under a strong
tilt is not modelled (``extra['opening_reached']`` = 1 flags it).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import brentq

from ..tank.base import REST, Compartment, Region, TankShape
from .base import (
    Loads,
    RigidBody,
    SloshModel,
    TankMotion,
    TankState,
    g_eff_derivative,
    register,
    rigid_loads,
    without_roll_inertia,
)
from .rigid import frozen_liquid, liquid_body


def combine(regions: list[Region]) -> Region:
    """Union of disjoint regions: volumes add, centroid volume-weighted, inertia per unit
    density by the parallel-axis theorem J = sum J_i + V_i (|d_i|^2 I - d_i d_i^T)."""
    vol = sum(r.volume for r in regions)
    if vol <= 0:
        return Region(0.0, np.zeros(3), np.zeros((3, 3)))
    c = sum(r.volume * r.centroid for r in regions) / vol
    J = np.zeros((3, 3))
    for r in regions:
        d = r.centroid - c
        J += r.second_moment + r.volume * (d @ d * np.eye(3) - np.outer(d, d))
    return Region(float(vol), c, J)


class _Body:
    """One body of liquid: a set of hydraulically connected compartments (or the tank)."""

    def __init__(self, tank: TankShape, comps: list[Compartment] | None, volume: float) -> None:
        self.tank = tank
        self.comps = comps  # None: the whole tank
        self.volume = volume
        self.openings = [] if comps is None else [o for c in comps for o in c.openings]
        self.level = 0.0

    def region(self, g_hat: np.ndarray) -> Region:
        if self.comps is None:
            self.level = self.tank.level_for_volume(g_hat, self.volume)
            return self.tank.region_below(g_hat, self.level)
        if len(self.comps) == 1:
            shape = self.comps[0].shape
            self.level = shape.level_for_volume(g_hat, self.volume)
            return shape.region_below(g_hat, self.level)
        shapes = [c.shape for c in self.comps]
        ranges = [s.level_range(g_hat) for s in shapes]
        lo, hi = min(r[0] for r in ranges), max(r[1] for r in ranges)
        self.level = float(brentq(
            lambda d: sum(s.region_below(g_hat, d).volume for s in shapes) - self.volume,
            lo, hi, xtol=1e-13 * max(hi - lo, 1e-300), rtol=4 * np.finfo(float).eps,
        ))
        return combine([s.region_below(g_hat, self.level) for s in shapes])

    def opening_reached(self, g_hat: np.ndarray, internal: set[int]) -> bool:
        """Whether the free surface reaches an opening to another body."""
        return any(self.level < o.deepest(g_hat) for o in self.openings if o.baffle not in internal)


@register
class QuasiStaticModel(SloshModel):
    """The liquid as the region below the plane normal to g_eff (see the module docstring)."""

    name = "quasi_static"
    extra_outputs = {"surface_angle_x": ("rad", "tilt of the free surface about y (atan2(g_eff,x, g_eff,z))"),
                     "surface_angle_y": ("rad", "tilt of the free surface about x (atan2(g_eff,y, g_eff,z))"),
                     "opening_reached": ("1", "1 when the free surface reaches a baffle opening (not modelled)")}
    exchanges = True

    def __init__(self, frozen: RigidBody, tank: TankShape, fill: float, density: float) -> None:
        super().__init__(frozen)
        self.tank = tank
        self.density = density
        self.fill = fill
        self.no_roll_inertia = False  # set by from_scenario for a tank of revolution about x
        self.bodies, self.internal = self._bodies(tank, fill)
        self.g_hat = REST.copy()
        self.region = combine([b.region(REST) for b in self.bodies])

    @staticmethod
    def _bodies(tank: TankShape, fill: float) -> tuple[list[_Body], set[int]]:
        comps = tank.compartments()
        vliq = fill * tank.volume
        if len(comps) <= 1:
            return [_Body(tank, None, vliq)], set()
        level = tank.level_for_volume(REST, vliq)
        parent = list(range(len(comps)))

        def find(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        internal: set[int] = set()
        for c in comps:
            for o in c.openings:
                if level < o.deepest(REST):  # opening submerged at rest: connected
                    parent[find(o.rear)] = find(o.front)
                    internal.add(o.baffle)
        groups: dict[int, list[Compartment]] = {}
        for c in comps:
            groups.setdefault(find(c.index), []).append(c)
        if len(groups) == 1:
            return [_Body(tank, None, vliq)], internal
        bodies = []
        for members in groups.values():
            v = sum(c.shape.region_below(REST, level).volume for c in members)
            bodies.append(_Body(tank, members, v))
        return bodies, internal

    @classmethod
    def from_config(cls, tank: TankShape, liquid_cfg) -> QuasiStaticModel:
        """From a TankShape and a LiquidConfig (fill, density)."""
        frozen = frozen_liquid(tank, liquid_cfg.fill, liquid_cfg.density)
        return cls(frozen, tank, liquid_cfg.fill, liquid_cfg.density)

    @classmethod
    def from_scenario(cls, scenario, tank) -> QuasiStaticModel:
        model = cls.from_config(tank, scenario.liquid)
        model.no_roll_inertia = getattr(tank, "axisymmetric_x", False)
        model.wagon_frozen = liquid_body(tank, model.frozen)
        return model

    def loads(self, state: TankState) -> Loads:
        """Loads of the liquid in equilibrium with ``state`` (also sets the current region)."""
        g = np.asarray(state.g_eff, float)
        gn = float(np.linalg.norm(g))
        if gn > 0:
            self.g_hat = g / gn
            self.region = combine([b.region(self.g_hat) for b in self.bodies])
        body = RigidBody(self.density * self.region.volume, self.region.centroid,
                         self.density * self.region.second_moment)
        if self.no_roll_inertia:  # tank of revolution about x: no roll inertia (rigid.liquid_body)
            body = without_roll_inertia(body)
        out = rigid_loads(body, state)
        reached = any(b.opening_reached(self.g_hat, self.internal) for b in self.bodies)
        out.extra = {
            "surface_angle_x": math.atan2(float(self.g_hat[0]), float(self.g_hat[2])),
            "surface_angle_y": math.atan2(float(self.g_hat[1]), float(self.g_hat[2])),
            "opening_reached": float(reached) if len(self.bodies) > 1 else 0.0,
        }
        return out

    def initialize(self, state: TankState, t0: float = 0.0) -> Loads:
        return self.loads(state)

    def instantaneous_moment(self, state: TankState) -> np.ndarray:
        """S = dM_rem/dg_eff (3, 3), kg m, by central differences at ``state``: the free
        surface turns with g_eff at once, so the remainder's moment does too (for a level
        surface of second moments I_x, I_y: M_x = rho I_x g_y, M_y = -rho I_y g_x). Fed back
        one exchange step late, its part -S a_O is an added mass that drives the car-body pitch
        about the pivot unstable; the coupled model puts it in the wagon's mass matrix."""
        saved = self.checkpoint()
        S = g_eff_derivative(lambda st: self.remainder(self.loads(st), st).moment, state)
        self.restore(saved)
        return S

    def advance(self, motion: TankMotion) -> Loads:
        return self.loads(motion.end)

    def checkpoint(self) -> Any:
        """The free-surface normal and the liquid region, as plain data."""
        r = self.region
        return (self.g_hat.copy(), float(r.volume), np.array(r.centroid, float), np.array(r.second_moment, float))

    def restore(self, saved: Any) -> None:
        g_hat, volume, centroid, second = saved
        self.g_hat = np.array(g_hat, float)
        self.region = Region(float(volume), np.array(centroid, float), np.array(second, float))
