"""What the CFD solver reports about its state: loads, the momentum balance, fields,
diagnostics, error messages and checkpoints (a mixin of :class:`.solver.CFDSolver`, which
owns the state and the time stepping).

The loads are the wall integral of :mod:`.loads` (eqs. 24-25) and the discrete momentum
balance of :mod:`.balance` (eq. 20 integrated over the liquid); on a ``mirror_y`` grid every
integral is that of the whole tank (the half's mirror image added).
"""

from __future__ import annotations

import numpy as np

from ...errors import NumericalError
from ..base import Loads, TankState
from . import balance as _balance
from . import loads as _loads
from .two_phase import wall_floor


class SolverReadout:
    """Outputs of :class:`.solver.CFDSolver` (this mixin holds no state of its own)."""

    def _raise_nonfinite(self) -> None:
        for d, q in enumerate(self.vel):
            bad = np.argwhere(~np.isfinite(q))
            if bad.size:
                idx = tuple(int(x) for x in bad[0])
                pos = self.lo + (np.array(idx) + 0.5) * self.h
                pos[d] -= 0.5 * self.h[d]
                raise NumericalError(
                    f"non-finite velocity component {'uvw'[d]} at face {idx} (r = {np.round(pos, 3).tolist()} m)",
                    self.t,
                    "reduce slosh.cfl or run.exchange_step; check the tank motion for spikes",
                )
        raise NumericalError("non-finite velocity", self.t, "reduce slosh.cfl")

    def _raise_runaway(self, dtmax: float) -> None:
        """NumericalError for a CFL runaway: where the fastest face is."""
        sp = self.speeds()
        d = int(np.argmax(sp / self.h))
        idx = np.unravel_index(int(np.argmax(np.abs(self.vel[d]) * self.mask[d])), self.vel[d].shape)
        pos = self.lo + (np.array(idx) + 0.5) * self.h
        pos[d] -= 0.5 * self.h[d]
        raise NumericalError(
            f"CFL runaway: the time step fell to {dtmax:.3g} s (max |{'uvw'[d]}| = "
            f"{sp[d]:.3g} m/s at face {tuple(int(x) for x in idx)}, "
            f"r = {np.round(pos, 3).tolist()} m)",
            self.t,
            "the flow is blowing up; reduce run.exchange_step or slosh.cfl, or refine",
        )

    # ------------------------------------------------------------------ outputs

    def momentum(self) -> np.ndarray:
        """Liquid momentum in the tank frame, int rho u dV, kg m/s (with ``gas = "air"`` the
        contents', liquid and gas)."""
        return self.motion_moments()[0]

    def motion_moments(self) -> tuple[np.ndarray, np.ndarray]:
        """(P, Q) of the liquid, whole tank: P = int rho u dV (kg m/s) and Q_de = int rho u_d
        r_e dV (kg m^2/s), the face velocities times the liquid of the half cells beside each
        face (:mod:`.balance`); with ``gas = "air"`` plus the gas's (its 1 - f at rho_g)."""
        with self._threaded():
            _balance.momentum_moments(*self.vel, self.f, self.vol, self.lo, self.h, self.part12, self.out12)
        c = self.rho * self.grid.cell_volume
        P = self.out12[0:3] * c
        Q = self.out12[3:12].reshape(3, 3) * c
        if self.air is not None:  # and the gas's: the contents' momentum
            with self._threaded():
                Pg, Qg = self.air.gas_momentum(self)
            P, Q = P + Pg, Q + Qg
        if self.mirror:
            _balance.unfold_mirror(P, Q, np.zeros((3, 3)))
        return P, Q

    def mass_moments(self, fresh: bool = True) -> tuple[float, np.ndarray, np.ndarray]:
        """(volume m^3, first moment m1 = int r dV m^4, second moments S = int r r^T dV m^5)
        of the liquid, whole tank; m1 with the PLIC centroids of the interface cells, S at
        the cell centres. ``fresh=False``: reuse the moments of the last :meth:`centroid`."""
        if fresh:
            self.liquid_moments()
        return self._moments(self.out10)

    def _moments(self, out10: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """(volume, m1, S) of the whole tank from the sums of :func:`.balance.liquid_moments`."""
        vc = self.grid.cell_volume
        vol = float(out10[0]) * vc
        m1 = out10[1:4] * vc
        s = out10[4:10] * vc
        S = np.array([[s[0], s[3], s[4]], [s[3], s[1], s[5]], [s[4], s[5], s[2]]])
        S += np.diag(vol * self.h**2 / 12.0)  # each cell's own second moment (full-cube value)
        if self.mirror:
            vol *= 2.0
            _balance.unfold_mirror(m1, np.zeros((3, 3)), S)
        return vol, m1, S

    def balance_loads(
        self,
        state: TankState,
        start: tuple[np.ndarray, np.ndarray] | None,
        dt: float,
        end: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Force and moment about O on the tank from the momentum balance of the liquid (with
        ``gas = "air"``, of the liquid and the gas) over
        the last exchange step (``start`` = :meth:`motion_moments` at its start, dt its
        length; None: no rate term, the state at rest; ``end``: the moments now, if known, and
        then the mass moments of the :meth:`loads` just called); :mod:`.balance`."""
        P, Q = end if end is not None else self.motion_moments()
        vol, m1, S = self.mass_moments(fresh=end is None)  # the model calls loads() first
        g, om, al = self.kinematics(state)
        if start is not None and dt > 0 and self.kin_time > 0.0:
            # the body force over the step: its sub-step mean kinematics (the rate term is a mean)
            k = self.kin_sum / self.kin_time
            g, om, al = k[0:3], k[3:6], k[6:9]
        F, M = _balance.body_load(self.rho, vol, m1, S, P, Q, g, om, al)
        if self.air is not None:  # the gas's body force (the open volume's moments less the liquid's; P, Q hold
            # its momentum)
            v_open, m1_open, S_open = self.air.open_moments
            Fg, Mg = _balance.body_load(self.set.gas_density, v_open - vol, m1_open - m1, S_open - S, 0.0 * P,
                                        0.0 * Q, g, om, al)
            F, M = F + Fg, M + Mg
        if start is not None and dt > 0:
            P0, Q0 = start
            F = F - (P - P0) / dt
            M = M - (_balance.angular_momentum(Q) - _balance.angular_momentum(Q0)) / dt
        if self.mirror:
            F[1] = 0.0
            M[0] = M[2] = 0.0
        return F, M

    def loads(self, state: TankState, fresh: bool = True) -> Loads:
        """Wall-pressure + shear force and moment about O (eqs. 24-25), liquid centroid.
        ``fresh=False``: the wall integral of the last sub-step (after its projection, under
        its mid-step state), which :meth:`step` computed for the step mean, if it did."""
        if fresh or self.wall_step != self.steps:
            with self._threaded():
                self._wall(state)
        c = self.centroid()
        vol = self.liquid_volume()
        extra = {
            "liquid_volume": vol,
            "shear_x": float(self.out9[6]),
            "shear_y": float(self.out9[7]),
            "shear_z": float(self.out9[8]),
        }
        return Loads(self.out9[0:3].copy(), self.out9[3:6].copy(), c, extra)

    def _wall(self, state: TankState) -> None:
        """Wall loads into out9 (pressure + shear force, moment, shear). Two-phase: the wall
        pressure is max(p(r), floor), the floor the gas's pressure (:func:`.two_phase.wall_floor`)."""
        g, om, al = self.kinematics(state)
        if self.air is not None:  # the pressure's floor: the gas's, in place of the void's 0
            gm = float(np.linalg.norm(g)) + (float(np.linalg.norm(al)) + float(np.dot(om, om))) * self.air.r_max
            hn = float(np.abs(g) @ self.h) / max(float(np.linalg.norm(g)), 1e-300)
            wall_floor(self.walls[0], self.walls[1], self.liquid, self.f, self.p, *self.fr, g, self.h,
                       self.rho * gm, hn, self.floor)
        _loads.wall_loads(
            *self.walls,
            self.f,
            self.liquid,
            self.p,
            *self.vel,
            self.vol,
            *self.fr,
            self.lo,
            self.h,
            self.rho,
            self.mu,
            g,
            om,
            al,
            self.part9,
            self.out9,
            self.mirror,
            self.ay_mir,
            self.pg,
            self.floor,
        )
        if self.mirror:
            _loads.mirror_loads(self.out9)

    def mean_loads(self) -> np.ndarray | None:
        """Wall force and moment averaged over the sub-steps of the last exchange step
        (with ``mean_loads``), the counterpart of the momentum balance; else None."""
        if self.load_time <= 0.0:
            return None
        return self.load_sum / self.load_time

    def fields(self) -> dict[str, np.ndarray]:
        """Cell-centred fields for output (VTK etc.): ``fraction`` (liquid fraction of the
        open volume), ``open`` (FAVOR volume fraction), ``pressure`` (Pa, gauge; in the gas 0 for
        the void, the bubble's for ``adiabatic``, the solved one for ``air``),
        ``velocity`` (3, nx, ny, nz) m/s tank frame (face averages; 0 in the void's gas cells,
        the solved gas velocity with ``gas = "air"``), and the grid
        ``origin`` (lo) and ``spacing`` (h), m. A mirror grid's fields are unfolded onto the
        whole tank."""
        u, v, w = self.vel
        vel = np.stack([0.5 * (u[1:] + u[:-1]), 0.5 * (v[:, 1:] + v[:, :-1]), 0.5 * (w[:, :, 1:] + w[:, :, :-1])])
        out = {
            "fraction": self.f.copy(),
            "open": self.vol.copy(),
            "pressure": self.p.copy() if self.two_phase else np.where(self.liquid > 0, self.p, self.pg),
            "velocity": vel if self.two_phase else vel * (self.f > 0),
            "origin": self.lo.copy(),
            "spacing": self.h.copy(),
        }
        if self.mirror:
            for key in ("fraction", "open", "pressure"):
                out[key] = np.concatenate([out[key][:, ::-1], out[key]], axis=1)
            mir = out["velocity"][:, :, ::-1] * np.array([1.0, -1.0, 1.0])[:, None, None, None]
            out["velocity"] = np.concatenate([mir, out["velocity"]], axis=2)
            out["origin"][1] = -self.grid.n[1] * self.h[1]
        return out

    def diagnostics(self) -> dict[str, float]:
        """Summary figures (see the model's diagnostics); counts are ints, flags bools."""
        vol = self.liquid_volume()
        drift = (vol - self.volume0) / self.volume0 if self.volume0 > 0 else 0.0
        cells = self.grid.cells
        return {
            "cells": int(cells),
            "resolution_cells": int(self.grid.resolution_cells),
            "mirror_y": bool(self.mirror),
            "liquid_cells": int(self.liquid_cells),
            "time_steps": int(self.steps),
            "liquid_volume_drift_rel": float(drift),
            "us_per_cell_step": 1e6 * self.step_time / max(1, self.steps * cells),
            "pressure_iterations_mean": self.pressure_iterations / max(1, self.steps),
            "clipped_volume_rel": self.clipped / self.volume0 if self.volume0 > 0 else 0.0,
            "tolerance_volume_rel": self.tolerance_volume / self.volume0 if self.volume0 > 0 else 0.0,
            "gas_bubbles": int(len(self.bubbles.V) - 1) if self.bubbles is not None else 0,
            "gas_gauge_max": float(np.abs(self.pg).max()) if self.bubbles is not None else 0.0,
            "two_phase_air": bool(self.two_phase),
        }

    # ------------------------------------------------------------------ checkpoints

    def checkpoint(self) -> dict:
        """A copy of the state."""
        return {
            "vel": tuple(q.copy() for q in self.vel),
            "f": self.f.copy(),
            "liquid": self.liquid.copy(),
            "p": self.p.copy(),
            "t": self.t,
            "steps": self.steps,
            "order": self._order,
            "clipped": self.clipped,
            "tolerance_volume": self.tolerance_volume,
            "volume0": self.volume0,
            "mask": tuple(q.copy() for q in self.mask),  # fluid faces: speeds() / stable_dt() read them
            "pressure_iterations": self.pressure_iterations,
            "liquid_cells": self.liquid_cells,
            "bubbles": self.bubbles.checkpoint() if self.bubbles is not None else None,
            "p_prev": self.poisson.x_prev.copy(),  # the extrapolated warm start's pressure history
            "t_prev": np.array(self.poisson.t_prev),
        }

    def restore(self, saved: dict) -> None:
        """Return to a state from :meth:`checkpoint` (older ones without the warm start's history too)."""
        self.forget()
        for q, s in zip(self.vel, saved["vel"], strict=True):
            q[:] = s
        self.f[:] = saved["f"]
        self.liquid[:] = saved["liquid"] if "liquid" in saved else saved["cc"]  # "cc": written before the rename
        self.p[:] = saved["p"]
        self.t = saved["t"]
        self.steps = saved["steps"]
        self._order = saved["order"]
        self.clipped = saved["clipped"]
        self.tolerance_volume = float(saved.get("tolerance_volume", 0.0))
        self.volume0 = saved["volume0"]
        for q, s in zip(self.mask, saved["mask"], strict=True):
            q[:] = s
        self.pressure_iterations = saved["pressure_iterations"]
        self.liquid_cells = saved["liquid_cells"]
        if self.bubbles is not None and saved.get("bubbles") is not None:
            self.bubbles.restore(saved["bubbles"])
        if "p_prev" in saved:  # a checkpoint without a pressure history: the warm start has none
            self.poisson.x_prev[:] = saved["p_prev"]
        self.poisson.t_prev = tuple(float(t) for t in saved["t_prev"]) if "p_prev" in saved else (np.nan, np.nan)
