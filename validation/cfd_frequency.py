"""First longitudinal slosh mode of a rectangular tank released from a small tilt.

Linear theory (validation-data.md section 1): omega^2 = g k tanh(k h), k = pi / L. A 2-D
tank (one cell across) of length L = 1 m, depth h = 0.5 m is released from a 1 degree tilt
of the free surface; the liquid centroid x_c(t) over four periods is fitted with a damped
first mode plus the third mode. Grids of 16, 32, 64 cells per tank length (32, 64, 128
cells per wavelength 2L). Target: within 2 % at 32 cells per wavelength, converging.
Also prints the wall-pressure force (averaged over the sub-steps of each exchange step)
against the momentum balance of the liquid.

    python validation/cfd_frequency.py [--depth 0.5] [--levels 16 32 64]
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.optimize import curve_fit

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, box_grid

G = 9.81


def run(nx: int, depth: float, periods: float = 4.0) -> tuple[float, float, float, dict]:
    """Returns (omega_fit, omega_theory, max |F_wall - F_momentum| / max |F|, diagnostics)."""
    L, H = 1.0, 2.0 * depth
    nz = int(round(nx * H / L))
    m = CFDModel(box_grid(L, 0.1, H, n=(nx, 1, nz)), depth / H, 1000.0, 1e-3, G)
    ang = np.radians(1.0)
    m.initialize(TankState(np.array([G * np.sin(ang), 0.0, G * np.cos(ang)]), np.zeros(3), np.zeros(3)))
    k = np.pi / L
    om1 = np.sqrt(G * k * np.tanh(k * depth))
    om3 = np.sqrt(G * 3 * k * np.tanh(3 * k * depth))
    st = TankState.at_rest(G)
    dt = 0.01
    t, x, fw, fm = [], [], [], []
    for i in range(int(periods * 2 * np.pi / om1 / dt)):
        loads = m.advance(TankMotion(i * dt, dt, st, st))
        t.append((i + 1) * dt)
        x.append(loads.centroid[0])
        fw.append(loads.extra["mean_force_x"])
        fm.append(loads.extra["mb_force_x"])

    def model(t, a, w, p, gam, b, w3, p3, c):  # noqa: ANN001, ANN202
        return a * np.exp(-gam * t) * np.cos(w * t + p) + b * np.cos(w3 * t + p3) + c

    ta, xa = np.array(t), np.array(x)
    popt, _ = curve_fit(model, ta, xa, p0=[xa[0], om1, 0, 0, 0.03 * xa[0], om3, 0, 0], maxfev=20000)
    fw_, fm_ = np.array(fw), np.array(fm)
    return float(popt[1]), float(om1), float(np.abs(fw_ - fm_).max() / np.abs(fw_).max()), m.diagnostics()


def main() -> None:
    ap = argparse.ArgumentParser(description="CFD first-mode slosh frequency vs linear theory")
    ap.add_argument("--depth", type=float, default=0.5)
    ap.add_argument("--levels", type=int, nargs="+", default=[16, 32, 64])
    a = ap.parse_args()
    print(f"L = 1 m, h = {a.depth} m, omega_theory from g k tanh(k h)")
    print("cells/wavelength  omega_fit   omega_th   error %   |F_wall-F_mom|/|F|max  drift")
    for nx in a.levels:
        w, w0, fm, d = run(nx, a.depth)
        print(
            f"{2 * nx:10d}        {w:.5f}    {w0:.5f}   {100 * (w / w0 - 1):+.3f}     "
            f"{fm:.3f}                 {d['liquid_volume_drift_rel']:+.1e}"
        )


if __name__ == "__main__":
    main()
