"""The two-phase air's share of a sub-step (``gas = "air"``; the kernels and the pressure
problem are in :mod:`.two_phase`, docs/cfd.md "Two-phase air").

:class:`AirPhase` holds what the air adds to the solver's state and scratch, and does the
three things a sub-step does differently with it:

- the predictor, each phase with its own stencil velocities (the ghost-fluid extension of
  Kang, Fedkiw & Liu, J. Sci. Comput. 15, 2000): the faces next to a liquid cell are advanced
  with the liquid's velocity extended over the gas (as for the void), the other open faces
  with the gas's extended over the liquid. One velocity advected across the interface
  carries the air's counterflow above a wave into the liquid's surface faces at the liquid's
  density (at 30 % fill the peak wall force 1.9-2.3 % below the void's, measured);
- the assembly of the variable-density pressure problem on every open cell, and the volume
  its residual adds to the liquid (the pinned cell's share included);
- the velocity correction u = u* - (dt / rho_l) beta G p on every open face (no extension:
  every open face is solved).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import balance as _balance
from .bubbles import label_gas
from .extrapolation import extrapolate
from .momentum import fluid_faces, predict
from .two_phase import (
    TwoPhasePoisson,
    add_product,
    compressibility,
    correct_two_phase,
    drop_small_regions,
    masked_sum,
    pin_cell,
)

if TYPE_CHECKING:
    from .solver import CFDSolver


class AirPhase:
    """The air's arrays for a solver (its grid, densities and velocity shapes)."""

    def __init__(self, s: CFDSolver) -> None:
        if not 0.0 < s.set.gas_density < s.rho:
            raise ValueError(f"gas_density must be in (0, {s.rho:g}) kg/m^3 (below the liquid's), not "
                             f"{s.set.gas_density!r}")
        self.rho_g = float(s.set.gas_density)
        self.opened = (s.vol > 0).astype(np.uint8)  # the open cells: the unknowns
        # every open interior face is a fluid face, for the whole run (s.mask is restored as saved)
        for d in range(3):
            fluid_faces(d, self.opened, s.fr[d], s.mask[d])
        # the largest |r| over the grid, m (a bound of the body force's rotation terms, wall_floor)
        s_far = np.maximum(np.abs(s.lo), np.abs(s.lo + np.asarray(s.grid.n) * s.h))
        self.r_max = float(np.linalg.norm(s_far))
        self.poisson = TwoPhasePoisson(s.grid.n, s.h, self.rho_g / s.rho, pin_cell(s.vol, s.mirror),
                                       theta_min=s.set.theta_min)
        self.fg = np.zeros(s.grid.n)  # the gas fraction (the gas's momentum)
        self.compressible = bool(s.set.air_compressible)
        self.comp_on = False  # whether comp is in this sub-step's A (some gas cell)
        self.min_cells = float(s.set.gas_min_cells)
        self.ramp_cells = float(s.set.gas_ramp_cells)
        n = s.grid.n if self.compressible else (1, 1, 1)  # the compressible gas's arrays only where it is used
        self.comp = np.zeros(n)  # the gas's compressibility on A's diagonal (two_phase.compressibility)
        self.was = np.zeros(n, np.uint8)  # the last sub-step's liquid mask
        # gas regions (bubbles.label_gas): those holding less gas than gas_min_cells cells stay incompressible
        self.lab = np.zeros(n, np.int64)
        self.stack = np.zeros(int(np.prod(n)), np.int64)
        self.vel_l = tuple(np.zeros(q.shape) for q in s.vel)  # each phase's stencil velocities
        self.vel_g = tuple(np.zeros(q.shape) for q in s.vel)
        self.star_g = tuple(np.zeros(q.shape) for q in s.vel)
        self.mask_l = tuple(np.zeros(q.shape, np.uint8) for q in s.vel)  # each phase's faces
        self.mask_g = tuple(np.zeros(q.shape, np.uint8) for q in s.vel)
        # the open volume's moments (the gas's are these less the liquid's)
        _balance.liquid_moments(self.opened.astype(float), s.vol, s.nrm, s.lo, s.h, s.part10, s.out10)
        self.open_moments = s._moments(s.out10)

    def phase_velocities(self, s: CFDSolver) -> None:
        """After the sub-step's fluid faces (s.mask: every open face): each phase's velocity
        (vel_l, vel_g), the velocity on its own faces (mask_l: the open faces next to a liquid
        cell of the mask; mask_g: the other open faces) extended over the other phase's
        (:func:`.extrapolation.extrapolate`)."""
        for d in range(3):
            fluid_faces(d, s.liquid, s.fr[d], self.mask_l[d])
            np.subtract(s.mask[d], self.mask_l[d], out=self.mask_g[d])
        for vel, mask in ((self.vel_l, self.mask_l), (self.vel_g, self.mask_g)):
            for d in range(3):
                np.copyto(vel[d], s.vel[d])
                extrapolate(d, vel[d], mask[d], s.fr[d], s.k0[d], s.k1[d], s.set.layers)

    def predict(self, s: CFDSolver, dt: float, g: np.ndarray, om: np.ndarray, al: np.ndarray) -> None:
        """s.star = u* on every open face, each phase from its own stencil velocities."""
        self.phase_velocities(s)
        for vel, mask, out in ((self.vel_l, self.mask_l, s.star), (self.vel_g, self.mask_g, self.star_g)):
            for d in range(3):
                predict(d, *vel, mask[d], out[d], s.lo, s.h, dt, s.nu, g, om, al, s.set.advect, s.mirror)
        for d in range(3):
            np.copyto(s.star[d], self.star_g[d], where=self.mask_g[d].view(bool))

    def keep_mask(self, s: CFDSolver, rest: bool = False) -> None:
        """Before the sub-step's new liquid mask: keep the last one (the cells that turn gas;
        only the compressible gas reads it; ``rest``: the rest state's projection, incompressible)."""
        if self.compressible and not rest:
            np.copyto(self.was, s.liquid)

    def assemble(self, s: CFDSolver, dt: float, rest: bool = False) -> None:
        """The pressure problem on the open cells with the phases of the liquid mask; with a
        compressible gas its compressibility on the diagonal (from the last pressure), else
        the pinned cell. A gas region (connected through open faces) holding less gas than
        ``gas_min_cells`` cells stays incompressible: such a pocket is not resolved, and as a
        spring of a cell or two under an impact it rang at +-60 kPa and 350 m/s (98 %, 43,000
        target cells: 5.4 m_f a, against 0.93 with the cut; docs/cfd-journal.md). ``rest``: the
        rest state's projection (:meth:`.CFDSolver.equilibrate`), whose gas is the incompressible
        one at gauge 0 in the pinned cell."""
        self.comp_on = False
        if self.compressible and not rest:
            scale = s.rho * s.grid.cell_volume / (dt * dt)
            total = compressibility(s.liquid, self.was, self.opened, s.f, s.vol, *s.fr, s.p, scale, s.set.gas_pressure,
                                    s.set.gas_gamma, self.comp)
            if total > 0.0 and self.min_cells > 0.0:
                n = label_gas(s.liquid, s.vol, *s.fr, self.lab, self.stack)
                total = drop_small_regions(self.lab, n, s.f, s.vol, self.min_cells, self.comp, self.ramp_cells)
            self.comp_on = total > 0.0
        self.poisson.assemble(s.liquid, self.opened, s.f, s.nrm, s.alpha, s.fr, self.comp if self.comp_on else None)

    def compression_rhs(self, s: CFDSolver) -> None:
        """b += c p^n: the backward-Euler history of the gas's compression (after the
        divergence's right-hand side, before the solve)."""
        if self.comp_on:
            add_product(s.b, self.comp, s.p)

    def residual_sum(self, s: CFDSolver) -> float:
        """The sum of the residual over the liquid cells, the pinned cell's share included:
        -(dt / rho_l) times it is the divergence the VOF turns into liquid volume."""
        return float(masked_sum(self.poisson.r, s.liquid, s.part)) + self.poisson.pin_divergence(s.liquid, s.p)

    def correct(self, s: CFDSolver, dt: float) -> None:
        """u = u* - (dt / rho_l) beta G p on every open face."""
        for d in range(3):
            correct_two_phase(d, s.vel[d], s.star[d], s.mask[d], s.p, self.poisson.betas[d], dt / (s.rho * s.h[d]))

    def gas_momentum(self, s: CFDSolver) -> tuple[np.ndarray, np.ndarray]:
        """(P, Q) of the gas (1 - f of the open volume at rho_g; :func:`.balance.momentum_moments`),
        half tank on a mirror grid."""
        np.subtract(self.opened, s.f, out=self.fg)
        _balance.momentum_moments(*s.vel, self.fg, s.vol, s.lo, s.h, s.part12, s.out12)
        c = self.rho_g * s.grid.cell_volume
        return s.out12[0:3] * c, s.out12[3:12].reshape(3, 3) * c
