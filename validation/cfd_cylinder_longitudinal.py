"""First longitudinal slosh mode of the paper's tank (horizontal cylinder, flat heads) by CFD
against the package's linear modal analysis (railslosh.slosh.modal, a finite-volume
potential-flow eigenproblem on its own grid).

The 12.5 m x R 1.285 m tank at 30 / 50 / 70 % is released from a 0.5 degree longitudinal
tilt (g_eff rotated about y); the longitudinal centroid x_c(t) is fitted with a damped
cosine plus the third mode over about three periods of the first. The mirror half y >= 0
is solved (the motion is symmetric).

    python validation/cfd_cylinder_longitudinal.py [--fills 0.3 0.5 0.7] [--cells 30000 132352] [--periods 3]
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.optimize import curve_fit

from railslosh.scenario import TankConfig
from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, tank_grid
from railslosh.slosh.modal import compute_modes
from railslosh.tank import build_tank

G = 9.81


def modal_frequencies(fill: float) -> tuple[float, float]:
    """First and second longitudinal frequencies (Hz) of the modal analysis."""
    r = compute_modes(build_tank(TankConfig()), fill, 1000.0, G, n_modes=2, directions=("longitudinal",))
    return r.longitudinal[0].frequency_hz, r.longitudinal[1].frequency_hz


def cfd_frequency(fill: float, cells: int, f1: float, f3: float, periods: float = 3.0) -> tuple[float, CFDModel]:
    """First-mode frequency (Hz) fitted to the CFD centroid history."""
    tank = build_tank(TankConfig())
    m = CFDModel(tank_grid(tank, cells=cells, mirror_y=True), fill, 1000.0, 1e-3, G)
    ang = np.radians(0.5)
    m.initialize(TankState(np.array([G * np.sin(ang), 0.0, G * np.cos(ang)]), np.zeros(3), np.zeros(3)))
    st = TankState.at_rest(G)
    dt = 0.01
    t, x = [], []
    for i in range(int(periods / f1 / dt)):
        loads = m.advance(TankMotion(i * dt, dt, st, st))
        t.append((i + 1) * dt)
        x.append(loads.centroid[0])
    ta, xa = np.array(t), np.array(x)
    w1, w3 = 2 * np.pi * f1, 2 * np.pi * f3

    def model(t, a, w, p, g, b, w3_, p3, c):  # noqa: ANN001, ANN202
        return a * np.exp(-g * t) * np.cos(w * t + p) + b * np.cos(w3_ * t + p3) + c

    p0 = [xa[0], w1, 0.0, 0.0, 0.05 * xa[0], w3, 0.0, 0.0]
    popt, _ = curve_fit(model, ta, xa, p0=p0, maxfev=40000)
    return float(popt[1] / (2 * np.pi)), m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fills", type=float, nargs="+", default=[0.3, 0.5, 0.7])
    ap.add_argument("--cells", type=int, nargs="+", default=[30000, 132352])
    ap.add_argument("--periods", type=float, default=3.0)
    a = ap.parse_args()
    print("| fill | target cells | grid (half) | f_cfd [Hz] | f_modal [Hz] | error |")
    print("|---|---|---|---|---|---|")
    for fill in a.fills:
        f1, f2 = modal_frequencies(fill)
        for c in a.cells:
            f, m = cfd_frequency(fill, c, f1, f2, a.periods)
            print(f"| {fill:.0%} | {c} | {m.solver.grid.n} | {f:.4f} | {f1:.4f} | {100 * (f / f1 - 1):+.2f} % |",
                  flush=True)


if __name__ == "__main__":
    main()
