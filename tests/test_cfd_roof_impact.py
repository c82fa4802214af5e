"""The two-phase air's roof impact on finer grids (issue 26, docs/cfd.md "Two-phase air",
"The roof's sliver cells"; docs/cfd-journal.md "The roof impact on finer grids"): a gas sliver
under a curved roof, sealed by liquid, must not be driven by the liquid's pressure differences
at 1/rho_g.

The paper's cylinder cross-section at the 43,000-target-cell spacing (h = 0.12429 m) leaves
a row of cut cells along the roof with 0.105 % of a cell open (just above the grid's 1e-3
bound), at (i, 4, 0) on the mirror half. A short piece of that tank, full of liquid except
the crown's top cells and that row, under a 1 m/s^2 braking deceleration: the liquid's
pressure changes along x by rho_l a = 1000 Pa/m. Before the fix the sealed row's pressure was
its liquid neighbours' and its gas faces took their differences at 1/rho_g: 5.3 m/s after
0.05 s (100 times the tank's acceleration) and 5.5 m/s at 0.1 s, 4.5 times the fastest flow
elsewhere (the crown's gas layer, 1.2 m/s), which halved the time step (18 sub-steps in
0.1 s instead of 10). With the air's sliver bound (SolverSettings.air_min_volume = 0.01)
the row is closed; the fastest flow is the crown's gas layer, 1.22 m/s.
"""

from __future__ import annotations

import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDSolver, SolverSettings, tank_grid
from railslosh.tank.cylinder import CylinderTank

G = 9.81
H_43K = 0.12428993  # the cell edge slosh.cells = 43000 gives the paper's tank (12.5 m x R 1.285 m)


def _sealed_sliver(settings: SolverSettings) -> CFDSolver:
    grid = tank_grid(CylinderTank(1.285, 1.5), cell_size=H_43K, mirror_y=True)
    s = CFDSolver(grid, 1000.0, 1e-3, settings)
    f = np.ones(grid.n)
    f[:, :3, 0] = 0.0  # the crown's gas (the reference cell is there)
    f[:, 4, 0] = 0.0  # the sliver row, sealed by the liquid at (i, 3, 0) and (i, 4, 1)
    s.set_fraction(f)
    return s


def _run(s: CFDSolver, a: float = 1.0, t_end: float = 0.1) -> float:
    st = TankState(np.array([a, 0.0, G]), np.zeros(3), np.zeros(3))
    s.equilibrate(TankState.at_rest(G))
    dt = 0.01
    for i in range(round(t_end / dt)):
        s.advance(TankMotion(i * dt, dt, st, st))
    return float(s.speeds().max())


def test_the_grid_has_the_sliver() -> None:
    grid = tank_grid(CylinderTank(1.285, 1.5), cell_size=H_43K, mirror_y=True)
    assert grid.n[1:] == (11, 21)
    v = grid.vol[grid.n[0] // 2, 4, 0]
    assert 1e-3 < v < 2e-3  # kept by the grid, closed by the air (below 0.01)


def test_a_sealed_gas_sliver_under_the_roof_does_not_run_away() -> None:
    s = _sealed_sliver(SolverSettings(gas="air"))
    assert s.vol[s.grid.n[0] // 2, 4, 0] == 0.0  # closed for the air
    # measured: 1.22 m/s (the crown's gas layer) in 10 sub-steps; before the fix 5.48 m/s (the
    # sliver row) in 18
    assert _run(s) < 2.5
    assert s.steps <= 12


def test_the_void_keeps_the_sliver() -> None:
    s = CFDSolver(tank_grid(CylinderTank(1.285, 1.5), cell_size=H_43K, mirror_y=True), 1000.0, 1e-3,
                  SolverSettings(gas="void"))
    assert s.vol[s.grid.n[0] // 2, 4, 0] > 1e-3
