"""The two-phase air's compressibility (slosh.gas = "air", two_phase.compressibility; docs/cfd.md
"Two-phase air", "Compressible gas") against analytic gas springs.

A closed box 3 m long with no gravity: a liquid slab across the whole section between two
sealed gas pockets of unequal lengths L1 = 0.4 m and L2 = 0.6 m (asymmetric: a wrong sign or
a pocket's volume taken for the other's changes the answer). Set moving at U, the slab is a
piston between two adiabatic gas springs,

    omega^2 = gamma p0 (1 / L1 + 1 / L2) / (rho_l L_l),

(the gas's own inertia, rho_g (L1 + L2) / 3 per unit area against rho_l L_l, is 2e-4 of the
slab's and left out), and a pocket compressed far past the linear range follows
p V^gamma = p0 V0^gamma. Incompressible air (gas_compressible = false) cannot let the slab
move at all.
"""

from __future__ import annotations

import numpy as np
import pytest

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDSolver, SolverSettings
from railslosh.slosh.cfd.grid import box_grid

RHO_L = 1000.0
P0 = 101325.0
GAMMA = 1.4
L1, L2, LL = 0.4, 0.6, 2.0  # the pockets' and the slab's lengths, m
STILL = TankState(np.zeros(3), np.zeros(3), np.zeros(3))  # no gravity, no motion


def _piston(u: float, compressible: bool = True) -> tuple[CFDSolver, np.ndarray]:
    grid = box_grid(L1 + LL + L2, 0.4, 0.4, n=(30, 4, 4))
    s = CFDSolver(grid, RHO_L, 1e-3, SolverSettings(gas="air", air_compressible=compressible))
    x = s.lo[0] + (np.arange(grid.n[0]) + 0.5) * s.h[0]
    f = np.zeros(grid.n)
    f[(x > s.lo[0] + L1) & (x < s.lo[0] + L1 + LL)] = 1.0
    s.set_fraction(f)
    s.equilibrate(STILL)
    s.vel[0][1:-1] = u  # every interior x-face: the slab and both pockets' gas start at u
    return s, x


def _advance(s: CFDSolver, t_end: float, dt: float, each) -> None:
    for i in range(round(t_end / dt)):
        s.advance(TankMotion(i * dt, dt, STILL, STILL))
        each((i + 1) * dt)


def test_the_slab_between_two_pockets_oscillates_at_the_gas_spring_frequency() -> None:
    u = 0.05
    s, _ = _piston(u)
    ts, xs = [], []

    def record(t: float) -> None:
        ts.append(t)
        xs.append(s.centroid()[0])

    _advance(s, 0.8, 0.002, record)
    t, x = np.array(ts), np.array(xs) - np.mean(xs)
    down = [t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k]) for k in range(len(x) - 1) if x[k] > 0 >= x[k + 1]]
    period = float(np.mean(np.diff(down)))
    omega = np.sqrt(GAMMA * P0 * (1 / L1 + 1 / L2) / (RHO_L * LL))
    # measured: 0.3653 s against 0.3655 s (-0.06 %); backward Euler's phase error at omega dt = 0.036
    # is -0.04 %
    assert abs(period / (2 * np.pi / omega) - 1) < 5e-3
    # the first swing's amplitude u / omega, less backward Euler's damping (measured 0.923)
    assert 0.85 < x.max() / (u / omega) < 1.0
    assert abs(s.diagnostics()["liquid_volume_drift_rel"]) < 1e-12


def test_incompressible_air_holds_the_slab() -> None:
    s, _ = _piston(0.05, compressible=False)
    xs = []
    _advance(s, 0.1, 0.002, lambda t: xs.append(s.centroid()[0]))
    assert np.ptp(xs) < 1e-9  # nothing can give way: the slab is held (one u projected out)


@pytest.mark.parametrize("dt", [0.001])
def test_a_pocket_compressed_to_two_thirds_follows_the_adiabat(dt: float) -> None:
    s, x = _piston(3.0)
    left = x < s.lo[0] + L1 + 0.5 * LL
    cv = s.grid.cell_volume
    out = []

    def record(t: float) -> None:
        gas = (s.liquid == 0) & left[:, None, None]
        v = float(((1.0 - s.f) * s.vol)[left].sum() * cv)
        out.append((v, P0 + float(s.p[gas].mean())))

    _advance(s, 0.3, dt, record)
    v, p = np.array(out).T
    v0 = L1 * 0.4 * 0.4
    assert v.min() < 0.72 * v0 and v.max() > 1.2 * v0  # far from the linear range both ways
    ratio = p * v**GAMMA / (P0 * v0**GAMMA)
    # measured: V from 0.62 to 1.44 V0, p V^gamma 0.983 .. 1.000 of the start's (first order in
    # time; 0.961 .. 1.003 without the gas of the partly filled liquid cells, which the liquid's
    # continuity cannot compress)
    assert ratio.min() > 0.975 and ratio.max() < 1.01
    assert abs(s.diagnostics()["liquid_volume_drift_rel"]) < 1e-12


def test_small_pockets_stiffen_continuously_through_the_bound() -> None:
    """Issue #26: a gas region below gas_min_cells was switched to incompressible in one
    sub-step, and a pocket of 3-5 cells at 9-12 kPa crossing the bound spiked the roof impact
    (3.3 m_f a, 98 %, 132,352 target cells). With the ramp a region of G cells of gas keeps
    (G - min) / ramp of its compressibility: three regions of 3, 6 and 9.5 cells of gas
    (min 4, ramp 4) keep 0, 1/2 and all of it; without the ramp the 6-cell one keeps all."""
    from railslosh.slosh.cfd.two_phase import drop_small_regions

    lab = np.zeros((10, 2, 1), np.int32)
    f = np.zeros(lab.shape)
    lab[0:3, 0, 0] = 1    # 3 cells of gas
    lab[0:6, 1, 0] = 2    # 6
    lab[3:10, 0, 0] = 3   # 7 cells here and 4 below, 3 of them half full: 11 - 1.5 = 9.5 cells of gas
    lab[6:10, 1, 0] = 3
    f[6:9, 1, 0] = 0.5
    vol = np.ones(lab.shape)
    c0 = np.full(lab.shape, 2.0)
    c = c0.copy()
    total = drop_small_regions(lab, 3, f, vol, 4.0, c, 4.0)
    share = {1: 0.0, 2: 0.5, 3: 1.0}
    for q, w in share.items():
        assert np.all(c[lab == q] == pytest.approx(w * 2.0)), q
    assert total == pytest.approx(c.sum())
    switch = c0.copy()
    drop_small_regions(lab, 3, f, vol, 4.0, switch, 0.0)
    assert np.all(switch[lab == 1] == 0.0) and np.all(switch[lab == 2] == 2.0)
