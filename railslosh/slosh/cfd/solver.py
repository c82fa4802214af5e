"""The CFD slosh solver: owns the state and advances it in adaptive sub-steps.

One sub-step (first order in time, the paper's setting; the free surface uses the new
velocity, a symplectic-Euler coupling that keeps gravity waves neutrally stable):

1. the liquid mask c = [f >= 1/2] (``liquid``: the cells the pressure solve treats as liquid)
   and PLIC planes of f^n;
2. predictor u* on the fluid faces (:mod:`.momentum`: advection, viscosity, eq. 20 body
   force at the mid-step tank state);
3. projection (:mod:`.projection`): ghost-fluid Poisson problem on the liquid cells,
   MG-preconditioned CG warm-started from the last two pressures extrapolated in time, u = u* - dt/rho G p;
4. extension of the velocity into the gas (:mod:`.extrapolation`);
5. direction-split geometric VOF with the Weymouth-Yue correction (:mod:`.vof`), using the
   same c as the projection, so the liquid volume is conserved to the solver tolerance.

The sub-step keeps the Courant number below ``cfl`` (``courant = "local"``: the largest over
the cells of the cell's own sum over d of |u_d| dt / h_d; ``"sum"``: the sum over d of the
largest |u_d| dt / h_d anywhere), the viscous number below 0.4 and
dt below 0.5 sqrt(h/|g_eff|) (gravity waves); an exchange step is split into equal sub-steps.

On a ``mirror_y`` grid (the half y >= 0 of a mirror-symmetric problem) the lower y boundary
is a symmetry plane: v = 0 and no flux across it, free slip, mirrored stencils; the tank
motion is taken as its symmetric part (g_y = omega_x = omega_z = alpha_x = alpha_z = 0) and
every integral (volume, momentum, loads, centroid) is that of the whole tank.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from contextlib import contextmanager

import numba
import numpy as np

from ...errors import NumericalError
from ..base import TankMotion, TankState
from . import balance as _balance
from . import repair, vof
from .air import AirPhase
from .bubbles import Bubbles
from .extrapolation import extrapolate
from .grid import Grid
from .kernel import threads
from .loads import patch_geometry, wall_cells
from .momentum import fluid_faces, max_speed, predict, velocity_limits
from .projection import GhostFluidPoisson, correct, dirichlet_rhs, divergence_rhs
from .readout import SolverReadout
from .settings import SolverSettings
from .two_phase import TwoPhasePoisson, close_slivers


class CFDSolver(SolverReadout):
    """Liquid-only incompressible Navier-Stokes + VOF in the tank frame (see module doc;
    loads, fields, diagnostics and checkpoints: :class:`.readout.SolverReadout`)."""

    def __init__(self, grid: Grid, density: float, viscosity: float, settings: SolverSettings | None = None) -> None:
        self.grid = grid
        self.rho = float(density)
        self.mu = float(viscosity)
        self.nu = self.mu / self.rho
        self.set = settings or SolverSettings()
        n = grid.n
        self.mirror = bool(grid.mirror_y)
        self.halves = 2.0 if self.mirror else 1.0
        self.ay_mir = (
            np.ascontiguousarray(grid.ay_mirror, float) if self.mirror else np.zeros((n[0], n[2]))
        )
        self.fr = grid.fractions()
        self.vol = np.ascontiguousarray(grid.vol)
        if self.set.gas == "air":  # the cut cells the gas cannot carry (two_phase.close_slivers)
            self.vol, self.fr = close_slivers(self.vol, self.fr, self.set.air_min_volume)
        self.h = np.asarray(grid.h, float)
        self.lo = np.asarray(grid.lo, float)
        start, jk = wall_cells(self.vol, *self.fr)  # the cells with a wall (the grid is fixed)
        self.walls = (start, jk, patch_geometry(start, jk, self.vol, *self.fr, self.lo, self.h, self.mirror,
                                                self.ay_mir))
        self.area = np.array([self.h[1] * self.h[2], self.h[0] * self.h[2], self.h[0] * self.h[1]])
        self.floor = np.zeros(len(jk))  # per wall cell: the floor of the wall pressure (0: none; two-phase: the gas's)
        shapes = [(n[0] + 1, n[1], n[2]), (n[0], n[1] + 1, n[2]), (n[0], n[1], n[2] + 1)]
        # state
        self.vel = tuple(np.zeros(s) for s in shapes)
        self.f = np.zeros(n)
        self.p = np.zeros(n)
        self.liquid = np.zeros(n, np.uint8)  # c: 1 where the pressure solve has liquid (f >= 1/2, hysteresis)
        self.t = 0.0
        # scratch
        self.star = tuple(np.zeros(s) for s in shapes)
        self.mask = tuple(np.zeros(s, np.uint8) for s in shapes)
        self.k0 = tuple(np.zeros(s, np.uint8) for s in shapes)
        self.k1 = tuple(np.zeros(s, np.uint8) for s in shapes)
        self.flux = tuple(np.zeros(s) for s in shapes)
        self.nrm = np.zeros((3, *n))
        self.alpha = np.zeros(n)
        self.b = np.zeros(n)
        self.df = np.zeros(n)
        self.part = np.zeros(n[0] + 1)
        self.part9 = np.zeros((n[0], 9))
        self.part3 = np.zeros((n[0] + 1, 3))
        self.part12 = np.zeros((n[0] + 1, 12))
        self.part4 = np.zeros((n[0], 4))
        self.part10 = np.zeros((n[0], 10))
        self.out4 = np.zeros(4)  # the velocity limits (max |u_d|, local Courant rate) of velocity_limits()
        self.limits_step = -1  # the sub-step count when out4 was computed (-1: not since the velocity was set)
        self.out12 = np.zeros(12)
        self.out9 = np.zeros(9)
        self.cfl_rate = 0.0  # of the last stable_dt (0 before: the pressure tolerance is div_floor)
        self.plic_step = -1  # the sub-step count when nrm, alpha were made from f (-1: not since f was set)
        self.wall_step = -1  # the sub-step count when out9 was last computed in step() (-1: not since a restore)
        self.out10 = np.zeros(10)
        self.out3 = np.zeros(3)
        self._set_up_gas(n)
        # counters
        self.load_sum = np.zeros(6)
        self.load_time = 0.0
        self.kin_sum = np.zeros(9)  # dt-weighted (g_eff, omega, alpha) over the exchange step
        self.kin_time = 0.0
        self.steps = 0
        self.step_time = 0.0
        self.stage_time = dict.fromkeys(("setup", "momentum", "projection", "extrapolation", "vof", "loads"), 0.0)
        self.pressure_iterations = 0
        self.clipped = 0.0
        self.div_volume = 0.0  # volume the last projection's residual divergence adds in the VOF, cell volumes
        self.tolerance_volume = 0.0  # their sum over the run (m^3, whole tank): what restore_volume put back
        self.liquid_cells = 0
        self.volume0 = 0.0
        self._order = 0

    @property
    def two_phase(self) -> bool:
        """Whether the gas is the two-phase air (``gas = "air"``: :attr:`air` holds its parts)."""
        return self.air is not None

    def _set_up_gas(self, n: tuple[int, int, int]) -> None:
        """The gas model's parts (``SolverSettings.gas``) and the pressure problem that goes with it."""
        grid = self.grid
        self.pg = np.zeros(n)  # gauge pressure of the gas cells' bubbles (0: void)
        self.bubbles: Bubbles | None = None
        if self.set.gas == "adiabatic":
            v_min = self.set.gas_min_cells * grid.cell_volume * self.halves
            self.bubbles = Bubbles(n, self.set.gas_pressure, self.set.gas_gamma, v_min)
            self.pg = self.bubbles.pg
        elif self.set.gas not in ("void", "air"):
            raise ValueError(f"gas must be 'void', 'adiabatic' or 'air', not {self.set.gas!r}")
        self.air: AirPhase | None = None
        if self.set.gas == "air":
            with self._threaded():  # the grid's kernel form from the start (kernel.py)
                self.air = AirPhase(self)
            self.poisson: GhostFluidPoisson | TwoPhasePoisson = self.air.poisson
        else:
            self.poisson = GhostFluidPoisson(n, self.h, theta_min=self.set.theta_min)
        self.poisson.origin = self.lo

    # ------------------------------------------------------------------ set-up

    def liquid_volume(self) -> float:
        """Liquid volume (of the whole tank), m^3."""
        return self.halves * float((self.f * self.vol).sum()) * self.grid.cell_volume

    def centroid(self) -> np.ndarray:
        """Liquid centroid (cell-centre quadrature), tank frame, m."""
        self.liquid_moments()
        c = self.out10[1:4] / self.out10[0]
        if self.mirror:
            c[1] = 0.0
        return c

    def liquid_moments(self) -> None:
        """The liquid's volume and first and second moments into out10 (cell volumes;
        :func:`.balance.liquid_moments`, with the PLIC planes of this f)."""
        self.reconstruct()
        with self._threaded():
            _balance.liquid_moments(self.f, self.vol, self.nrm, self.lo, self.h, self.part10, self.out10)

    def reconstruct(self) -> None:
        """The PLIC planes (nrm, alpha) of the fractions f, unless they are those of this f
        already: f changes only in a sub-step's VOF stage (which makes ``steps`` differ from
        ``plic_step``), in :meth:`fill_plane`, :meth:`set_fraction` and ``restore`` (which reset it)."""
        if self.plic_step != self.steps:
            with self._threaded():
                vof.reconstruct(self.f, self.vol, self.nrm, self.alpha)
            self.plic_step = self.steps

    def kinematics(self, st: TankState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(g_eff, omega, alpha) of a tank state as contiguous arrays; on a mirror grid their
        mirror-symmetric part (a polar vector keeps x, z; the axial ones keep y)."""
        g = np.array(st.g_eff, float)
        om = np.array(st.omega, float)
        al = np.array(st.alpha, float)
        if self.mirror:
            g[1] = 0.0
            om[0] = om[2] = 0.0
            al[0] = al[2] = 0.0
        return g, om, al

    @property
    def open_volume(self) -> float:
        """Open volume of the whole tank on this grid, m^3 (with ``gas = "air"`` less its closed slivers)."""
        return self.halves * (float(self.vol.sum()) * self.grid.cell_volume)

    def fill_plane(self, g_eff: np.ndarray, volume: float) -> float:
        """Liquid below the plane normal to g_eff holding ``volume`` (m^3, whole tank); velocity 0.
        Returns the level (g_hat . r on the surface; :func:`.vof.fill_to_volume`)."""
        g = np.array(g_eff, float)
        if self.mirror:
            g[1] = 0.0
        with self._threaded():
            level = vof.fill_to_volume(self.f, self.vol, self.lo, self.h, g / np.linalg.norm(g),
                                       self.grid.cell_volume, volume / self.halves)
        self._new_fraction()
        return level

    def set_fraction(self, f: np.ndarray) -> None:
        """Set the VOF field directly (velocity 0)."""
        self.f[:] = np.clip(f, 0.0, 1.0) * (self.vol > 0)
        self._new_fraction()

    def _new_fraction(self) -> None:
        """After f was set from outside the time stepping: the liquid at rest, its volume the
        reference of the drift, every bubble at p0, nothing cached."""
        self.forget()
        self.liquid[:] = 0
        for q in self.vel:
            q[:] = 0.0
        if self.bubbles is not None:
            self.bubbles.started = False  # a new gas layout: every bubble at p0
        self.volume0 = self.liquid_volume()

    def forget(self) -> None:
        """Drop what is cached per sub-step count (the PLIC planes, the velocity limits, the
        last wall integral), for a state set from outside :meth:`step`, where the count need
        not change."""
        self.plic_step = -1
        self.limits_step = -1
        self.wall_step = -1

    def equilibrate(self, state: TankState) -> None:
        """Pressure of the liquid at rest under ``state`` (one projection of u = 0)."""
        saved = tuple(q.copy() for q in self.vel)
        with self._threaded():  # rest: the gas the incompressible one at gauge 0 in the pinned cell
            self._project(1e-2, state, update_velocity=False, div_tol=self.set.rest_tol, rest=True)
        for q, s in zip(self.vel, saved, strict=True):
            q[:] = s

    # ------------------------------------------------------------------ time stepping

    def _project(self, dt: float, st: TankState, update_velocity: bool = True, div_tol: float | None = None,
                 rest: bool = False) -> None:
        """Steps 1-4 of the module docstring (``div_tol``: a fixed pressure tolerance instead of
        the flow-relative rule of :class:`SolverSettings`; ``rest``: the rest state's projection,
        the gas incompressible)."""
        s = self.set
        u, v, w = self.vel
        clock = time.perf_counter
        t0 = clock()
        if self.air is not None:
            self.air.keep_mask(self, rest)
        self.liquid_cells = vof.liquid_mask(self.f, self.vol, self.liquid, self.part, s.hysteresis)
        if self.bubbles is not None:
            self.bubbles.total = self.open_volume - self.volume0
            self.bubbles.update(self.f, self.vol, self.liquid, self.fr, self.halves * self.grid.cell_volume,
                                self.rho, float(self.h.min()))
            several = self.bubbles.accounts > 1  # two or more pressures: differences across films
            self.poisson.theta_min = max(s.theta_min, s.gas_theta_min) if several else s.theta_min
        self.reconstruct()  # after an exchange step's centroid: the same f, nothing to do
        if self.air is None:  # two-phase: every open face, set once (AirPhase)
            for d in range(3):
                fluid_faces(d, self.liquid, self.fr[d], self.mask[d])
        g, om, al = self.kinematics(st)
        t1 = clock()
        if self.air is not None:
            self.air.predict(self, dt, g, om, al)
        else:
            for d in range(3):
                predict(d, u, v, w, self.mask[d], self.star[d], self.lo, self.h, dt, self.nu, g, om, al, s.advect,
                        self.mirror)
        t2 = clock()
        if self.air is not None:
            self.air.assemble(self, dt, rest)
        elif isinstance(self.poisson, GhostFluidPoisson):
            self.poisson.assemble(self.liquid, self.f, self.nrm, self.alpha, self.fr)
        divergence_rhs(self.air.opened if self.air is not None else self.liquid, *self.star, *self.fr, self.area,
                       self.rho / dt, self.b)
        if self.air is not None:
            self.air.compression_rhs(self)
        if self.bubbles is not None:
            dirichlet_rhs(self.liquid, self.pg, *self.fr, *self.poisson.thetas, self.poisson.k, self.b)
        frac = div_tol if div_tol is not None else min(s.div_tol, max(s.div_floor, s.div_rel * self.cfl_rate * dt))
        tol = frac * self.rho * self.grid.cell_volume / dt**2
        self.poisson.solve(self.b, self.p, tol, s.maxit, self.t)
        # D u = -(dt / rho) r after the correction, so the VOF's c_i D u dt adds -(dt^2 / rho) sum r (over the
        # liquid cells: the two-phase residual is in every open cell)
        r_sum = self.air.residual_sum(self) if self.air is not None else self.poisson.r.sum()
        self.div_volume = -dt * dt / self.rho * float(r_sum) / self.grid.cell_volume
        self.pressure_iterations += self.poisson.iterations
        if not update_velocity:
            return
        if self.air is not None:
            self.air.correct(self, dt)
            t3 = clock()
            self._stage_times(t0, t1, t2, t3, t3)  # every open face solved: nothing to extend
            return
        for d in range(3):
            correct(
                d,
                self.vel[d],
                self.star[d],
                self.mask[d],
                self.p,
                self.liquid,
                self.poisson.thetas[d],
                dt / (self.rho * self.h[d]),
                self.pg,
            )
        t3 = clock()
        for d in range(3):
            extrapolate(d, self.vel[d], self.mask[d], self.fr[d], self.k0[d], self.k1[d], s.layers)
        t4 = clock()
        self._stage_times(t0, t1, t2, t3, t4)

    def _stage_times(self, t0: float, t1: float, t2: float, t3: float, t4: float) -> None:
        st_ = self.stage_time
        st_["setup"] += t1 - t0
        st_["momentum"] += t2 - t1
        st_["projection"] += t3 - t2
        st_["extrapolation"] += t4 - t3

    def _advect_fraction(self, dt: float) -> None:
        """Step 5: split geometric VOF (order rotated every step)."""
        t0 = time.perf_counter()
        order = [(self._order + q) % 3 for q in range(3)]
        self._order = (self._order + 1) % 3
        for q, d in enumerate(order):
            if q > 0:
                vof.reconstruct(self.f, self.vol, self.nrm, self.alpha)
            dth = dt / self.h[d]
            vof.sweep_fluxes(d, self.f, self.vol, self.nrm, self.alpha, self.vel[d], self.fr[d], dth, self.flux[d])
            vof.sweep_update(d, self.f, self.flux[d], self.vel[d], self.fr[d], self.vol, self.liquid, dth)
        if self.set.redistribute:
            repair.redistribute(self.f, self.vol, *self.fr, self.df, 1e-12, 3)
        clipped = repair.clip_fraction(self.f, self.vol, self.part)
        self.tolerance_volume += self.div_volume * self.grid.cell_volume * self.halves
        if self.set.restore_volume and clipped != self.div_volume:
            clipped = repair.restore_volume(self.f, self.vol, clipped - self.div_volume, self.part)
        self.clipped += clipped * self.grid.cell_volume * self.halves
        self.stage_time["vof"] += time.perf_counter() - t0

    def step(self, dt: float, state: TankState) -> None:
        """One sub-step of length dt under the (mid-step) tank state."""
        t0 = time.perf_counter()
        self._project(dt, state)
        if self.set.mean_loads:
            t1 = time.perf_counter()
            self._wall(state)
            self.stage_time["loads"] += time.perf_counter() - t1
            self.load_sum += dt * self.out9[:6]
            self.load_time += dt
            self.wall_step = self.steps + 1
        g, om, al = self.kinematics(state)
        self.kin_sum += dt * np.concatenate([g, om, al])
        self.kin_time += dt
        self._advect_fraction(dt)
        self.t += dt
        self.steps += 1
        self.step_time += time.perf_counter() - t0

    def speeds(self) -> np.ndarray:
        """max |u_d| over the fluid faces, per direction (m/s)."""
        with self._threaded():  # the grid's thread count also when called from outside advance
            return np.array([max_speed(self.vel[d], self.mask[d], self.part) for d in range(3)])

    def velocity_limits(self) -> tuple[np.ndarray, float]:
        """(max |u_d| over the fluid faces per direction, m/s; the local Courant rate, 1/s:
        the largest over the cells of sum_d max |u_d| / h_d over the cell's faces), in one
        pass (:func:`.momentum.velocity_limits`). The velocity changes only in :meth:`step`
        (which makes ``steps`` differ from ``limits_step``), :meth:`fill_plane`,
        :meth:`set_fraction` and ``restore`` (which reset it), so the limits are computed once
        per sub-step however often they are asked for (the runaway guard, then the first
        sub-step of the exchange step)."""
        if self.limits_step != self.steps:
            with self._threaded():
                velocity_limits(*self.vel, *self.mask, self.h, self.part4, self.out4)
            self.limits_step = self.steps
        return self.out4[:3].copy(), float(self.out4[3])

    def stable_dt(self, *states: TankState) -> float:
        """Largest sub-step allowed by the Courant, viscous and gravity-wave limits under every
        one of ``states`` (the velocity's limits are computed once)."""
        s = self.set
        sp, rate = self.velocity_limits()
        if not np.all(np.isfinite(sp)):
            self._raise_nonfinite()
        if s.courant != "local":
            rate = float(np.sum(sp / self.h))
        self.cfl_rate = rate  # 1/s: the Courant number of a sub-step dt is rate dt (the pressure tolerance)
        dt = s.cfl / rate if rate > 0 else math.inf
        if self.nu > 0:
            dt = min(dt, s.viscous_number / (2.0 * self.nu * float(np.sum(1.0 / self.h**2))))
        for state in states:
            gm = float(np.linalg.norm(state.g_eff)) + float(np.linalg.norm(state.alpha)) * 10.0
            if gm > 0:
                dt = min(dt, s.gravity_number * math.sqrt(float(self.h.min()) / gm))
        if self.bubbles is not None:
            dt = min(dt, self.bubbles.dt_max)  # the gas springs (bubbles.py)
        return dt

    def threads(self) -> int:
        """Numba threads for this grid: parallel kernels only pay off on large grids (a
        parallel launch costs 10-300 us, more on a loaded machine)."""
        # the ambient setting (NUMBA_NUM_THREADS, or what a sweep worker set for its share of
        # the cores) is the ceiling: never start more threads than the caller allows
        return self.set.grid_threads(self.grid.cells, numba.get_num_threads(), numba.config.NUMBA_NUM_THREADS)

    def advance(self, motion: TankMotion) -> None:
        """Advance over the exchange step ``motion`` (t0 .. t0 + dt) in adaptive sub-steps."""
        with self._threaded():
            self._advance(motion)

    @contextmanager
    def _threaded(self) -> Iterator[None]:
        """The grid's thread count (and kernel form, :mod:`.kernel`) for the enclosed calls."""
        with threads(self.threads()):
            yield

    def _advance(self, motion: TankMotion) -> None:
        t_end = motion.t0 + motion.dt
        self.t = motion.t0
        self.load_sum[:] = 0.0
        self.load_time = 0.0
        self.kin_sum[:] = 0.0
        self.kin_time = 0.0
        done = 0
        while t_end - self.t > 1e-12 * max(1.0, abs(t_end)):
            remaining = t_end - self.t
            dtmax = self.stable_dt(motion.at(self.t), motion.at(t_end))
            nsub = max(1, math.ceil(remaining / dtmax - 1e-9))
            if done + nsub > self.set.max_substeps:
                self._raise_runaway(dtmax)
            dt = remaining / nsub
            self.step(dt, motion.at(self.t + 0.5 * dt))
            done += 1
        self.t = t_end
        if not np.isfinite(self.f).all():
            raise NumericalError("non-finite volume fraction", self.t, "reduce slosh.cfl")
