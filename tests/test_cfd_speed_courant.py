"""The local Courant rule (``SolverSettings.courant = "local"``): never a larger rate than
the sum of the maxima, equal when the maxima share a cell, and a violent slosh under it
stays bounded and conserves the liquid volume."""

from __future__ import annotations

import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, SolverSettings, box_grid
from railslosh.slosh.cfd.momentum import velocity_limits

G = 9.81


def courant_rate(u, v, w, mu, mv, mw, h) -> float:
    out = np.zeros(4)
    velocity_limits(u, v, w, mu, mv, mw, h, np.zeros((u.shape[0] - 1, 4)), out)
    return out[3]


def test_local_rate_against_the_sum_of_maxima() -> None:
    h = np.array([0.1, 0.2, 0.25])
    u, v, w = np.zeros((7, 4, 5)), np.zeros((6, 5, 5)), np.zeros((6, 4, 6))
    masks = [np.ones(q.shape, np.uint8) for q in (u, v, w)]
    u[2, 1, 1], w[4, 2, 3] = 3.0, -2.0  # maxima in different cells
    assert courant_rate(u, v, w, *masks, h) == max(3.0 / 0.1, 2.0 / 0.25)
    w[1, 1, 1] = 2.5  # now also in the cell of u's maximum
    assert courant_rate(u, v, w, *masks, h) == 3.0 / 0.1 + 2.5 / 0.25
    masks[0][2, 1, 1] = 0  # a face that is not fluid does not count
    assert courant_rate(u, v, w, *masks, h) == 2.5 / 0.25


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


def test_velocity_limits_speeds_and_nan() -> None:
    """The speeds of the fused pass are max_speed's per direction, and a NaN on any fluid
    face (first, last or inner slab) comes out as NaN in its direction."""
    from railslosh.slosh.cfd.momentum import max_speed

    rng = np.random.default_rng(3)
    h = np.array([0.1, 0.2, 0.25])
    vel = [rng.normal(size=s) for s in ((7, 4, 5), (6, 5, 5), (6, 4, 6))]
    masks = [(rng.random(q.shape) < 0.7).astype(np.uint8) for q in vel]
    out = np.zeros(4)
    velocity_limits(*vel, *masks, h, np.zeros((6, 4)), out)
    for d in range(3):
        assert out[d] == max_speed(vel[d], masks[d], np.zeros(vel[d].shape[0]))
        assert out[d] == np.abs(vel[d][masks[d] > 0]).max()
    for d, where in ((0, (0, 0, 0)), (0, (6, 3, 4)), (1, (3, 4, 2)), (2, (5, 3, 5))):
        vv = [q.copy() for q in vel]
        mm = [q.copy() for q in masks]
        vv[d][where] = np.nan
        mm[d][where] = 1
        velocity_limits(*vv, *mm, h, np.zeros((6, 4)), out)
        assert np.isnan(out[d]), (d, where)
