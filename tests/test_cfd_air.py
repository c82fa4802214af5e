"""The air in the tank (docs/cfd.md, "The air"): treating it as a constant-pressure void changes
the slosh force by under 1 % on the paper's braking case.

Momentum theorem for the contents of the closed rigid tank (liquid + air, both incompressible),
in the tank frame: each fluid's force on its surroundings is m (g_eff - alpha x c - omega x
(omega x c)) - 2 omega x P - dP/dt (the solver's ``momentum_balance``), and the forces between
the two fluids cancel. The air fills what the liquid leaves, so V_l c_l + V_a c_a = V_T c_T
(c_T = 0 here: the tank's centroid is O) and its momentum is P_a = -rho_a/rho_l P_l. For the
same liquid motion the total force is therefore

    F_two-phase = F_void + m_a g_eff + rho_a V_l (d^2 c_l / dt^2)      (translation only)

(= (1 - rho_a/rho_l) F_void + rho_a V_T g_eff, since F_void = m_l (g_eff - c_l'')). The extra
term is computed from the run's own liquid-centroid history. The air's pressure on the surface
also changes the liquid's motion; by two-layer linear theory (long waves, rigid lid) it shifts
the slosh frequency by -rho_a / (2 rho_l (1 - fill)) and so changes the force by at most about
|d omega / omega| (1 + omega t) of its peak over a time t (amplitude and phase drift).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from railslosh.scenario import scenario_from_dict
from railslosh.simulation import simulate
from railslosh.tank import build_tank

RHO_AIR = 1.204  # kg/m^3, dry air at 20 degC and 101.325 kPa
RHO_L = 1000.0
G = 9.81
T_END = 6.0  # s: contains the peak of |F_x| (t = 4.4 s at 50 %, 5.0 s at 30 %)
K = 10  # second differences of the centroid over +-K exchange steps (0.1 s)


def _paper_case(fill: float):
    """The paper's tank (examples/paper.toml) under prescribed braking, about 6,000 cells."""
    return scenario_from_dict({
        "tank": {"shape": "cylinder", "length": 12.5, "radius": 1.285},
        "liquid": {"fill": fill, "density": RHO_L, "viscosity": 1e-3},
        "slosh": {"model": "cfd", "cells": 6000},
        "run": {"mode": "prescribed", "end_time": T_END, "exchange_step": 0.01, "gravity": G},
        "motion": {"kind": "braking", "initial_speed": 5.0, "deceleration": 0.6, "ramp_time": 1.0},
        "output": {"figures": False},
    })


def _second_difference(c: np.ndarray, dt: float) -> np.ndarray:
    """(c[i+K] - 2 c[i] + c[i-K]) / (K dt)^2: c'' averaged with a triangular weight over
    +-0.1 s (the 1-step difference carries the jumps of the VOF centroid when cells change
    status); the slosh periods are 5-8 s, so the smoothing costs (0.1 omega)^2 / 12 < 1e-3."""
    return (c[2 * K:] - 2 * c[K:-K] + c[:-2 * K]) / (K * dt) ** 2


def _triangle(x: np.ndarray) -> np.ndarray:
    """The same triangular average applied to a sampled quantity (aligned with the above)."""
    w = np.concatenate([np.arange(1, K + 1), np.arange(K - 1, 0, -1)]).astype(float)
    return np.convolve(x[1:-1], w / w.sum(), mode="valid")


@pytest.mark.parametrize("fill", [0.5, 0.3])
def test_air_changes_slosh_force_by_under_one_percent(fill: float) -> None:
    sc = _paper_case(fill)
    res = simulate(sc)
    assert res.summary["complete"]
    ds = res.timeseries
    tank = build_tank(sc.tank)
    lo, hi = tank.bounds()
    assert np.allclose(lo, -hi)  # a tank symmetric about O: its centroid c_T = 0

    t = ds["time"].values
    dt = float(t[1] - t[0])
    V_l = float(ds["liquid_volume"].values[0])
    V_a = tank.volume - V_l
    m_l, m_a = RHO_L * V_l, RHO_AIR * V_a
    g_eff = np.stack([-ds["a"].values, np.zeros_like(t), np.full_like(t, G)], axis=1)
    F = np.stack([ds[k].values for k in ("F_fx", "F_fy", "F_fz")], axis=1)
    cg = np.stack([ds[k].values for k in ("cg_x", "cg_y", "cg_z")], axis=1)
    acc = _second_difference(cg, dt)  # liquid centroid acceleration in the tank frame
    mid = slice(K, len(t) - K)

    # the air's force: its weight in g_eff and the reaction of its motion, which mirrors the
    # liquid's: -dP_a/dt = rho_a V_l c_l''
    dF = m_a * g_eff[mid] + RHO_AIR * V_l * acc
    rel_x = np.abs(dF[:, 0]).max() / np.abs(F[:, 0]).max()
    rel_z = np.abs(dF[:, 2] / F[mid, 2]).max()

    # the centroid history is the liquid's momentum history: m_l c_l'' against m_l g_eff - F_wall
    inertial_wall = np.stack([_triangle(m_l * g_eff[:, q] - F[:, q]) for q in range(3)], axis=1)
    mismatch = np.sqrt(np.mean((m_l * acc[:, 0] - inertial_wall[:, 0]) ** 2)) / np.abs(F[:, 0]).max()
    # the same extra force from the identity F_2ph = (1 - r) F_void + rho_a V_T g_eff
    r = RHO_AIR / RHO_L
    dF_wall = np.stack([_triangle(RHO_AIR * tank.volume * g_eff[:, q] - r * F[:, q]) for q in range(3)], axis=1)
    rel_x_wall = np.abs(dF_wall[:, 0]).max() / np.abs(F[:, 0]).max()

    # effect on the liquid's motion, two-layer long-wave theory: omega^2 = g k^2 (A/b) (1 - r) /
    # (1 + r A_l / A_a) with A_l / A_a = fill / (1 - fill), so d omega / omega = -r / (2 (1 - fill))
    R, L = sc.tank.radius, sc.tank.length
    depth = tank.height_for_fill(fill)
    b = 2.0 * math.sqrt(R * R - (R - depth) ** 2)  # free-surface width
    omega1 = math.pi / L * math.sqrt(G * fill * math.pi * R * R / b)  # first longitudinal mode
    shift = r / (2.0 * (1.0 - fill))
    motion_bound = shift * (1.0 + omega1 * T_END)

    print(f"\nfill {fill:.0%}: m_l = {m_l:.0f} kg, m_air = {m_a:.1f} kg, max|F_x| = {np.abs(F[:, 0]).max():.0f} N; "
          f"air force: max|dF_x|/max|F_x| = {rel_x:.3%} (from the wall force: {rel_x_wall:.3%}), "
          f"max|dF_z/F_z| = {rel_z:.3%}; centroid vs wall inertia RMS {mismatch:.2%} of max|F_x|; "
          f"liquid motion: |d omega/omega| = {shift:.3%}, omega_1 = {omega1:.3f} rad/s, "
          f"bound over {T_END:g} s {motion_bound:.2%}")

    assert rel_x < 0.01
    assert rel_z < 0.01
    assert rel_x_wall < 0.01
    # what the numbers should be: at least the air's weight share m_a/m_l (the steady part of
    # dF/F in both directions), and not far above it
    assert m_a / m_l * 0.9 < rel_z < 2 * m_a / m_l
    assert rel_x < 2 * (m_a / m_l + r)
    assert mismatch < 0.03
    assert rel_x + motion_bound < 0.01
