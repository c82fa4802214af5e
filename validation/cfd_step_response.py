"""Linear response to a step deceleration (validation-data.md section 1).

A 2-D rectangular tank (L = 1 m, depth h = 0.5 m, water) at rest is decelerated by a
small step a0 at t = 0. Linear potential theory gives the liquid's horizontal force on
the tank

    F(t) = a0 [m - sum_n m_n cos(omega_n t)],   m_n / m = 8 tanh(k_n h) / ((2i-1)^3 pi^3 h / L)

(odd modes n = 2i - 1, k_n = n pi / L). The script prints the CFD force against this sum
(30 odd modes) and the RMS / max difference over three first-mode periods, relative to
m a0. This checks the modal masses (force amplitude), not only the frequencies.

    python validation/cfd_step_response.py [--nx 16 32] [--a0 0.02]
"""

from __future__ import annotations

import argparse

import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, box_grid

G = 9.81


def linear_force(t: np.ndarray, a0: float, m: float, L: float, h: float, modes: int = 30) -> np.ndarray:
    """a0 [m - sum m_n cos(omega_n t)] over the first ``modes`` odd modes."""
    f = np.full_like(t, m)
    for i in range(1, modes + 1):
        n = 2 * i - 1
        k = n * np.pi / L
        mn = m * 8 * np.tanh(k * h) / (n**3 * np.pi**3 * h / L)
        f -= mn * np.cos(np.sqrt(G * k * np.tanh(k * h)) * t)
    return a0 * f


def run(nx: int, a0: float, periods: float = 3.0, dt: float = 0.005) -> tuple[np.ndarray, ...]:
    """(t, F_cfd, F_linear, m) for one grid."""
    L, depth = 1.0, 0.5
    m = CFDModel(box_grid(L, 0.1, 2 * depth, n=(nx, 1, nx)), 0.5, 1000.0, 1e-3, G)
    rest = TankState.at_rest(G)
    m.initialize(rest)
    step = TankState(np.array([a0, 0.0, G]), np.zeros(3), np.zeros(3))
    om1 = np.sqrt(G * np.pi / L * np.tanh(np.pi * depth / L))
    t, f = [], []
    for i in range(int(periods * 2 * np.pi / om1 / dt)):
        loads = m.advance(TankMotion(i * dt, dt, step, step))
        t.append((i + 1) * dt)
        f.append(loads.force[0])
    ta = np.array(t)
    return ta, np.array(f), linear_force(ta, a0, m.mass, L, depth), np.array(m.mass)


def main() -> None:
    ap = argparse.ArgumentParser(description="CFD step response vs linear sloshing theory")
    ap.add_argument("--nx", type=int, nargs="+", default=[16, 32])
    ap.add_argument("--a0", type=float, default=0.02)
    a = ap.parse_args()
    print(f"L = 1 m, h = 0.5 m, a0 = {a.a0} m/s^2; errors relative to m a0")
    print("nx   rms error   max error   F_cfd/ma0 at t=T1/2 (theory)")
    for nx in a.nx:
        t, f, fl, m = run(nx, a.a0)
        ma = float(m) * a.a0
        err = (f - fl) / ma
        T1 = 2 * np.pi / np.sqrt(G * np.pi * np.tanh(np.pi * 0.5))
        j = int(np.argmin(np.abs(t - 0.5 * T1)))
        print(
            f"{nx:3d}   {np.sqrt(np.mean(err**2)):.4f}      {np.abs(err).max():.4f}      "
            f"{f[j] / ma:.4f} ({fl[j] / ma:.4f})"
        )


if __name__ == "__main__":
    main()
