"""The ``cfd`` slosh model: the 3-D Navier-Stokes + VOF solver behind the SloshModel API.

``advance(motion)`` runs the solver over one exchange step under the tank-frame motion
(g_eff, omega, alpha interpolated linearly over the step, eq. 20) and returns the loads of
the liquid on the tank over the step: force and moment about O (step means, below) and the
liquid centroid at the step's end.

The reported force and moment (``SolverSettings.reported_loads``, default ``"blend"``) are
the wall-pressure + shear integral (eqs. 24-25, :mod:`.loads`) averaged over the sub-steps plus a
correction C that makes it converge to the momentum balance of the discrete liquid
(:mod:`.balance`: the body force of eq. (20) minus the rate of change of the momentum and
angular momentum the solver carries, over the step):

    F = F_wall,mean + C,    C <- C + dt / (tau + dt) (F_balance - F_wall,mean - C),

F_wall,mean the wall integral's mean over the step's sub-steps (the impulse the liquid gives
the tank over the step, divided by dt: what the wagon, which holds the load constant over an
exchange step, must receive; the balance is a step mean too), tau = ``balance_time`` (0.5 s;
infinite with ``gas = "air"``, :attr:`CFDModel.balance_time`),
C at the start the exact offset at rest. At rest the loads are the weight and its moment to
round-off on any grid; in motion their time integral over more than tau is the discrete
momentum's, while single steps keep the wall integral's smoothness (the balance jumps when
cells change liquid/gas status). Reporting the step mean rather than the value at the step's
end keeps one-sub-step pressure spikes (a cell changing status at the roof of a near-full
tank) from being sampled as the load of a whole exchange step (docs/cfd.md, "Loads";
docs/cfd-journal.md, "The reported load becomes the exchange step's mean"). ``"balance"``
reports the balance itself, ``"wall"`` the bare wall integral at the
step's end. ``Loads.extra`` has every one:
``wall_force_*`` / ``wall_moment_*``, ``mean_force_*`` / ``mean_moment_*``,
``mb_force_*`` / ``mb_moment_*``, the shear force and the liquid volume.

On a mirror grid the lateral force and the roll and yaw moments, which the half cannot carry,
are the quasi-static liquid's first-order response (:mod:`.lateral`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..base import Loads, RigidBody, SloshModel, TankMotion, TankState, register, without_roll_inertia
from ..rigid import frozen_liquid
from .grid import Grid, box_grid, tank_grid
from .lateral import MirrorLateral
from .solver import CFDSolver, SolverSettings


def _box_body(length: float, width: float, height: float, fill: float, rho: float) -> RigidBody:
    """Liquid at rest in a box: a block of depth fill * height on the bottom (z down)."""
    d = fill * height
    m = rho * length * width * d
    c = np.array([0.0, 0.0, 0.5 * height - 0.5 * d])
    J = m / 12.0 * np.diag([width**2 + d**2, length**2 + d**2, length**2 + width**2])
    return RigidBody(m, c, J)


@register
class CFDModel(SloshModel):
    """3-D incompressible laminar Navier-Stokes with a geometric VOF free surface."""

    name = "cfd"
    extra_outputs = {
        "mb_force_*": ("N", "force on the tank from the liquid's discrete momentum balance"),
        "mb_moment_*": ("N m", "moment about the tank origin from the liquid's discrete angular momentum balance"),
        "wall_force_*": ("N", "force on the tank from the wall pressure and shear integral (diagnostic)"),
        "wall_moment_*": ("N m", "moment about the tank origin from the wall integral (diagnostic)"),
        "mean_force_*": ("N", "wall force averaged over the exchange step's sub-steps"),
        "mean_moment_*": ("N m", "wall moment about the tank origin averaged over the exchange step's sub-steps"),
        "shear_*": ("N", "viscous wall shear force on the tank"),
        "liquid_volume": ("m3", "liquid volume in the solved domain (the half tank with the mirror plane)"),
    }

    def __init__(
        self,
        grid: Grid,
        fill: float,
        density: float,
        viscosity: float,
        gravity: float = 9.81,
        frozen: RigidBody | None = None,
        settings: SolverSettings | None = None,
    ) -> None:
        self.solver = CFDSolver(grid, density, viscosity, settings)
        self.fill = float(fill)
        self.gravity = float(gravity)
        if frozen is None:
            ext = grid.extent()
            frozen = _box_body(ext[0], ext[1], ext[2], fill, density) if grid.is_box else RigidBody.empty()
        super().__init__(frozen)
        self._initialized = False
        self._start: tuple | None = None  # ((steps, t), (P, Q)) at the end of the last step
        self._blend = np.zeros(6)  # C: the blend's correction of the wall force and moment
        self.lateral: MirrorLateral | None = None  # mirror grid: F_y, M_x, M_z (.lateral)

    @classmethod
    def from_scenario(cls, scenario: Any, tank: Any = None, mirror: bool = False) -> CFDModel:
        """Build from a railslosh Scenario (slosh.cells / cell_size / cfl, liquid, tank);
        ``mirror``: solve the half y >= 0 (decided by ``railslosh.build.plan``)."""
        tc, lc, sl = scenario.tank, scenario.liquid, scenario.slosh
        plain_box = tc.shape == "box" and not tc.baffles
        if tank is None and not plain_box:
            from ...tank import build_tank

            tank = build_tank(tc)
        if plain_box:  # walls on cell faces: no cut cells
            grid = box_grid(tc.length, tc.width, tc.height, cells=sl.cells, cell_size=sl.cell_size, mirror_y=mirror)
        else:
            grid = tank_grid(tank, cells=sl.cells, cell_size=sl.cell_size, mirror_y=mirror)
        frozen = frozen_liquid(tank, lc.fill, lc.density) if hasattr(tank, "liquid_at_rest") else None
        settings = SolverSettings(cfl=sl.cfl, courant=sl.courant, gas=sl.gas, gas_pressure=sl.gas_pressure,
                                  gas_gamma=sl.gas_gamma, gas_density=sl.gas_density,
                                  air_compressible=sl.gas_compressible)
        model = cls(grid, lc.fill, lc.density, lc.viscosity, scenario.run.gravity, frozen, settings)
        if getattr(tank, "axisymmetric_x", False):
            model.wagon_frozen = without_roll_inertia(model.frozen)
        if mirror and hasattr(tank, "liquid_at_rest"):  # what the half cannot carry (.lateral)
            from ..quasistatic import QuasiStaticModel

            model.lateral = MirrorLateral(QuasiStaticModel.from_scenario(scenario, tank), model.wagon_frozen)
        return model

    # ------------------------------------------------------------------ SloshModel API

    def initialize(self, state: TankState, t0: float = 0.0) -> Loads:
        """Liquid at rest with its free surface normal to g_eff, hydrostatic pressure."""
        s = self.solver
        s.fill_plane(state.g_eff, self.initial_volume())
        s.t = t0
        s.equilibrate(state)
        self._initialized = True
        self._start = None
        return self._loads(state, None, 0.0)

    def initial_volume(self) -> float:
        """Liquid volume to start from, m^3: the frozen body's (the tank's exact liquid at
        this fill, so that the CFD liquid weighs what the wagon's frozen liquid weighs), or
        fill times the grid's open volume when there is none (a grid without a tank) or it
        does not fit the grid's open volume."""
        s = self.solver
        v = self.frozen.mass / s.rho if self.frozen.mass > 0 else 0.0
        return v if 0.0 < v < s.open_volume else self.fill * s.open_volume

    def advance(self, motion: TankMotion) -> Loads:
        """Advance over one exchange step; loads at its end (tank frame, about O)."""
        if not self._initialized:
            self.initialize(motion.start, motion.t0)
        s = self.solver
        start = self._start if self._start is not None and self._start[0] == (s.steps, s.t) else None
        start = start[1] if start is not None else s.motion_moments()
        s.advance(motion)
        return self._loads(motion.end, start, motion.dt)

    def instantaneous_moment(self, state: TankState) -> np.ndarray | None:
        """On a mirror grid, S of the lateral response (:mod:`.lateral`: the quasi-static
        free-surface moment dM_x/dg_y, dM_z/dg_y); None on the whole tank, whose loads all
        come from the solver one exchange step late."""
        return None if self.lateral is None else self.lateral.response(state)

    @property
    def balance_time(self) -> float:
        """tau of the blend, s: ``SolverSettings.balance_time``, by default 0.5 s, and infinite
        with ``gas = "air"`` (C stays the rest offset: in the two-phase model the interface
        cells' one velocity for both phases puts an O(h) error into the discrete momentum,
        2.5-4 % of the peak at 50 %, docs/cfd.md "Two-phase air", docs/cfd-journal.md)."""
        tau = self.solver.set.balance_time
        if tau is not None:
            return float(tau)
        return math.inf if self.solver.two_phase else 0.5

    def _loads(self, state: TankState, start: tuple | None, dt: float) -> Loads:
        out = self._solver_loads(state, start, dt)
        return out if self.lateral is None else self.lateral.apply(out, state)

    def _solver_loads(self, state: TankState, start: tuple | None, dt: float) -> Loads:
        s = self.solver
        # with the step mean reported, the end-of-step wall integral is a diagnostic: the last
        # sub-step's (computed for the mean) serves, one wall integral per sub-step instead of two
        wall = s.loads(state, fresh=start is None or s.set.reported_loads == "wall")
        end = s.motion_moments()
        self._start = ((s.steps, s.t), end)
        F, M = s.balance_loads(state, start, dt, end)
        extra = dict(wall.extra)
        mean = s.mean_loads() if start is not None else None
        bal = np.concatenate([F, M])
        if start is None:  # at rest: the exact offset
            self._blend = bal - np.concatenate([wall.force, wall.moment])
        else:
            ref = mean if mean is not None else np.concatenate([wall.force, wall.moment])
            self._blend += dt / (self.balance_time + dt) * (bal - ref - self._blend)
        for q, c in enumerate("xyz"):
            extra[f"wall_force_{c}"] = float(wall.force[q])
            extra[f"wall_moment_{c}"] = float(wall.moment[q])
            extra[f"mb_force_{c}"] = float(F[q])
            extra[f"mb_moment_{c}"] = float(M[q])
            if mean is not None:
                extra[f"mean_force_{c}"] = float(mean[q])
                extra[f"mean_moment_{c}"] = float(mean[3 + q])
        if s.set.reported_loads == "wall":
            return Loads(wall.force, wall.moment, wall.centroid, extra)
        if s.set.reported_loads == "balance":
            return Loads(F, M, wall.centroid, extra)
        base = np.concatenate([wall.force, wall.moment]) if mean is None else mean
        return Loads(base[:3] + self._blend[:3], base[3:] + self._blend[3:], wall.centroid, extra)

    def checkpoint(self) -> Any:
        """Copy of the solver state."""
        return {"solver": self.solver.checkpoint(), "init": self._initialized, "blend": self._blend.copy()}

    def restore(self, saved: Any) -> None:
        """Back to a checkpoint."""
        self.solver.restore(saved["solver"])
        self._initialized = saved["init"]
        self._blend = saved.get("blend", np.zeros(6)).copy()
        self._start = None

    def fields(self) -> dict[str, np.ndarray]:
        """Cell-centred output fields (see CFDSolver.fields), for output.fields_interval."""
        return self.solver.fields()

    def diagnostics(self) -> dict[str, float]:
        """cells, liquid_cells, time_steps, liquid_volume_drift_rel, us_per_cell_step, ..."""
        return self.solver.diagnostics()
