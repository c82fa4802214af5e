"""One vehicle participant (``railslosh/tank_wagon.py``, issue #25 item 3): a single wagon is a
one-wagon train, bit for bit, for every slosh model with the default integrator (the brake
reaching the wagon when the single wagon's does: ``brake_propagation_speed = inf``), and the
train's batched exchange of the mechanical analogue computes the single wagon's numbers.

The case is asymmetric on purpose: a pneumatic brake on a 6 per-mille down gradient (gravity
along the track, the brake's dead time and fill law), so a term with a flipped sign or left out
on one side only shows in the states."""

from __future__ import annotations

import numpy as np
import pytest

from railslosh.build import build
from railslosh.scenario import scenario_from_dict
from railslosh.wagon import layout as L

N = L.N_DOF
BASE = {"run": {"initial_speed": 20.0, "end_time": 1.0, "exchange_step": 0.01},
        "brake": {"kind": "pneumatic", "position": "P"},
        "track": {"gradient": -6.0}}
SLOSH = {"rigid": {"model": "rigid"}, "quasi_static": {"model": "quasi_static"},
         "mechanical": {"model": "mechanical"}, "cfd": {"model": "cfd", "cells": 1200}}


def _pair(slosh: dict, steps: int, coupling: dict | None = None):
    base = {**BASE, "coupling": coupling or {}}
    single = build(scenario_from_dict({**base, "slosh": slosh}))[1]
    train = build(scenario_from_dict({**base, "slosh": slosh, "train": {
        "vehicles": [{"kind": "tank_wagon"}], "brake_propagation_speed": float("inf")}}))[1]
    out = []
    for _ in range(steps):
        single.advance(0.01)
        train.advance(0.01)
        out.append((single.y.copy(), train.y.copy()))
    return single, train, out


@pytest.mark.parametrize("name", list(SLOSH))
def test_a_single_wagon_is_a_one_wagon_train_bit_for_bit(name):
    """The state after every exchange step, the liquid's loads and the exchanged load ramp are
    equal to the last bit; the liquid moved (it is not a case where nothing happens)."""
    steps = 30 if name == "cfd" else 250
    single, train, states = _pair(SLOSH[name], steps)
    assert train.solo
    for k, (a, b) in enumerate(states):
        assert np.array_equal(a, b), f"{name}: states differ after step {k + 1}"
    w = train.wagons[0]
    assert np.array_equal(single.part.ext, w.ext) and np.array_equal(single.part.ext_prev, w.ext_prev)
    f1, m1 = single.loads.force, single.loads.moment
    f2, m2 = w.load_vectors()
    assert np.array_equal(f1, f2) and np.array_equal(m1, m2)
    v = states[-1][0][N + L.X]
    if name != "cfd":  # braking by 2.5 s; the CFD case stops at 0.3 s, in the brake's dead time
        assert v < 20.0 - 0.1
    if name != "rigid":  # the liquid is exchanged (the gradient and the brake move it)
        assert abs(float(f1[0])) > 1.0 and np.any(w.ext != 0.0)


@pytest.mark.parametrize("name", ["quasi_static", "mechanical"])
def test_iterated_coupling_of_a_one_wagon_train_is_the_single_wagons(name):
    """``coupling.iterations`` > 1: one ``coupling.Coupler`` serves the single wagon and the
    whole train (``train_coupling``); with one wagon they iterate to the same bits."""
    single, train, states = _pair(SLOSH[name], 120, {"iterations": 12, "tolerance": 1e-7})
    for k, (a, b) in enumerate(states):
        assert np.array_equal(a, b), f"{name}: states differ after step {k + 1}"
    assert np.array_equal(single.part.ext, train.wagons[0].ext)


def test_the_one_wagon_train_takes_the_batched_mechanical_exchange():
    """The one-wagon train's mechanical liquid goes through the batched Numba exchange
    (``train_exchange``), which therefore computes the single wagon's per-wagon numbers."""
    train = build(scenario_from_dict({**BASE, "slosh": {"model": "mechanical"}, "train": {
        "vehicles": [{"kind": "tank_wagon"}], "brake_propagation_speed": float("inf")}}))[1]
    assert train._batch is not None


def test_the_mechanical_liquid_has_its_sloshing_masses_in_the_single_wagon_too():
    """The single wagon takes the mechanical analogue's instantaneous response into its mass
    matrix as a train's wagon does: A[x, x] = -sum of the longitudinal sloshing masses."""
    m = build(scenario_from_dict({**BASE, "slosh": {"model": "mechanical"}}))[1]
    s = m.slosh
    sloshing = float(sum(mass for mass, a in zip(s.m, s.axis, strict=True) if a == 0))
    assert sloshing > 0.1 * s.mass
    assert m.part.A[L.X, L.X] == pytest.approx(-sloshing, rel=1e-6)
