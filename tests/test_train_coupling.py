"""The train's liquid exchange as one coupled system (``railslosh/train_coupling.py``, issue #25
item 3): iterated coupling over the whole train (``coupling.iterations``, Aitken) converges to
the fine-step solution that the explicit exchange approaches only at first order, and couplings
with no viscous damping (a linear spring, the screw coupling's hysteretic buffers) stay stable
with the mechanical liquid over a whole stop.

The case: a locomotive and two tank wagons, 100 km/h, the emergency brake in P propagating at
250 m/s from the front (the wagons brake later than the locomotive: asymmetric)."""

from __future__ import annotations

import numpy as np
import pytest

from railslosh.build import build
from railslosh.scenario import scenario_from_dict


def _train(dt: float, iterations: int, end: float, coupling: dict, rtol: float = 1e-6):
    data = {"run": {"initial_speed": 27.78, "end_time": end, "exchange_step": dt, "rtol": rtol, "atol": 1e-8},
            "slosh": {"model": "mechanical"}, "coupling": {"iterations": iterations, "tolerance": 1e-9},
            "train": {"vehicles": [{"kind": "vehicle", "preset": "db151"}, {"kind": "tank_wagon", "count": 2}],
                      "coupling": coupling}}
    return build(scenario_from_dict(data))[1]


def _run(dt: float, iterations: int, end: float = 4.0,
         coupling: dict | None = None, rtol: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Coupler forces at every exchange step (steps, 2), N, and the vehicles' final positions, m."""
    m = _train(dt, iterations, end, coupling or {"kind": "linear", "stiffness": 5e6, "damping": 0.0}, rtol)
    forces = []
    for _ in range(int(round(end / dt))):
        m.advance(dt)
        forces.append(m.sample()["coupler_force"].copy())
    return np.array(forces), m.sample()["vehicle_x"]


def test_iterated_coupling_of_a_train_converges_where_the_explicit_lags():
    """Against the iterated solution at 0.005 s: the explicit exchange's error halves with the
    step (first order: the lag), and the iterated exchange at 0.02 s is far closer than the
    explicit at the same step (measured: coupler force 19 N against 358 N, positions 1.1e-5 m
    against 4.4e-3 m)."""
    ref_f, ref_x = _run(0.005, 30)
    err = {}
    for it, dt in ((1, 0.02), (1, 0.01), (30, 0.02)):
        f, x = _run(dt, it)
        k = int(round(dt / 0.005))
        err[it, dt] = (float(np.max(np.abs(f - ref_f[k - 1::k]))), float(np.max(np.abs(x - ref_x))))
    assert 1.6 < err[1, 0.02][0] / err[1, 0.01][0] < 2.5  # first order in the exchange step
    assert 1.6 < err[1, 0.02][1] / err[1, 0.01][1] < 2.5
    assert err[30, 0.02][0] < 0.2 * err[1, 0.02][0]
    assert err[30, 0.02][1] < 0.02 * err[1, 0.02][1]
    assert np.max(np.abs(ref_f)) > 5e3  # the couplers work (kN while the brake propagates)


@pytest.mark.parametrize("coupling", [{"kind": "linear", "stiffness": 5e6, "damping": 0.0},
                                      {"kind": "screw", "damping": 0.0}], ids=["linear", "screw"])
def test_couplings_without_viscous_damping_stay_stable_with_the_mechanical_liquid(coupling):
    """60 s, through the stop and 20 s beyond, explicit exchange at 0.01 s (the liquid's
    instantaneous part in the mass matrices): the coupler forces stay bounded by what the
    braking gave them (no growth after the stop) and the train comes to rest."""
    m = _train(0.01, 1, 60.0, coupling, rtol=1e-4)
    peak_braking, peak_after, stop = 0.0, 0.0, None
    for _ in range(6000):
        m.advance(0.01)
        f = float(np.max(np.abs(m.sample()["coupler_force"])))
        stop = stop if stop is not None or m.events()["stop_time"] is None else m.t
        if stop is None:
            peak_braking = max(peak_braking, f)
        elif m.t > stop + 10.0:
            peak_after = max(peak_after, f)
    assert stop is not None and 30.0 < stop < 45.0
    assert peak_braking > 1e4 and np.all(np.isfinite(m.y))
    assert peak_after < peak_braking


def test_frozen_cargo_exchanged_in_full_and_iterated_is_the_rigid_model():
    """coupling.scheme = 'naive' (every wagon without its cargo, the cargo's whole load
    exchanged: the added-mass problem) iterated to 1e-10 over the whole train reproduces the
    monolithic model, the frozen cargo in each wagon's mass matrix: coupler forces within 0.5 %
    of their peak, positions within 2e-5 m, wheel loads within 10 N (measured: 23 N of 5.4 kN,
    5.7e-6 m, 0.93 N over 3 s at rtol 1e-8; the rest is the load's linear ramp over a step).
    The laden wagon's load-dependent brake pressure holds in both (the naive wagon's model has
    no cargo, its brake still sees the laden mass)."""
    def run(scheme: str, iterations: int):
        data = {"run": {"initial_speed": 27.78, "end_time": 2.0, "exchange_step": 0.01, "rtol": 1e-7,
                        "atol": 1e-9},
                "slosh": {"model": "rigid"}, "coupling": {"scheme": scheme, "iterations": iterations,
                                                          "tolerance": 1e-10},
                "train": {"vehicles": [{"kind": "vehicle", "preset": "db151"}, {"kind": "tank_wagon", "count": 2}],
                          "coupling": {"kind": "linear", "stiffness": 5e6, "damping": 0.0}}}
        m = build(scenario_from_dict(data))[1]
        forces = []
        for _ in range(200):
            m.advance(0.01)
            forces.append(m.sample()["coupler_force"].copy())
        s = m.sample()
        return np.array(forces), s["vehicle_x"], s["vehicle_wheel_load"], m

    f0, x0, p0, mono = run("remainder", 1)
    f1, x1, p1, naive = run("naive", 40)
    assert naive.wagons[1].w.cargo.mass == 0.0 and mono.wagons[1].w.cargo.mass > 1e4
    assert np.array_equal(naive.wagons[1].w.brake_params, mono.wagons[1].w.brake_params)
    assert np.max(np.abs(f0)) > 2e3
    assert np.max(np.abs(f1 - f0)) < 5e-3 * np.max(np.abs(f0))
    assert np.max(np.abs(x1 - x0)) < 2e-5
    assert np.nanmax(np.abs(p1 - p0)) < 10.0
