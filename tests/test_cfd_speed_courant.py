"""The local Courant rule (``SolverSettings.courant = "local"``): never a larger rate than
the sum of the maxima, equal when the maxima share a cell, and a violent slosh under it
stays bounded and conserves the liquid volume."""

from __future__ import annotations

import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, SolverSettings, box_grid
from railslosh.slosh.cfd.momentum import courant_rate

G = 9.81


def test_local_rate_against_the_sum_of_maxima() -> None:
    h = np.array([0.1, 0.2, 0.25])
    u, v, w = np.zeros((7, 4, 5)), np.zeros((6, 5, 5)), np.zeros((6, 4, 6))
    masks = [np.ones(q.shape, np.uint8) for q in (u, v, w)]
    u[2, 1, 1], w[4, 2, 3] = 3.0, -2.0  # maxima in different cells
    assert courant_rate(u, v, w, *masks, h, np.zeros(8)) == max(3.0 / 0.1, 2.0 / 0.25)
    w[1, 1, 1] = 2.5  # now also in the cell of u's maximum
    assert courant_rate(u, v, w, *masks, h, np.zeros(8)) == 3.0 / 0.1 + 2.5 / 0.25
    masks[0][2, 1, 1] = 0  # a face that is not fluid does not count
    assert courant_rate(u, v, w, *masks, h, np.zeros(8)) == 2.5 / 0.25


def test_violent_slosh_under_the_local_rule() -> None:
    settings = SolverSettings(courant="local")
    m = CFDModel(box_grid(2.0, 0.5, 1.0, n=(20, 2, 10)), 0.5, 1000.0, 1e-3, G, settings=settings)
    st = TankState(np.array([6.0, 0.0, G]), np.zeros(3), np.zeros(3))
    m.initialize(TankState.at_rest(G))
    s = m.solver
    for i in range(60):
        m.advance(TankMotion(0.01 * i, 0.01, st, st))
        assert s.f.min() >= 0.0 and s.f.max() <= 1.0
    assert s.steps > 60  # the Courant limit bound: several sub-steps per exchange step
    assert abs(m.diagnostics()["liquid_volume_drift_rel"]) < 1e-10
