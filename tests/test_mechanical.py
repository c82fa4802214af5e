"""Mechanical analogue: step response against linear modal superposition and the
rectangular-tank series (validation-data.md sections 1 and 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railslosh.scenario import LiquidConfig, Scenario, SloshConfig, TankConfig
from railslosh.slosh.base import TankMotion, TankState, registry
from railslosh.slosh.mechanical import MechanicalModel
from railslosh.slosh.modal import compute_modes
from railslosh.slosh.rigid import frozen_liquid
from railslosh.tank import build_tank

G = 9.81
RHO = 1000.0
L, W, H, DEPTH = 2.0, 0.4, 1.0, 0.5


@pytest.fixture(scope="module")
def box():
    tank = build_tank(TankConfig(shape="box", length=L, width=W, height=H))
    modal = compute_modes(tank, DEPTH / H, RHO, G, n_modes=3, cells=(160, 2, 48))
    return tank, modal


def braking(a: float) -> TankState:
    return TankState(np.array([a, 0.0, G]), np.zeros(3), np.zeros(3))


def run_step(model: MechanicalModel, a0: float, t_end: float, dt: float = 0.01):
    model.initialize(TankState.at_rest(G))
    st = braking(a0)
    t, ts, loads = 0.0, [], []
    while t < t_end - 1e-12:
        loads.append(model.advance(TankMotion(t, dt, st, st)))
        t += dt
        ts.append(t)
    return np.array(ts), loads


def test_step_deceleration_matches_modal_superposition_and_box_series(box):
    tank, modal = box
    model = MechanicalModel(frozen_liquid(tank, DEPTH / H, RHO), modal, None, 3)
    a0 = 0.5
    T1 = 1 / modal.longitudinal[0].frequency_hz
    t, loads = run_step(model, a0, 2.5 * T1)
    F = np.array([lo.force[0] for lo in loads])
    m = model.mass
    own = a0 * (m - sum(md.modal_mass_kg * np.cos(md.omega * t) for md in modal.longitudinal))
    assert np.max(np.abs(F - own)) < 1e-10 * m * a0
    # closed-form series (validation-data.md section 1), first three odd modes
    series = np.full_like(t, m * a0)
    for n in (1, 3, 5):
        k = n * math.pi / L
        w = math.sqrt(G * k * math.tanh(k * DEPTH))
        frac = 8 * math.tanh(k * DEPTH) / (n**3 * math.pi**3 * DEPTH / L)
        series -= a0 * m * frac * np.cos(w * t)
    assert np.max(np.abs(F - series)) < 1e-2 * m * a0
    # no lateral force, no roll or yaw in straight braking; vertical force = weight
    assert max(abs(lo.force[1]) for lo in loads) < 1e-9 * m
    assert max(abs(lo.moment[0]) for lo in loads) < 1e-9 * m
    assert max(abs(lo.force[2] - m * G) for lo in loads) < 1e-9 * m


def test_release_after_finite_deceleration(box):
    """After the deceleration ends at T: F = a0 sum m_n [cos w_n (t - T) - cos w_n t]."""
    tank, modal = box
    model = MechanicalModel(frozen_liquid(tank, DEPTH / H, RHO), modal, None, 3)
    model.initialize(TankState.at_rest(G))
    a0, dt, T = 0.4, 0.01, 0.73
    t = 0.0
    out = []
    while t < 3.0 - 1e-12:
        s0 = braking(a0 if t < T - 1e-12 else 0.0)
        s1 = braking(a0 if t + dt < T + 1e-12 else 0.0)
        loads = model.advance(TankMotion(t, dt, s0, s1))
        t += dt
        if t > T + 1e-9:
            out.append((t, loads.force[0]))
    tt, F = np.array(out).T
    expect = a0 * sum(md.modal_mass_kg * (np.cos(md.omega * (tt - T)) - np.cos(md.omega * tt))
                      for md in modal.longitudinal)
    assert np.max(np.abs(F - expect)) < 1e-9 * model.mass * a0


def test_rest_and_steady_tilt_limits(box):
    """At rest: weight only. Damped and held: F = m a and the linear quasi-static moment,
    first moment rho W L^3 tan / 12 (box closed form, small tilt)."""
    tank, modal = box
    model = MechanicalModel(frozen_liquid(tank, DEPTH / H, RHO), modal, 1e-3, 3)
    m = model.mass
    rest = model.initialize(TankState.at_rest(G))
    assert rest.force == pytest.approx([0, 0, m * G], abs=1e-9 * m)
    assert rest.moment == pytest.approx(np.zeros(3), abs=1e-9 * m)
    a = 0.3
    steady = model.initialize(braking(a))  # oscillators at their static deflection
    assert steady.force == pytest.approx([m * a, 0, m * G], rel=1e-12)
    xc = (a / G) * L * L / (12 * DEPTH)
    zc = H / 2 - DEPTH / 2
    assert steady.centroid[0] == pytest.approx(xc, rel=1e-2)
    assert steady.moment[1] == pytest.approx(zc * m * a - xc * m * G, rel=1e-2)


def test_viscous_damping_scales_with_sqrt_nu(box):
    tank, modal = box
    fr = frozen_liquid(tank, DEPTH / H, RHO)
    z1 = MechanicalModel(fr, modal, 1e-6, 3).zeta
    z2 = MechanicalModel(fr, modal, 1e-4, 3).zeta
    assert np.all(z1 > 0)
    assert z2 == pytest.approx(10 * z1, rel=1e-12)
    # closed form for the first mode: 1/2 sqrt(nu / (2 w)) * wall integral ratio (by hand)
    k = math.pi / L
    w = math.sqrt(G * k * math.tanh(k * DEPTH))
    c2 = math.cosh(k * DEPTH) ** 2
    walls = (k * k * L * W / (2 * c2) + k * L * math.tanh(k * DEPTH)
             + 2 * k * k * W * (math.sinh(2 * k * DEPTH) / (4 * k) - DEPTH / 2) / c2)
    zeta = 0.5 * math.sqrt(1e-6 / (2 * w)) * walls / (k * math.tanh(k * DEPTH) * W * L / 2)
    assert z1[0] == pytest.approx(zeta, rel=2e-2)
    # free decay: the envelope of mode 1 falls as exp(-zeta w t)
    model = MechanicalModel(fr, modal, 1e-2, 1)
    model.initialize(braking(0.3))
    rest = TankState.at_rest(G)
    d0 = model.d[0]
    T1 = 2 * math.pi / math.sqrt(model.lam[0] * G)
    dt = T1 / 200
    for i in range(2000):  # ten periods
        model.advance(TankMotion(i * dt, dt, rest, rest))
    w, z = math.sqrt(model.lam[0] * G), model.zeta[0]
    wd = w * math.sqrt(1 - z * z)
    t = 10 * T1
    expect = d0 * math.exp(-z * w * t) * (math.cos(wd * t) + z * w / wd * math.sin(wd * t))
    assert model.d[0] == pytest.approx(expect, rel=1e-9)
    assert abs(model.d[0]) < 0.9 * abs(d0)  # viscosity matters


def test_from_scenario_default_tank():
    sc = Scenario(wagon={"preset": "paper"}, liquid=LiquidConfig(fill=0.5),
                  slosh=SloshConfig(model="mechanical", modes=2))
    tank = build_tank(sc.tank)
    model = registry()["mechanical"].from_scenario(sc, tank)
    assert isinstance(model, MechanicalModel)
    assert model.m.size == 4
    assert np.all(model.m < model.mass)
    saved = model.checkpoint()
    st = braking(0.5)
    a = model.advance(TankMotion(0.0, 0.5, st, st)).force.copy()
    model.restore(saved)
    b = model.advance(TankMotion(0.0, 0.5, st, st)).force
    assert a == pytest.approx(b, rel=1e-14)
    diag = model.diagnostics()
    assert diag["f_x1_hz"] == pytest.approx(0.124, abs=0.005)
    assert diag["f_y1_hz"] == pytest.approx(0.512, abs=0.005)


def test_surface_rise_ratio_of_a_steady_tilt(box):
    """Under a steady deceleration a the linear free surface tilts by a/g and rises (a/g) L/2 at
    the end walls: the analogue's first moment (oscillators at their static deflection plus the
    static correction) gives that over the depth, to the modal grid's accuracy."""
    tank, modal = box
    model = MechanicalModel(frozen_liquid(tank, DEPTH / H, RHO), modal, None, 3)
    a = 0.5
    loads = model.initialize(braking(a))
    expected = (a / G) * (L / 2) / DEPTH
    assert loads.extra["surface_rise_ratio"] == pytest.approx(expected, rel=2e-3)
    model.ullage = 0.25  # a shallower ullage than depth bounds the ratio instead
    assert model.initialize(braking(a)).extra["surface_rise_ratio"] == pytest.approx(2 * expected, rel=2e-3)


