"""The energy balance of a train (``railslosh/train_energy.py``, issue #25's acceptance): kinetic +
potential + coupling + liquid + dissipated stays the initial energy.

The case: a locomotive (DB 151) and two tank wagons at 50 % with the mechanical analogue,
100 km/h, the emergency brake in P propagating at 250 m/s from the front (the wagons brake after
the locomotive: asymmetric), linear couplings of 5 MN/m with no damping at all. The brakes, the
creep and the suspension's dampers take the train's 110 MJ; the liquid's own energy swings by
about 1 MJ; the residual must stay below 1e-4 of the initial kinetic energy (the issue's bound).

The balance found that the analogue, as first written, did work on the car body's pitch that
it never took back (the sloshing masses were not forced by the tank's angular acceleration):
4.4e-3 of the kinetic energy by the stop, growing as the train slowed. ``oscillators.forcing``
now holds the -alpha . (p_n x e_n) term, which closes it to 2.7e-7 (measured over 60 s:
``python validation/train_energy_balance.py``).
"""

from __future__ import annotations

import numpy as np
import pytest

from railslosh import coupling as cpl
from railslosh.build import build
from railslosh.scenario import scenario_from_dict
from railslosh.train_energy import EnergyBalance
from railslosh.wagon import layout as L


def _train(dt: float, iterations: int, end: float, slosh: str = "mechanical", liquid: str = "exchanged"):
    data = {"run": {"initial_speed": 27.78, "end_time": end, "exchange_step": dt, "rtol": 1e-6, "atol": 1e-8},
            "slosh": {"model": slosh}, "coupling": {"iterations": iterations, "tolerance": 1e-9, "liquid": liquid},
            "train": {"vehicles": [{"kind": "vehicle", "preset": "db151"}, {"kind": "tank_wagon", "count": 2}],
                      "coupling": {"kind": "linear", "stiffness": 5e6, "damping": 0.0}}}
    return build(scenario_from_dict(data))[1]


def _balance(dt: float, iterations: int, end: float, slosh: str = "mechanical",
             liquid: str = "exchanged") -> tuple[EnergyBalance, float]:
    """The balance after ``end`` seconds, and the largest magnitude the liquid's energy reached (J)."""
    m = _train(dt, iterations, end, slosh, liquid)
    bal = EnergyBalance(m)
    swing = 0.0
    for _ in range(int(round(end / dt))):
        m.advance(dt)
        bal.update()
        swing = max(swing, abs(bal.stored["liquid"]))
    return bal, swing


@pytest.mark.timeout(600)
def test_energy_balance_of_an_undamped_train_with_the_mechanical_liquid_closes():
    """60 s, through the stop (41.9 s) and beyond, the analogues inside the train's ODE
    (``coupling.liquid = "implicit"``) at the 0.01 s exchange step: residual below 1e-4 of the
    initial kinetic energy (measured 3.5e-7; the iterated exchange, 30 iterations: 2.7e-7)."""
    bal, swing = _balance(0.01, 1, 60.0, liquid="implicit")
    assert bal.kinetic0 > 1e8
    assert sum(bal.dissipated.values()) > 0.99 * bal.kinetic0  # the train stopped: its energy went somewhere
    assert swing > 1e5  # the liquid's energy is not a bystander
    assert bal.dissipated["liquid"] > 0.0
    assert bal.worst < 1e-4 * bal.kinetic0


def test_the_explicit_exchange_misses_the_balance_at_first_order():
    """The explicit exchange lags the liquid one step: its residual is first order in the step
    (measured over 5 s: 1.8e-4 and 8.9e-5 of the kinetic energy at 0.01 and 0.005 s), and the
    frozen cargo, with nothing exchanged, closes to the integrator's tolerance (measured 7.9e-8)."""
    coarse, _ = _balance(0.01, 1, 5.0)
    fine, _ = _balance(0.005, 1, 5.0)
    assert 1.5 < coarse.worst / fine.worst < 2.7
    assert coarse.worst > 1e-5 * coarse.kinetic0
    rigid, _ = _balance(0.01, 1, 5.0, "rigid")
    assert rigid.worst < 1e-6 * rigid.kinetic0


