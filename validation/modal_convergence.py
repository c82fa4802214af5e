"""Mesh convergence of the linear modal solver; prints figures.

Run: python validation/modal_convergence.py [box] [cylinder] [paper]

1. Rectangular box 2 x 0.4 x 1 m at depths 0.2 / 0.5 / 0.8 m: first three longitudinal
   frequencies, modal masses and heights against the closed forms (validation-data.md s. 1).
2. Horizontal circular cylinder cross-section (nx = 1): lambda = omega^2 R / g of the first
   antisymmetric mode against validation-data.md s. 2, h/D = 0.1 .. 0.9, three meshes, with the
   observed order of convergence.
3. The paper's tank (12.5 m x R 1.285 m) at 30 / 50 / 70 %: first longitudinal and transverse
   modes on three 3-D meshes.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from railslosh.scenario import TankConfig
from railslosh.slosh.modal import compute_modes
from railslosh.tank import build_tank

G, RHO = 9.81, 1000.0
CYL_A = {0.1: 1.0438, 0.2: 1.0970, 0.3: 1.1627, 0.4: 1.2461, 0.5: 1.3557, 0.6: 1.5075,
         0.7: 1.7346, 0.8: 2.1237, 0.9: 3.0214}


def box() -> None:
    L, W, H = 2.0, 0.4, 1.0
    tank = build_tank(TankConfig(shape="box", length=L, width=W, height=H))
    print("1. box 2 x 0.4 x 1 m, relative errors (f, m_n) and height error / depth")
    print(f"{'h':>5} {'cells':>14} | " + " | ".join(f"{'mode ' + str(n):^26}" for n in (1, 3, 5)))
    for h in (0.2, 0.5, 0.8):
        for nx, nz in ((40, 12), (80, 24), (160, 48)):
            r = compute_modes(tank, h / H, RHO, G, n_modes=3, cells=(nx, 2, nz),
                              directions=("longitudinal",))
            cols = []
            for i, md in enumerate(r.longitudinal):
                n = 2 * i + 1
                k = n * math.pi / L
                f = math.sqrt(G * k * math.tanh(k * h)) / (2 * math.pi)
                mn = r.liquid_mass_kg * 8 * math.tanh(k * h) / (n**3 * math.pi**3 * h / L)
                hn = h - 2 / k * math.tanh(k * h / 2)
                cols.append(f"{md.frequency_hz / f - 1:+.1e} {md.modal_mass_kg / mn - 1:+.1e} "
                            f"{(md.height_m - hn) / h:+.1e}")
            print(f"{h:5.2f} {str((nx, 2, nz)):>14} | " + " | ".join(cols))
    print()


def cylinder() -> None:
    R = 1.0
    tank = build_tank(TankConfig(length=5.0, radius=R))
    print("2. circular cross-section, lambda_A = omega^2 R / g (first antisymmetric mode)")
    print(f"{'h/D':>4} {'table':>7} {'ny=30':>9} {'ny=60':>9} {'ny=120':>9} {'err(120)':>9} "
          f"{'order':>6} {'m1/m':>7} {'h1/D':>7}")
    for hd, ref in CYL_A.items():
        fill = tank.fill_for_height(hd * 2 * R)
        lams = []
        for ny in (30, 60, 120):
            r = compute_modes(tank, fill, RHO, G, n_modes=1, cells=(1, ny, max(6, round(ny * hd))),
                              directions=("transverse",))
            lams.append(r.transverse[0].lam * R)
        md = r.transverse[0]
        e1, e2 = abs(lams[1] - lams[0]), abs(lams[2] - lams[1])
        order = math.log2(e1 / e2) if e2 > 0 else float("nan")
        print(f"{hd:4.1f} {ref:7.4f} {lams[0]:9.5f} {lams[1]:9.5f} {lams[2]:9.5f} "
              f"{lams[2] / ref - 1:+9.1e} {order:6.2f} {md.modal_mass_kg / r.liquid_mass_kg:7.4f} "
              f"{md.height_m / (2 * R):7.4f}")
    print()


def paper_tank() -> None:
    tank = build_tank(TankConfig())
    print("3. paper tank 12.5 m x R 1.285 m (3-D): first longitudinal / transverse modes")
    print(f"{'fill':>5} {'resolution':>10} {'grid':>15} {'unknowns':>8} {'f_x1':>8} {'m_x1/m':>7} "
          f"{'h_x1':>6} {'f_y1':>8} {'m_y1/m':>7} {'h_y1':>6} {'zeta_x1':>8} {'s':>5}")
    for fill in (0.3, 0.5, 0.7):
        for res in (0.13, 0.09, 0.0643):
            t = time.perf_counter()
            r = compute_modes(tank, fill, RHO, G, n_modes=1, resolution=res)
            dt = time.perf_counter() - t
            x, y = r.longitudinal[0], r.transverse[0]
            m = r.liquid_mass_kg
            print(f"{fill:5.2f} {res:10.4f} {str(r.grid_shape):>15} {r.unknowns:8d} "
                  f"{x.frequency_hz:8.5f} {x.modal_mass_kg / m:7.4f} {x.height_m:6.3f} "
                  f"{y.frequency_hz:8.5f} {y.modal_mass_kg / m:7.4f} {y.height_m:6.3f} "
                  f"{x.damping_ratio(1e-6):8.2e} {dt:5.1f}")
    print()


if __name__ == "__main__":
    parts = sys.argv[1:] or ["box", "cylinder", "paper"]
    if "box" in parts:
        box()
    if "cylinder" in parts:
        cylinder()
    if "paper" in parts:
        paper_tank()
    np.set_printoptions(precision=4)