@pytest.mark.parametrize("opening, reach, compartment", [
    ("none", 0.7, 2),     # closed: each compartment tilts about its own mean; the front one is 1.4 m long
    ("segment", 1.0, None),  # connected below the surface: one plane over the tank, L / 2 at both end walls
])
def test_surface_rise_per_compartment(opening, reach, compartment):
    """Issue #25 item 4: the linear range per compartment. A box with a baffle off centre
    (x = -0.4 m: compartments of 0.6 and 1.4 m, rear to front) under a steady deceleration:
    behind a closed baffle each compartment's surface tilts by a/g about its own mean and
    rises (a/g) L_k / 2 at its walls, the longer (front) compartment's the larger; with a
    bottom opening the liquid is one volume and its surface one plane, (a/g) L / 2. The whole
    surface's sqrt(3 I_S / A_S) gave 0.61 m for the closed case, 13 % short."""
    tank = build_tank(TankConfig(shape="box", length=L, width=W, height=H,
                                 baffles=[{"x": -0.4, "opening": opening, "size": 0.1}]))
    modal = compute_modes(tank, DEPTH / H, RHO, G, n_modes=3, cells=(160, 2, 48))
    model = MechanicalModel(frozen_liquid(tank, DEPTH / H, RHO), modal, None, 3)
    a = 0.5
    loads = model.initialize(braking(a))
    ratio, rise, k = model.surface_rise(model._first)
    assert rise == pytest.approx((a / G) * reach, rel=1e-6)
    assert ratio == pytest.approx(loads.extra["surface_rise_ratio"]) and ratio == pytest.approx(rise / DEPTH)
    assert k == compartment or (compartment is None and k in (1, 2))
    model.record_rise(model._first)
    diag = model.diagnostics()
    assert diag["max_surface_rise_m"] == pytest.approx(rise) and diag["max_surface_rise_compartment"] == k
