"""Two-phase air (slosh.gas = "air", railslosh/slosh/cfd/two_phase.py, docs/cfd.md "Two-phase
air") against independent expectations:

- at rest, each phase's hydrostatic pressure is exact (slope rho g in the liquid and in the
  gas, and the jump g h (theta rho_l + (1 - theta) rho_g) across the interface), nothing
  moves, and the reported force is the weight of the contents (liquid and gas) to round-off;
- two-layer linear sloshing with a rigid lid (Lamb, Hydrodynamics, art. 231, a closed box):
  omega^2 = g k (rho_l - rho_g) / (rho_l coth(k h_l) + rho_g coth(k h_g));
- the paper's 50 % braking changes by well under 1 % with the air (docs/cfd.md "The air":
  m_a / m_l = 0.12 %, the liquid-motion part below 0.7 % over 6 s), while the void's
  roof-impact spike at 95 % (4.5 m_f a on this grid, docs/cfd-journal.md) is cushioned.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import paper_scenario  # the paper's wagon (wagon.preset = "paper")
from scipy.optimize import curve_fit

from railslosh.errors import ScenarioError
from railslosh.simulation import simulate
from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, SolverSettings, box_grid

G = 9.81
RHO_L = 1000.0
RHO_AIR = 1.204


def _box(n: tuple[int, int, int], fill: float, rho_g: float = RHO_AIR, size=(2.0, 0.8, 0.8)) -> CFDModel:
    return CFDModel(box_grid(*size, n=n), fill, RHO_L, 1e-3, G, settings=SolverSettings(gas="air", gas_density=rho_g))


@pytest.mark.parametrize(("fill", "nz"), [(0.5, 8), (0.45, 8), (0.3, 10), (0.95, 60), (0.93, 60)])
def test_rest_is_hydrostatic_in_both_phases(fill: float, nz: int) -> None:
    m = _box((6, 3, nz), fill)
    st = TankState.at_rest(G)
    m.initialize(st)
    for i in range(200):
        loads = m.advance(TankMotion(i * 0.01, 0.01, st, st))
    s = m.solver
    h = s.h[2]
    m_gas = RHO_AIR * (s.open_volume - s.liquid_volume())
    weight = (m.mass + m_gas) * G
    assert s.speeds().max() < 1e-7
    assert abs(loads.force[2] / weight - 1) < 1e-9
    # the bare wall integral, which the rest offset does not touch: the liquid's weight and the
    # air's less the half-cell step from the top gas cells' centres to the roof (docs/cfd.md)
    wall_z = loads.extra["wall_force_z"]
    assert m.mass * G + 0.5 * m_gas * G < wall_z <= (m.mass + m_gas) * G * (1 + 1e-9)
    assert np.abs(loads.force[:2]).max() < 1e-7 * weight  # the pressure tolerance's velocity (< 1e-7 m/s)
    assert np.abs(loads.moment).max() < 1e-7 * weight
    # z points down: the gas on top (small k); kl the first liquid cell of the pressure solve
    col_p, col_f = s.p[2, 1, :], s.f[2, 1, :]
    kl = int(np.argmax(s.liquid[2, 1, :] > 0))
    assert kl >= 3  # at least two gas steps to check
    np.testing.assert_allclose(np.diff(col_p[:kl]), RHO_AIR * G * h, rtol=1e-4)  # the solver tolerance: ~1e-6 Pa
    np.testing.assert_allclose(np.diff(col_p[kl:]), RHO_L * G * h, rtol=1e-7)
    # across the interface: theta, the surface's height above the centre of kl in cells
    theta = col_f[kl] - 0.5 + col_f[kl - 1]
    expected = G * h * (theta * RHO_L + (1 - theta) * RHO_AIR)
    assert abs((col_p[kl] - col_p[kl - 1]) / expected - 1) < 1e-6
    assert abs(m.diagnostics()["liquid_volume_drift_rel"]) < 1e-10


def test_rest_on_a_cut_cell_cylinder() -> None:
    """The paper's tank (cut cells), 70 %, 2,000 target cells: the contents' weight to 1e-6."""
    sc = paper_scenario({
        "tank": {"shape": "cylinder", "length": 12.5, "radius": 1.285},
        "liquid": {"fill": 0.7, "density": RHO_L, "viscosity": 1e-3},
        "slosh": {"model": "cfd", "cells": 2000, "gas": "air"},
        "run": {"mode": "prescribed", "end_time": 1.0, "exchange_step": 0.01, "gravity": G},
        "motion": {"kind": "braking", "initial_speed": 0.0, "deceleration": 0.0, "ramp_time": 1.0},
        "output": {"figures": False},
    })
    from railslosh.build import build

    m = build(sc)[1].slosh
    st = TankState.at_rest(G)
    m.initialize(st)
    for i in range(100):
        loads = m.advance(TankMotion(i * 0.01, 0.01, st, st))
    s = m.solver
    weight = (s.liquid_volume() * RHO_L + (s.open_volume - s.liquid_volume()) * RHO_AIR) * G
    assert abs(loads.force[2] / weight - 1) < 1e-6
    assert abs(loads.force[0]) < 1e-6 * weight
    assert abs(loads.moment[1]) < 1e-6 * weight * 1.285
    assert s.speeds().max() < 1e-6


def test_volume_is_conserved_when_the_liquid_reaches_the_reference_cell() -> None:
    """95 % in the cylinder, 3,000 target cells, braking: the liquid reaches the pinned cell
    (the highest open cell, in the gas at rest) at the roof; the divergence the pin absorbs
    goes into the volume account too (before: a drift of 2.4e-8 over 2 s, the void's level
    being 1e-11)."""
    sc = _paper_braking("air", fill=0.95, end=2.0, cells=3000)
    from railslosh.build import build

    m = build(sc)[1].slosh
    dt, a = 0.01, 0.49

    def state(t: float) -> TankState:
        return TankState(np.array([a * (1 - np.exp(-t)), 0.0, G]), np.zeros(3), np.zeros(3))

    m.initialize(state(0.0))
    s = m.solver
    assert s.f[s.poisson.pin] < 0.5  # in the gas at rest (a gas cell of the liquid mask)
    pin_wet = 0
    for i in range(200):
        m.advance(TankMotion(i * dt, dt, state(i * dt), state((i + 1) * dt)))
        pin_wet += int(s.liquid[s.poisson.pin])
    assert pin_wet > 0  # the case does what it is meant to
    assert abs(m.diagnostics()["liquid_volume_drift_rel"]) < 1e-12


def _two_layer(k: float, r: float, hl: float, hg: float) -> float:
    return float(np.sqrt(G * k * (1 - r) / (1 / np.tanh(k * hl) + r / np.tanh(k * hg))))


def _release(gas: str, rho_g: float, t_end: float) -> tuple[np.ndarray, np.ndarray]:
    """1 m long, 1 m high 2-D box half full, released from a 1 degree tilt: the liquid centroid x(t)."""
    m = CFDModel(box_grid(1.0, 0.1, 1.0, n=(16, 1, 16)), 0.5, RHO_L, 1e-3, G,
                 settings=SolverSettings(gas=gas, gas_density=rho_g))
    ang = np.radians(1.0)
    m.initialize(TankState(np.array([G * np.sin(ang), 0.0, G * np.cos(ang)]), np.zeros(3), np.zeros(3)))
    st = TankState.at_rest(G)
    dt = 0.01
    xs = [m.advance(TankMotion(i * dt, dt, st, st)).centroid[0] for i in range(int(round(t_end / dt)))]
    assert abs(m.diagnostics()["liquid_volume_drift_rel"]) < 1e-10
    return dt * np.arange(1, len(xs) + 1), np.array(xs)


def _fit_omega(t: np.ndarray, x: np.ndarray, om1: float, om3: float) -> float:
    def model(t, a, w, p, gam, b, w3, p3, c):  # noqa: ANN001, ANN202
        return a * np.exp(-gam * t) * np.cos(w * t + p) + b * np.cos(w3 * t + p3) + c

    popt, _ = curve_fit(model, t, x, p0=[x[0], om1, 0.0, 0.0, 0.03 * x[0], om3, 0.0, 0.0], maxfev=20000)
    return float(popt[1])


def test_two_layer_sloshing_frequency() -> None:
    """A heavy gas (rho_g / rho_l = 0.1) lowers the first mode by 9.5 % (two-layer theory,
    h_l = h_g = 0.5 m: omega ratio sqrt((1 - r) / (1 + r)) = 0.9045). Measured at 16 cells per
    half wavelength: 4.782 rad/s against 4.809 (-0.57 %; -0.30 % at 32 cells), and the ratio to
    the void's 0.9027 (theory 0.9045). The void alone is at -0.36 %."""
    k = np.pi
    om = {}
    for gas, rho_g in (("void", RHO_AIR), ("air", 100.0)):
        r = 0.0 if gas == "void" else rho_g / RHO_L
        om1, om3 = _two_layer(k, r, 0.5, 0.5), _two_layer(3 * k, r, 0.5, 0.5)
        t, x = _release(gas, rho_g, 4 * 2 * np.pi / om1)
        om[gas] = _fit_omega(t, x, om1, om3)
        assert abs(om[gas] / om1 - 1) < 0.01
    theory = _two_layer(k, 0.1, 0.5, 0.5) / _two_layer(k, 0.0, 0.5, 0.5)
    assert abs(om["air"] / om["void"] / theory - 1) < 0.005


