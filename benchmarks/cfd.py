"""Benchmark of the CFD slosh solver: the 50 % prescribed braking case on the paper's grid.

Box 12.5 x 2.57 x 2.57 m, 132,352 target cells (147 x 30 x 30), water, 50 % fill, tank
decelerating as a(t) = 0.49 (1 - exp(-t)) m/s^2 (paper Table 2, brake ramp eq. 11),
exchange step 0.01 s. Prints the median over several runs of microseconds per cell per
time step, the per-stage split and simulated seconds per wall-clock second.

    python benchmarks/cfd.py [--cells 132352] [--runs 5] [--steps 20] [--threads 0]
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, SolverSettings, box_grid

G = 9.81


def state(t: float) -> TankState:
    """Tank state of the prescribed braking (g_eff = g - a_O, a_O,x < 0)."""
    return TankState(np.array([0.49 * (1.0 - np.exp(-t)), 0.0, G]), np.zeros(3), np.zeros(3))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells", type=int, default=132352)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--steps", type=int, default=20, help="exchange steps per run")
    ap.add_argument("--threads", type=int, default=0, help="numba threads (0: all)")
    a = ap.parse_args()
    grid = box_grid(12.5, 2.57, 2.57, cells=a.cells)
    settings = SolverSettings(threads=a.threads or numba.config.NUMBA_NUM_THREADS)
    model = CFDModel(grid, 0.5, 1000.0, 1e-3, G, settings=settings)
    model.initialize(state(0.0))
    dt = 0.01
    t = 0.0
    model.advance(TankMotion(t, dt, state(t), state(t + dt)))  # compile / warm-up
    t += dt
    s = model.solver
    per_cell, speed, stages = [], [], []
    for _ in range(a.runs):
        n0, w0 = s.steps, s.step_time
        st0 = dict(s.stage_time)
        c0 = time.perf_counter()
        for _ in range(a.steps):
            model.advance(TankMotion(t, dt, state(t), state(t + dt)))
            t += dt
        wall = time.perf_counter() - c0
        nsteps = s.steps - n0
        per_cell.append(1e6 * (s.step_time - w0) / (nsteps * grid.cells))
        speed.append(a.steps * dt / wall)
        stages.append({k: 1e6 * (s.stage_time[k] - st0[k]) / (nsteps * grid.cells) for k in st0})
    d = model.diagnostics()
    print(
        f"grid {grid.n} = {grid.cells} cells, liquid cells {int(d['liquid_cells'])}, "
        f"threads {s.threads()}, sub-steps per exchange step {s.steps / (t / dt):.2f}"
    )
    print(
        f"us per cell per time step (median of {a.runs}): {np.median(per_cell):.3f} "
        f"(runs: {', '.join(f'{x:.3f}' for x in per_cell)})"
    )
    for k in stages[0]:
        print(f"  {k:14s} {np.median([q[k] for q in stages]):.3f} us/cell/step")
    print(f"simulated s per wall s (median): {np.median(speed):.4f}")
    print(
        f"pressure iterations per step (mean): {d['pressure_iterations_mean']:.2f}; "
        f"volume drift {d['liquid_volume_drift_rel']:.2e}"
    )


if __name__ == "__main__":
    main()