def test_the_analogues_added_mass_is_reciprocal():
    """The sloshing masses' instantaneous part in the wagon's mass matrix is symmetric, as the
    inertia of a conservative system must be, to the static correction's share (measured: the
    force on x per unit pitch acceleration 23,076 kg m, the pitch moment per unit x'' 22,612 kg m);
    without the alpha forcing (``angular_response`` left out) the first was 75,750 kg m."""
    m = _train(0.01, 1, 1.0)
    w = m.wagons[1]
    state = w.tank_state(m.y[m.off[1]:m.off[1] + 2 * L.N_DOF], np.zeros(2 * L.N_DOF))
    old = cpl.instantaneous_added_mass(w.slosh.instantaneous_response(state), w.p.pivot_z, w.p.bogie_arm)
    A = w.A
    assert abs(A[L.THC, L.X]) > 1e4
    assert np.max(np.abs(A - A.T)) < 0.03 * abs(A[L.THC, L.X])
    assert abs(old[L.X, L.THC] - old[L.THC, L.X]) > 2.0 * abs(A[L.THC, L.X])


def _forces(dt: float, iterations: int, liquid: str, end: float = 4.0) -> np.ndarray:
    m = _train(dt, iterations, end, liquid=liquid)
    out = []
    for _ in range(int(round(end / dt))):
        m.advance(dt)
        out.append(m.sample()["coupler_force"].copy())
    return np.array(out)


def test_the_implicit_liquid_is_the_converged_exchange():
    """The analogues inside the ODE at 0.02 s against the iterated exchange at 0.005 s (the
    converged coupling, ``test_train_coupling``): the coupler forces agree where the explicit
    exchange at 0.02 s is off by its lag (measured: 17 N implicit, 358 N explicit)."""
    ref = _forces(0.005, 30, "exchanged")
    implicit = _forces(0.02, 1, "implicit")
    explicit = _forces(0.02, 1, "exchanged")
    err_i = float(np.max(np.abs(implicit - ref[3::4])))
    err_e = float(np.max(np.abs(explicit - ref[3::4])))
    assert np.max(np.abs(ref)) > 5e3
    assert err_i < 0.1 * err_e, (err_i, err_e)


def test_a_restart_of_a_train_with_the_implicit_liquid_is_bitwise():
    """Checkpoint after 1 s, 1 s more, back to the checkpoint, the same 1 s again: every state
    (the oscillators' inside the ODE) and coupler force bit for bit."""
    m = _train(0.01, 1, 3.0, liquid="implicit")
    for _ in range(100):
        m.advance(0.01)
    saved = m.checkpoint()
    for _ in range(100):
        m.advance(0.01)
    y1, f1 = m.y.copy(), m.sample()["coupler_force"].copy()
    m.restore(saved)
    for _ in range(100):
        m.advance(0.01)
    assert np.array_equal(m.y, y1) and np.array_equal(m.sample()["coupler_force"], f1)
    assert m.liquid is not None and m.liquid.size == 2 * sum(s.m.size for s in m.liquid.sloshes)
    assert np.max(np.abs(m.y[m.liquid.start:])) > 1e-3  # the oscillators move


@pytest.mark.parametrize("data", [{"coupling": {"liquid": "implicit"}},
                                  {"coupling": {"liquid": "implicit", "scheme": "naive"},
                                   "train": {"vehicles": [{"kind": "tank_wagon", "count": 2}]}}],
                         ids=["single-wagon", "naive"])
def test_bad_implicit_liquid_settings_name_the_setting(data):
    from railslosh.build import plan
    from railslosh.errors import ScenarioError

    with pytest.raises(ScenarioError, match="coupling.liquid"):
        plan(scenario_from_dict({"slosh": {"model": "mechanical"}, **data}))


def test_the_summary_reports_the_energy_balance_and_refuses_what_it_cannot_balance():
    """``output.energy_balance = true``: the summary's residual (implicit liquid, 3 s) is small
    and not zero; a gradient profile or a CFD wagon is a one-line error naming the setting."""
    import railslosh
    from railslosh.build import build
    from railslosh.errors import ScenarioError

    data = {"run": {"initial_speed": 27.78, "end_time": 3.0, "rtol": 1e-6, "atol": 1e-8},
            "slosh": {"model": "mechanical"}, "coupling": {"liquid": "implicit"},
            "output": {"energy_balance": True, "figures": False},
            "train": {"vehicles": [{"kind": "vehicle", "preset": "db151"}, {"kind": "tank_wagon", "count": 2}]}}
    s = railslosh.simulate(scenario_from_dict(data)).summary
    assert 0.0 < s["energy_balance_residual"] < 1e-5
    assert s["energy_dissipated_J"] > 1e6
    for bad in ({"track": {"profile": [[0.0, 0.0], [500.0, 10.0]]}},
                {"train": {"vehicles": [{"kind": "vehicle", "preset": "db151"},
                                        {"kind": "tank_wagon", "slosh_model": "cfd"}]}}):
        with pytest.raises(ScenarioError, match="output.energy_balance"):
            build(scenario_from_dict({**data, **bad, "slosh": {"model": "mechanical", "cells": 1000}}))
