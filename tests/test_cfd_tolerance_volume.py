"""The pressure tolerance's volume: after the projection D u = -(dt / rho) r in every liquid
cell, so the VOF step changes the liquid volume by -(dt^2 / rho) sum r. Without the
restoration the measured drift (from the volume fractions) equals that prediction (from the
residuals) less the clipped volume, to round-off; with it (the default) the volume is kept to round-off even at a
loose tolerance."""

from __future__ import annotations

import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, SolverSettings, tank_grid
from railslosh.tank import CylinderTank

G = 9.81


def _run(restore: bool, div_tol: float) -> dict:
    settings = SolverSettings(restore_volume=restore, div_tol=div_tol)
    tank = CylinderTank(length=4.0, radius=1.0)
    m = CFDModel(tank_grid(tank, cells=4000, mirror_y=True), 0.5, 1000.0, 1e-3, G, settings=settings)
    m.initialize(TankState.at_rest(G))
    for i in range(80):  # braking at 3 m/s^2 ramped over 0.2 s: a slosh that crosses cut cells
        a0, a1 = (3.0 * (1.0 - np.exp(-q / 0.2)) for q in (0.02 * i, 0.02 * (i + 1)))
        st0, st1 = (TankState(np.array([a, 0.0, G]), np.zeros(3), np.zeros(3)) for a in (a0, a1))
        m.advance(TankMotion(0.02 * i, 0.02, st0, st1))
    return m.diagnostics()


def test_drift_is_the_tolerance_volume() -> None:
    d = _run(restore=False, div_tol=1e-5)
    assert abs(d["tolerance_volume_rel"]) > 1e-9  # a loose tolerance loses or gains volume
    # the clipped volume (> 0: removed) is the only other change of the total
    predicted = d["tolerance_volume_rel"] - d["clipped_volume_rel"]
    np.testing.assert_allclose(d["liquid_volume_drift_rel"], predicted, rtol=1e-4, atol=1e-13)


def test_restored_volume_at_a_loose_tolerance() -> None:
    d = _run(restore=True, div_tol=1e-5)
    assert abs(d["tolerance_volume_rel"]) > 1e-9
    assert abs(d["liquid_volume_drift_rel"]) < 1e-12
