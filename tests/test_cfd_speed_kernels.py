"""CFD speed work (issue #13): the faster pressure-solver pieces give the old answers.

The shift prolongation and the fused first half-sweep against their plain forms, the
extrapolated warm start against the plain one (same pressure to the solver tolerance, no
more iterations), the serial coarse levels against all-parallel ones, and the warm-start
history carried by a checkpoint.
"""

from __future__ import annotations

import numpy as np
import pytest

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, box_grid
from railslosh.slosh.cfd import multigrid as mg
from railslosh.slosh.cfd.projection import GhostFluidPoisson

G = 9.81


def _operator(n: tuple[int, int, int], seed: int = 0) -> tuple[np.ndarray, ...]:
    """A random SPD 7-point operator (cx, cy, cz, diag) with a Dirichlet part and a gas region."""
    rng = np.random.default_rng(seed)
    cx = rng.random((n[0] + 1, n[1], n[2]))
    cy = rng.random((n[0], n[1] + 1, n[2]))
    cz = rng.random((n[0], n[1], n[2] + 1))
    cx[0], cx[-1], cy[:, 0], cy[:, -1], cz[:, :, 0], cz[:, :, -1] = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    diag = cx[:-1] + cx[1:] + cy[:, :-1] + cy[:, 1:] + cz[:, :, :-1] + cz[:, :, 1:] + 0.1
    diag[:, :, n[2] // 2 + 1 :] = 0.0  # gas: no unknown
    return cx, cy, cz, diag


@pytest.mark.parametrize("n", [(9, 5, 7), (8, 1, 6)])
def test_prolongation_by_shift_is_the_parent_cell(n: tuple[int, int, int]) -> None:
    """xf += omega xc[a // r0, b // r1, c // r2] on active cells, odd sizes and ratio 1 too."""
    rng = np.random.default_rng(1)
    r = tuple(2 if m > 1 else 1 for m in n)
    xc = rng.random(tuple((m + q - 1) // q for m, q in zip(n, r, strict=True)))
    diag = rng.random(n) * (rng.random(n) > 0.3)
    xf = rng.random(n)
    want = xf.copy()
    a, b, c = np.indices(n)
    want += np.where(diag != 0.0, 0.7 * xc[a // r[0], b // r[1], c // r[2]], 0.0)
    mg.prolong_add(xf, xc, diag, *r, 0.7)
    np.testing.assert_array_equal(xf, want)


def test_first_half_sweep_from_zero() -> None:
    """smooth_first == (x = 0, then the red half-sweep)."""
    n = (7, 6, 9)
    cx, cy, cz, diag = _operator(n)
    b = np.random.default_rng(2).random(n)
    x1 = np.full(n, 3.0)
    mg.smooth_first(x1, b, diag)
    x2 = np.zeros(n)
    mg.smooth(x2, b, cx, cy, cz, diag, 0)
    np.testing.assert_array_equal(x1, x2)


def _poisson(n: tuple[int, int, int], **kw: object) -> GhostFluidPoisson:
    P = GhostFluidPoisson(n, np.array([0.1, 0.1, 0.1]), **kw)
    L0 = P.levels[0]
    L0.cx[:], L0.cy[:], L0.cz[:], L0.diag[:] = _operator(n)
    L0.dd[:] = np.where(L0.diag != 0.0, 0.1, 0.0)
    P.build_coarse()
    return P


def test_serial_coarse_levels_change_nothing() -> None:
    n = (24, 8, 16)
    b = np.random.default_rng(3).random(n)
    sols = []
    for cells in (0, 10**9):  # all levels parallel / all serial
        P = _poisson(n, serial_cells=cells, extrapolate=False)
        x = np.zeros(n)
        P.solve(b, x, 1e-12, 200, 0.0)
        sols.append(x)
    np.testing.assert_array_equal(sols[0], sols[1])


def test_extrapolated_warm_start() -> None:
    """A right-hand side linear in t: from the third solve on the extrapolated start is exact
    to the tolerance, so it needs no more iterations than the plain warm start and meets the
    same tolerance."""
    n = (16, 4, 12)
    rng = np.random.default_rng(4)
    b0, b1 = rng.random(n), rng.random(n)
    tol = 1e-9
    its = {}
    for ex in (False, True):
        P = _poisson(n, extrapolate=ex)
        x = np.zeros(n)
        its[ex] = []
        for step in range(5):
            t = 0.01 * step
            b = (b0 + t * b1) * (P.levels[0].diag != 0.0)
            its[ex].append(P.solve(b, x, tol, 200, t))
            r = np.zeros(n)
            mg.residual(x, b, P.levels[0].cx, P.levels[0].cy, P.levels[0].cz, P.levels[0].diag, r)
            assert np.abs(r).max() <= tol
    assert sum(its[True][2:]) < sum(its[False][2:])


def test_checkpoint_carries_the_warm_start_history() -> None:
    m = CFDModel(box_grid(2.0, 0.5, 1.0, n=(12, 2, 6)), 0.5, 1000.0, 1e-3, G)
    st = TankState(np.array([2.0, 0.0, G]), np.zeros(3), np.zeros(3))
    for i in range(3):
        m.advance(TankMotion(0.01 * i, 0.01, st, st))
    saved = m.checkpoint()
    s = m.solver
    assert np.array_equal(saved["solver"]["p_prev"], s.poisson.x_prev)
    s.poisson.t_prev = (np.nan, np.nan)
    m.restore(saved)
    assert np.isfinite(s.poisson.t_prev).all()
    del saved["solver"]["p_prev"]  # a checkpoint of an older version: no history
    m.restore(saved)
    assert np.isnan(s.poisson.t_prev).all()
