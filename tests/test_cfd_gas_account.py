"""The adiabatic bubbles' gas bookkeeping (railslosh/slosh/cfd/bubbles.py, docs/cfd.md "The air
cushion") on hand-made gas layouts: no CFD, the labelling and the pressures only.

Independent expectations: an ideal gas compressed adiabatically keeps p V^gamma, so the
amount n = sum p_i^(1/gamma) V_i (its mass at a fixed entropy) is conserved when gas only
moves between regions; two regions that merge keep their energy, p V = sum p_i V_i."""

from __future__ import annotations

import numpy as np

from railslosh.slosh.cfd.bubbles import Bubbles

P0, GAM = 1.0e5, 1.4
NX, NZ = 12, 3


def _faces() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Open faces of an NX x 1 x NZ box of unit cells (closed on its boundary)."""
    ax = np.ones((NX + 1, 1, NZ))
    ax[[0, -1]] = 0.0
    ay = np.zeros((NX, 2, NZ))
    az = np.ones((NX, 1, NZ + 1))
    az[:, :, [0, -1]] = 0.0
    return ax, ay, az


def _layout(gas: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
    """f (1 in the liquid, 0 in the gas cells listed as (i, k)) and the liquid mask."""
    f = np.ones((NX, 1, NZ))
    for i, k in gas:
        f[i, 0, k] = 0.0
    return f, (f >= 0.5).astype(np.uint8)


def _amount(b: Bubbles) -> float:
    return float((b.pressures()[1:] ** (1 / GAM) * b.V[1:]).sum())


ULLAGE = [(i, 0) for i in range(6)] + [(i, 1) for i in range(6)]  # 12 cells under the roof, x < 6
POCKET = [(11, 0), (10, 0), (11, 1), (10, 1), (11, 2), (10, 2)]  # 6 cells at the far end, x > 8


def _update(b: Bubbles, gas: list[tuple[int, int]]) -> None:
    f, cc = _layout(gas)
    b.update(f, np.ones((NX, 1, NZ)), cc, _faces(), 1.0)


def _cycle(b: Bubbles, steps: list[int]) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """A pocket of s cells opens at the far end while the ullage loses s cells (the tank's gas
    volume is fixed: the liquid that leaves the pocket fills the ullage), for s in steps."""
    out = []
    for s in steps:
        _update(b, ULLAGE[: len(ULLAGE) - s] + POCKET[:s])
        out.append((_amount(b), b.pressures()[1:].copy(), b.V[1:].copy()))
    return out


def test_opening_pocket_takes_its_gas_from_the_ullage() -> None:
    """While the pocket is below the passive size (4 cells) it belongs to the ullage's account:
    both at the pressure of the whole gas, p0, whose volume has not changed; the gas amount is
    p0^(1/gamma) 12 at every step, up to the largest pocket, and back at p0 when it closes."""
    b = Bubbles((NX, 1, NZ), P0, GAM, v_min=4.0, total=12.0)
    hist = _cycle(b, [0, 1, 2, 3, 4, 5, 6, 5, 4, 3, 2, 1, 0])
    n0 = P0 ** (1 / GAM) * 12.0
    for n, _, V in hist:
        assert abs(n / n0 - 1) < 1e-12
        assert abs(V.sum() - 12.0) < 1e-12
    for _, p, _ in hist[:4]:  # pocket passive: the ullage at p0, not compressed by the pocket's volume
        assert np.allclose(p, P0, rtol=1e-12)
    p = hist[6][1]  # 6-cell pocket: live from 4 cells at p0, each side adiabatic since
    assert np.allclose(sorted(p), [P0 * (4 / 6) ** GAM, P0 * (8 / 6) ** GAM], rtol=1e-12)
    p = hist[-1][1]
    assert len(p) == 1 and abs(p[0] / P0 - 1) < 1e-12


def test_merge_keeps_the_gas_energy() -> None:
    """Two live pockets at different pressures that join without a change of the total volume:
    the mixed gas has their energy, p (V_1 + V_2) = p_1 V_1 + p_2 V_2."""
    b = Bubbles((NX, 1, NZ), P0, GAM, v_min=1.0)
    _update(b, [(i, 0) for i in range(5)] + [(i, 0) for i in range(7, 12)])
    _update(b, [(i, 0) for i in range(4)] + [(i, 0) for i in range(6, 12)])
    (p1, p2), (V1, V2) = b.pressures()[1:], b.V[1:]
    assert np.allclose([p1, p2], [P0 * (5 / 4) ** GAM, P0 * (5 / 6) ** GAM], rtol=1e-12)
    _update(b, [(i, 0) for i in range(1, 11)])  # one region of V_1 + V_2
    assert len(b.V) == 2 and b.V[1] == V1 + V2
    assert abs(b.pressures()[1] * b.V[1] / (p1 * V1 + p2 * V2) - 1) < 1e-12


def test_passive_pockets_leave_the_void_model() -> None:
    """95 % fill, braking (0.49 m/s^2, 1 s ramp), 1,500 cells, 3 s: waves under the roof cut
    pockets off the ullage, all below the passive size, so every gas region is at the
    ullage's pressure, which stays p0 (the tank's gas keeps its volume): the loads are the
    void model's. (Before the ullage's account a pocket held its own pressure and the ullage
    was compressed by each pocket's volume.)"""
    from railslosh.build import build
    from railslosh.scenario import scenario_from_dict
    from railslosh.slosh.base import TankMotion, TankState

    def state(t: float) -> TankState:
        return TankState(np.array([0.49 * (1 - np.exp(-t)), 0.0, 9.81]), np.zeros(3), np.zeros(3))

    out, most = {}, 0
    for gas in ("void", "adiabatic"):
        m = build(scenario_from_dict({"slosh": {"model": "cfd", "cells": 1500, "gas": gas},
                                      "liquid": {"fill": 0.95}}))[1].slosh
        m.initialize(state(0.0))
        f = []
        for i in range(300):
            f.append(m.advance(TankMotion(0.01 * i, 0.01, state(0.01 * i), state(0.01 * (i + 1)))).force.copy())
            if gas == "adiabatic":
                assert m.solver.bubbles.accounts == 1
                most = max(most, len(m.solver.bubbles.V) - 1)
        out[gas] = np.array(f)
    assert most >= 2  # pockets were cut off
    peak = np.abs(out["void"][:, 0]).max()
    assert np.abs(out["adiabatic"] - out["void"]).max() < 1e-6 * peak
