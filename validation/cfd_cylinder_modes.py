"""First antisymmetric transverse slosh mode of a horizontal circular cylinder (cut cells).

validation-data.md section 2: lambda = omega^2 R / g of the first antisymmetric (A) mode
against the depth ratio h/D (P1 finite elements, Richardson-extrapolated; 1.3557 at h/D =
0.5, Budiansky 1960). A short slice of the paper's shell (R = 1.285 m; two cells along x,
so the flow is 2-D in the y-z cross-section) is released from a 1 degree lateral tilt; the
lateral centroid y_c(t) is fitted with a damped cosine over four periods.

    python validation/cfd_cylinder_modes.py [--fills 0.3 0.5 0.7] [--cells-across 30 60]
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import curve_fit

from railslosh.scenario import TankConfig
from railslosh.slosh.base import RigidBody, TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, tank_grid
from railslosh.tank import build_tank

G = 9.81
R = 1.285
HD = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
LAM_A = np.array([1.0438, 1.0970, 1.1627, 1.2461, 1.3557, 1.5075, 1.7346, 2.1237, 3.0214])


def run(fill: float, across: int, periods: float = 4.0) -> tuple[float, float, float]:
    """(lambda_cfd, lambda_reference, h/D) for one fill and resolution."""
    edge = 2 * R / across
    tank = build_tank(TankConfig(length=2 * edge))
    reg = tank.liquid_at_rest(fill)
    body = RigidBody(1000.0 * reg.volume, reg.centroid, 1000.0 * reg.second_moment)
    m = CFDModel(tank_grid(tank, cell_size=edge), fill, 1000.0, 1e-3, G, frozen=body)
    hd = tank.height_for_fill(fill) / (2 * R)
    lam_ref = float(CubicSpline(HD, LAM_A)(hd))  # the table interpolated
    om = np.sqrt(lam_ref * G / R)
    ang = np.radians(1.0)
    m.initialize(TankState(np.array([0.0, G * np.sin(ang), G * np.cos(ang)]), np.zeros(3), np.zeros(3)))
    st = TankState.at_rest(G)
    dt = 0.01
    t, y = [], []
    for i in range(int(periods * 2 * np.pi / om / dt)):
        loads = m.advance(TankMotion(i * dt, dt, st, st))
        t.append((i + 1) * dt)
        y.append(loads.centroid[1])
    ta, ya = np.array(t), np.array(y)

    def model(t, a, w, p, g, c):  # noqa: ANN001, ANN202
        return a * np.exp(-g * t) * np.cos(w * t + p) + c

    popt, _ = curve_fit(model, ta, ya, p0=[ya[0], om, 0.0, 0.0, 0.0], maxfev=20000)
    return float(popt[1] ** 2 * R / G), lam_ref, hd


def main() -> None:
    ap = argparse.ArgumentParser(description="CFD transverse slosh mode of a cylinder")
    ap.add_argument("--fills", type=float, nargs="+", default=[0.3, 0.5, 0.7])
    ap.add_argument("--cells-across", type=int, nargs="+", default=[30, 60])
    a = ap.parse_args()
    print("fill  h/D    cells across  lambda_cfd  lambda_ref  error %")
    for fill in a.fills:
        for n in a.cells_across:
            lam, ref, hd = run(fill, n)
            print(f"{fill:.2f}  {hd:.3f}  {n:5d}         {lam:.4f}      {ref:.4f}      {100 * (lam / ref - 1):+.2f}")


if __name__ == "__main__":
    main()