def _paper_braking(gas: str, fill: float = 0.5, end: float = 6.0, cells: int = 6000):
    return paper_scenario({
        "tank": {"shape": "cylinder", "length": 12.5, "radius": 1.285},
        "liquid": {"fill": fill, "density": RHO_L, "viscosity": 1e-3},
        "slosh": {"model": "cfd", "cells": cells, "gas": gas},
        "run": {"mode": "prescribed", "end_time": end, "exchange_step": 0.01, "gravity": G},
        "motion": {"kind": "braking", "initial_speed": 5.0, "deceleration": 0.6, "ramp_time": 1.0},
        "output": {"figures": False},
    })


def test_air_at_half_fill_changes_the_loads_by_under_one_percent() -> None:
    """Measured: peak |F_x| -0.11 % against the void (6,000 target cells, 6 s; -0.12 % at
    20,000); F_z at rest up by m_a / m_l = 0.12 % exactly (the air's weight)."""
    ds = {gas: simulate(_paper_braking(gas)).timeseries for gas in ("void", "air")}
    fx = {g: np.abs(d["F_fx"].values).max() for g, d in ds.items()}
    assert abs(fx["air"] / fx["void"] - 1) < 0.01
    fz0 = {g: float(d["F_fz"].values[0]) for g, d in ds.items()}
    v_l = float(ds["air"]["liquid_volume"].values[0])
    from railslosh.tank import build_tank

    v_gas = build_tank(_paper_braking("air").tank).volume - v_l
    assert abs(fz0["air"] / fz0["void"] - 1 - RHO_AIR * v_gas / (RHO_L * v_l)) < 2e-5
    dfz = np.abs(ds["air"]["F_fz"].values - ds["void"]["F_fz"].values).max()
    assert dfz < 0.005 * fz0["void"]


