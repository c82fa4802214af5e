"""Symmetric straight braking of the box tank (validation-data.md section 4).

The 12.5 x 2.57 x 2.57 m box, half full of water, decelerates as
a(t) = 0.49 (1 - exp(-t)) m/s^2 (the paper's brake ramp, Table 2 at 50 %). Straight
braking of a symmetric tank must give no lateral force and no roll / yaw moment: the
script prints max(|F_y|, |M_x|, |M_z|) / max |F_x| (N, N m over N), the force history against the rigid-liquid
value m a(t) and the liquid volume drift. The lateral ratio's target, < 1e-6, is the
discretisation's symmetry: check it at a fixed tight pressure tolerance (``--div-tol 1e-10``).
At the solver's default tolerance rule the inexact solve is not mirror-symmetric (red-black
colours swap under y -> -y), and the ratio is the tolerance's (docs/cfd.md, "Pressure
tolerance and volume conservation").

    python validation/cfd_braking.py [--cells 20000] [--time 10] [--div-tol 1e-10]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, SolverSettings, box_grid

G = 9.81


def main() -> None:
    ap = argparse.ArgumentParser(description="CFD symmetric straight braking")
    ap.add_argument("--cells", type=int, default=20000)
    ap.add_argument("--time", type=float, default=10.0)
    ap.add_argument("--div-tol", type=float, default=None, help="a fixed pressure tolerance (default: the rule)")
    a = ap.parse_args()
    settings = None if a.div_tol is None else SolverSettings(div_tol=a.div_tol, div_floor=a.div_tol)

    def st(t: float) -> TankState:
        return TankState(np.array([0.49 * (1 - np.exp(-t)), 0.0, G]), np.zeros(3), np.zeros(3))

    model = CFDModel(box_grid(12.5, 2.57, 2.57, cells=a.cells), 0.5, 1000.0, 1e-3, G, settings=settings)
    model.initialize(st(0.0))
    dt = 0.01
    worst = 0.0
    fw, fm = [], []
    c0 = time.perf_counter()
    print("   t s    F_x kN   m a(t) kN   F_x/(m a)   F_x mean kN   F_mom,x kN")
    for i in range(int(round(a.time / dt))):
        t1 = (i + 1) * dt
        loads = model.advance(TankMotion(i * dt, dt, st(i * dt), st(t1)))
        fw.append(loads.extra["mean_force_x"])
        fm.append(loads.extra["mb_force_x"])
        # against the peak |F_x|: at the start F_x is ~1 N and round-off-size lateral loads
        # (1e-3 N m) made an instantaneous ratio of 1e-3
        worst = max(worst, abs(loads.force[1]), abs(loads.moment[0]), abs(loads.moment[2]))
        if (i + 1) % 100 == 0:
            ma = model.mass * st(t1).g_eff[0]
            print(
                f"{t1:6.1f}  {loads.force[0] / 1e3:8.3f}   {ma / 1e3:8.3f}    {loads.force[0] / ma:7.4f}"
                f"     {loads.extra['mean_force_x'] / 1e3:8.3f}     {loads.extra['mb_force_x'] / 1e3:8.3f}"
            )
    diff = np.array(fm) - np.array(fw)
    peak = np.abs(fw).max()
    smooth = np.convolve(diff, np.ones(10) / 10, "valid")
    print(
        f"momentum balance - wall force (x): rms {np.sqrt(np.mean(diff**2)) / peak:.2%}, "
        f"max {np.abs(diff).max() / peak:.2%}, max of 0.1 s means {np.abs(smooth).max() / peak:.2%}"
        " of the peak force"
    )
    d = model.diagnostics()
    worst /= peak
    target = "target < 1e-6" if a.div_tol is not None and a.div_tol <= 1e-9 else "set by the pressure tolerance"
    print(f"grid {model.solver.grid.n}: max(|F_y|, |M_x|, |M_z|) / max |F_x| = {worst:.2e} ({target})")
    print(
        f"volume drift {d['liquid_volume_drift_rel']:+.2e}, {d['time_steps']:.0f} steps, "
        f"{d['us_per_cell_step']:.2f} us/cell/step, wall {time.perf_counter() - c0:.0f} s"
    )


if __name__ == "__main__":
    main()
