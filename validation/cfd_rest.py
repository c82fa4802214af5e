"""CFD model at rest for 10 s (validation-data.md section 4): box and cylinder.

Prints, per case, max |u| (target < 1e-4 m/s), the vertical wall force over the weight
(target within 0.2 %), the lateral force and moments, and the liquid volume drift
(target < 1e-8). Default grid: the paper's cell size (12.5 m tank, 132,352 cells over the
bounding box); ``--length`` shortens the tank to save time (the cross-section and the
cell size stay the same).

    python validation/cfd_rest.py [--length 12.5] [--time 10] [--cells-size 0.0854]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from railslosh.scenario import TankConfig
from railslosh.slosh.base import RigidBody, TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, box_grid, tank_grid
from railslosh.tank import build_tank

G = 9.81


def run_case(shape: str, fill: float, length: float, edge: float, t_end: float) -> dict:
    """One rest case; returns the figures."""
    if shape == "box":
        model = CFDModel(box_grid(length, 2.57, 2.57, cell_size=edge), fill, 1000.0, 1e-3, G)
    else:
        tank = build_tank(TankConfig(length=length))
        reg = tank.liquid_at_rest(fill)
        body = RigidBody(1000.0 * reg.volume, reg.centroid, 1000.0 * reg.second_moment)
        model = CFDModel(tank_grid(tank, cell_size=edge), fill, 1000.0, 1e-3, G, frozen=body)
    st = TankState.at_rest(G)
    model.initialize(st)
    dt = 0.01
    c0 = time.perf_counter()
    umax = 0.0
    for i in range(int(round(t_end / dt))):
        loads = model.advance(TankMotion(i * dt, dt, st, st))
        umax = max(umax, float(model.solver.speeds().max()))
    weight = model.mass * G
    d = model.diagnostics()
    return {
        "grid": model.solver.grid.n,
        "umax": umax,
        "fz_over_w": loads.force[2] / weight,
        "lateral": float(np.abs(loads.force[:2]).max() / weight),
        "moment": float(np.abs(loads.moment).max() / weight),
        "drift": d["liquid_volume_drift_rel"],
        "wall": time.perf_counter() - c0,
        "centroid_err": float(np.abs(loads.centroid - model.frozen.centroid).max()),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description="CFD rest-state validation")
    ap.add_argument("--length", type=float, default=12.5)
    ap.add_argument("--time", type=float, default=10.0)
    ap.add_argument("--cell-size", type=float, default=(12.5 * 2.57 * 2.57 / 132352) ** (1 / 3))
    a = ap.parse_args()
    print(f"cell {a.cell_size:.4f} m, tank length {a.length} m, {a.time} s at rest")
    print("case            grid            max|u| m/s  Fz/W-1      |Fxy|/W   |M|/W m   drift      c err m   wall s")
    for shape, fills in (("box", (0.5,)), ("cylinder", (0.3, 0.5, 0.7))):
        for fill in fills:
            r = run_case(shape, fill, a.length, a.cell_size, a.time)
            print(
                f"{shape:8s} {fill:4.0%}  {str(r['grid']):15s} {r['umax']:.2e}   {r['fz_over_w'] - 1:+.2e}  "
                f"{r['lateral']:.1e}   {r['moment']:.1e}   {r['drift']:+.1e}  {r['centroid_err']:.1e}  {r['wall']:.0f}"
            )


if __name__ == "__main__":
    main()