def _box95(gas: str, end: float) -> np.ndarray:
    """validation/openfoam_95.py's case on its coarse grid (h = 0.1285 m), F_x / (m_f a)."""
    from railslosh.build import build

    a_max, tau, v0 = 0.49, 1.0, 5.0
    sc = paper_scenario({
        "tank": {"shape": "box", "length": 12.5, "width": 0.514, "height": 2.57},
        "liquid": {"fill": 0.95, "density": RHO_L, "viscosity": 1e-3},
        "slosh": {"model": "cfd", "gas": gas, "cell_size": 0.1285},
        "run": {"mode": "prescribed", "end_time": end, "exchange_step": 0.01, "gravity": G},
        "motion": {"kind": "braking", "initial_speed": v0, "deceleration": a_max, "ramp_time": tau},
    })
    m = build(sc)[1].slosh

    def state(t: float) -> TankState:
        return TankState(np.array([a_max * (1 - np.exp(-t / tau)), 0.0, G]), np.zeros(3), np.zeros(3))

    m.initialize(state(0.0))
    dt = 0.01
    fx = [m.advance(TankMotion(i * dt, dt, state(i * dt), state((i + 1) * dt))).force[0]
          for i in range(int(round(end / dt)))]
    return np.array(fx) / (m.mass * a_max)


def test_air_cushions_the_roof_impact_at_95_percent() -> None:
    """The first 3 s (the void's roof impact at 1.97 s: 4.5 m_f a in one exchange step): with
    the air no exchange step is above 2 m_f a (measured 1.32 at 2.04 s over 20 s on this grid;
    interFoam 1.01 on the same grid, 1.08 on the finer, docs/cfd-journal.md)."""
    air = _box95("air", 3.0)
    void = _box95("void", 3.0)
    assert np.abs(void).max() > 3.0  # the void's spike: what the air must remove
    assert np.abs(air).max() < 1.5
    assert air[-50:].mean() > 0.8  # and the liquid still pushes forward with about m_f a


def test_gas_density_must_be_below_the_liquids() -> None:
    with pytest.raises(ScenarioError, match=r"slosh.gas_density = 95.*must be below liquid.density = 50"):
        paper_scenario({"slosh": {"model": "cfd", "gas": "air", "gas_density": 95.0}, "liquid": {"density": 50.0}})
