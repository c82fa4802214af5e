"""Benchmark of the CFD slosh solver: the 50 % prescribed braking case on the paper's grid.

The paper's tank (cylinder 12.5 m x R 1.285 m, flat heads; ``--tank box``: the 12.5 x 2.57 x
2.57 m box), 132,352 target cells over the bounding box, water, 50 % fill, the tank
decelerating as a(t) = 0.49 (1 - exp(-t)) m/s^2 (paper Table 2, brake ramp eq. 11), exchange
step 0.01 s. Both ways of solving it are timed in the same run: the whole tank
(``slosh.symmetry = "none"``, the baseline) and the half y >= 0 with the mirror plane
(``"mirror"``, what ``"auto"`` picks for straight braking). Prints, per variant, the median
over several runs of microseconds per cell per time step, the per-stage split and simulated
seconds per wall-clock second, and the mirror / whole speed ratio.

    python benchmarks/cfd.py [--cells 132352] [--runs 5] [--steps 20] [--threads 0] [--tank cylinder]
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from railslosh.scenario import TankConfig
from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, SolverSettings, box_grid
from railslosh.slosh.cfd.grid import Grid, tank_grid
from railslosh.tank import build_tank

G = 9.81


def state(t: float) -> TankState:
    """Tank state of the prescribed braking (g_eff = g - a_O, a_O,x < 0)."""
    return TankState(np.array([0.49 * (1.0 - np.exp(-t)), 0.0, G]), np.zeros(3), np.zeros(3))


def make_grid(tank: str, cells: int, mirror: bool) -> Grid:
    if tank == "box":
        return box_grid(12.5, 2.57, 2.57, cells=cells, mirror_y=mirror)
    return tank_grid(build_tank(TankConfig()), cells=cells, mirror_y=mirror)


def bench(grid: Grid, threads: int, runs: int, steps: int) -> dict:
    """Median figures of ``runs`` runs of ``steps`` exchange steps each (after a warm-up)."""
    settings = SolverSettings(threads=threads or numba.config.NUMBA_NUM_THREADS)
    model = CFDModel(grid, 0.5, 1000.0, 1e-3, G, settings=settings)
    model.initialize(state(0.0))
    dt = 0.01
    t = 0.0
    model.advance(TankMotion(t, dt, state(t), state(t + dt)))  # compile / warm-up
    t += dt
    s = model.solver
    per_cell, speed, stages = [], [], []
    for _ in range(runs):
        n0, w0 = s.steps, s.step_time
        st0 = dict(s.stage_time)
        c0 = time.perf_counter()
        for _ in range(steps):
            model.advance(TankMotion(t, dt, state(t), state(t + dt)))
            t += dt
        wall = time.perf_counter() - c0
        nsteps = s.steps - n0
        per_cell.append(1e6 * (s.step_time - w0) / (nsteps * grid.cells))
        speed.append(steps * dt / wall)
        stages.append({k: 1e6 * (s.stage_time[k] - st0[k]) / (nsteps * grid.cells) for k in st0})
    d = model.diagnostics()
    return {
        "grid": grid,
        "threads": s.threads(),
        "substeps": s.steps / (t / dt),
        "per_cell": per_cell,
        "stages": {k: float(np.median([q[k] for q in stages])) for k in stages[0]},
        "speed": float(np.median(speed)),
        "diag": d,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells", type=int, default=132352)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--steps", type=int, default=20, help="exchange steps per run")
    ap.add_argument("--threads", type=int, default=0, help="numba threads (0: all)")
    ap.add_argument("--tank", choices=("cylinder", "box"), default="cylinder")
    a = ap.parse_args()
    res = {}
    for name, mirror in (("whole tank", False), ("mirror half", True)):
        r = bench(make_grid(a.tank, a.cells, mirror), a.threads, a.runs, a.steps)
        res[name] = r
        g, d = r["grid"], r["diag"]
        print(
            f"{name}: grid {g.n} = {g.cells} cells ({g.resolution_cells} over the whole box), "
            f"liquid cells {int(d['liquid_cells'])}, threads {r['threads']}, "
            f"sub-steps per exchange step {r['substeps']:.2f}"
        )
        pc = r["per_cell"]
        print(f"  us per cell per time step (median of {a.runs}): {np.median(pc):.3f} "
              f"(runs: {', '.join(f'{x:.3f}' for x in pc)})")
        for k, v in r["stages"].items():
            print(f"    {k:14s} {v:.3f} us/cell/step")
        print(f"  simulated s per wall s (median): {r['speed']:.4f}  -> 80 s in about {80 / r['speed'] / 60:.1f} min "
              f"at this phase's sub-step count")
        print(f"  pressure iterations per step (mean): {d['pressure_iterations_mean']:.2f}; "
              f"volume drift {d['liquid_volume_drift_rel']:.2e}")
    ratio = res["mirror half"]["speed"] / res["whole tank"]["speed"]
    print(f"mirror half / whole tank, simulated s per wall s: {ratio:.2f}x (same resolution)")


if __name__ == "__main__":
    main()
