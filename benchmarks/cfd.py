"""Benchmark of the CFD slosh solver: the 50 % prescribed braking case on the paper's grid.

The paper's tank (cylinder 12.5 m x R 1.285 m, flat heads; ``--tank box``: the 12.5 x 2.57 x
2.57 m box), 132,352 target cells over the bounding box, water, 50 % fill, the tank
decelerating as a(t) = 0.49 (1 - exp(-t)) m/s^2 (paper Table 2, brake ramp eq. 11), exchange
step 0.01 s, the mirror half y >= 0 (what ``slosh.symmetry = "auto"`` picks; ``--whole``
adds the whole tank). Prints, in one run, per variant: the median over several runs of
microseconds per cell per time step, split by stage; the pressure iterations per step;
simulated seconds per wall-clock second; and the roofline: the bytes each stage moves per
cell per step (a compulsory-traffic model: every array a kernel pass touches read or
written once, float64 8 B, masks 1 B) against the memory bandwidth of a STREAM-like copy
measured in the same run (numpy, arrays of 10x the last-level cache and of the grid's own
size), so that the gap to the bandwidth limit is a printed number.

``--baseline DIR`` runs the same benchmark on another copy of the source tree (e.g. an
older commit unpacked with ``git archive``) and on this one, each in subprocesses alternated
``--repeat`` times, and prints the speed ratios of the medians and of the best runs (per
stage too): on a shared machine only ratios measured in the same run mean much, and the
best run is the one least disturbed by the other jobs.

    python benchmarks/cfd.py [--cells 132352] [--runs 5] [--steps 20] [--threads 0]
        [--tank cylinder] [--whole] [--gas void] [--baseline /tmp/old_tree [--repeat 2]]
        [--div-tol 1e-10] [--courant sum|local]   (settings of this tree's runs only)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numba
import numpy as np

from railslosh.scenario import TankConfig
from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, SolverSettings, box_grid
from railslosh.slosh.cfd.grid import Grid, tank_grid
from railslosh.tank import build_tank

G = 9.81
# Compulsory traffic per cell per step, bytes (module doc). One PCG iteration: A p (p, 3 face
# coefficients, diagonal, q: 48), two dots (32), the x / r update (48), the new direction (24)
# and one V-cycle: 8 red-black half sweeps (x read + written, b, 3 coefficients, diagonal: 56
# each), the residual (56), restriction and prolongation (32), x = 0 (8), times 8/7 for the
# coarse levels.
PCG_ITERATION = 48 + 32 + 48 + 24 + (8 * 56 + 56 + 32 + 8) * 8 / 7
BYTES = {
    "setup": 17 + 48 + 3 * 10,  # mask; PLIC normals and planes; fluid faces
    "momentum": 3 * (24 + 1 + 8),  # per direction: u, v, w, mask read, u* written
    # faces (cc, f, normals, plane, fraction -> coefficient, theta) x 3, cells, coarse levels,
    # divergence, the first residual and V-cycle, the velocity correction x 3
    "projection": 3 * 65 + 89 + 32 + 57 + 56 + PCG_ITERATION - 152 + 3 * 34,
    "extrapolation": 3 * (3 * 27 + 16),  # per direction: three layers, reset and copy
    "vof": 2 * 48 + 3 * (72 + 49) + 3 * 56 + 24,  # 2 PLIC, 3 sweeps (fluxes, update), repair
    # the wall integral: 19 % of the cells have a wall on the paper's grid (f, c, p, vol, 6 open
    # fractions, u, v, w, the patch geometry: ~100 B each), per grid cell
    "loads": 19,
}


def state(t: float) -> TankState:
    """Tank state of the prescribed braking (g_eff = g - a_O, a_O,x < 0)."""
    return TankState(np.array([0.49 * (1.0 - np.exp(-t)), 0.0, G]), np.zeros(3), np.zeros(3))


def make_grid(tank: str, cells: int, mirror: bool) -> Grid:
    """The benchmark grid (``tank_grid`` rounds the counts up, n_y even on the mirror)."""
    if tank == "box":
        return box_grid(12.5, 2.57, 2.57, cells=cells, mirror_y=mirror)
    return tank_grid(build_tank(TankConfig()), cells=cells, mirror_y=mirror)


def stream_copy(nbytes: int, reps: int = 7) -> float:
    """Best copy bandwidth b = a of two float64 arrays of ``nbytes`` each, GB/s (read + write)."""
    a = np.random.default_rng(0).random(max(1, nbytes // 8))
    b = np.empty_like(a)
    best = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        np.copyto(b, a)
        best = min(best, time.perf_counter() - t0)
    return 2 * a.nbytes / best / 1e9


def bench(grid: Grid, threads: int, runs: int, steps: int, gas: str, **opts) -> dict:
    """Median figures of ``runs`` runs of ``steps`` exchange steps each (after a warm-up);
    ``opts``: other SolverSettings (e.g. div_tol, courant)."""
    settings = SolverSettings(threads=threads or numba.config.NUMBA_NUM_THREADS)
    if hasattr(settings, "gas"):
        settings.gas = gas
    for k, v in opts.items():
        setattr(settings, k, v)
    model = CFDModel(grid, 0.5, 1000.0, 1e-3, G, settings=settings)
    model.initialize(state(0.0))
    dt = 0.01
    t = 0.0
    model.advance(TankMotion(t, dt, state(t), state(t + dt)))  # compile / warm-up
    t += dt
    s = model.solver
    per_cell, speed, stages, iters, around = [], [], [], [], []
    for _ in range(runs):
        n0, w0, p0 = s.steps, s.step_time, s.pressure_iterations
        st0 = dict(s.stage_time)
        c0 = time.perf_counter()
        for _ in range(steps):
            model.advance(TankMotion(t, dt, state(t), state(t + dt)))
            t += dt
        wall = time.perf_counter() - c0
        nsteps = s.steps - n0
        # what an exchange step costs besides its sub-steps: the model's loads and momentum
        # balance, the centroid and the time-step limits
        around.append(1e6 * (wall - (s.step_time - w0)) / (steps * grid.cells))
        per_cell.append(1e6 * (s.step_time - w0) / (nsteps * grid.cells))
        speed.append(steps * dt / wall)
        iters.append((s.pressure_iterations - p0) / nsteps)
        stages.append({k: 1e6 * (s.stage_time[k] - st0[k]) / (nsteps * grid.cells) for k in st0})
        if "loads" not in st0:  # a tree that does not time the wall integral: the step's remainder
            stages[-1]["loads"] = per_cell[-1] - sum(stages[-1].values())
    return {
        "n": list(grid.n),
        "cells": int(grid.cells),
        "threads": s.threads(),
        "substeps": s.steps / (t / dt),
        "per_cell": per_cell,
        "stages": {k: float(np.median([q[k] for q in stages])) for k in stages[0]},
        "stage_min": {k: float(min(q[k] for q in stages)) for k in stages[0]},
        "speed": float(np.median(speed)),
        "around": float(np.median(around)),
        "iterations": float(np.median(iters)),
        "drift": model.diagnostics()["liquid_volume_drift_rel"],
    }


def report(name: str, r: dict, bw: float) -> None:
    """Print one variant's figures and its roofline against the copy bandwidth bw (GB/s)."""
    pc = r["per_cell"]
    print(f"{name}: grid {tuple(r['n'])} = {r['cells']} cells, threads {r['threads']}, "
          f"sub-steps per exchange step {r['substeps']:.2f}")
    print(f"  us per cell per time step (median of {len(pc)}): {np.median(pc):.3f}, min {min(pc):.3f} "
          f"(runs: {', '.join(f'{x:.3f}' for x in pc)}; load average {os.getloadavg()[0]:.2f})")
    print(f"  pressure iterations per step (median): {r['iterations']:.2f}")
    print("    stage           us/cell/step   bytes/cell/step (model)   GB/s achieved   bound at copy bw")
    it = r["iterations"]
    tot_b = 0.0
    for k, v in r["stages"].items():
        b = BYTES.get(k, 0.0) + (PCG_ITERATION * (it - 1) if k == "projection" else 0.0)
        tot_b += b
        gbs = b / (v * 1e3) if v > 0 else float("nan")
        print(f"    {k:14s} {v:10.3f}      {b:10.0f}               {gbs:8.2f}        {b / (bw * 1e3):8.3f} us")
    tot = sum(r["stages"].values())
    print(f"    {'total':14s} {tot:10.3f}      {tot_b:10.0f}               {tot_b / (tot * 1e3):8.2f}        "
          f"{tot_b / (bw * 1e3):8.3f} us  -> {tot / (tot_b / (bw * 1e3)):.1f}x the bandwidth bound")
    if "around" in r:
        print(f"  around the sub-steps (model loads, momentum balance, centroid, step limits): "
              f"{r['around']:.3f} us per cell per exchange step (median)")
    print(f"  simulated s per wall s (median): {r['speed']:.4f}  -> 80 s in about {80 / r['speed'] / 60:.1f} min "
          f"at this phase's sub-step count; volume drift {r['drift']:.2e}")


def _merge(rs: list[dict]) -> dict:
    """One variant's figures from several processes: all runs pooled, medians of the rest."""
    out = dict(rs[0])
    out["per_cell"] = [x for r in rs for x in r["per_cell"]]
    out["stage_min"] = {k: min(r["stage_min"][k] for r in rs) for k in rs[0]["stage_min"]}
    out["stages"] = {k: float(np.median([r["stages"][k] for r in rs])) for k in rs[0]["stages"]}
    out["speed"] = float(np.median([r["speed"] for r in rs]))
    out["around"] = float(np.median([r["around"] for r in rs]))
    out["iterations"] = float(np.median([r["iterations"] for r in rs]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells", type=int, default=132352)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--steps", type=int, default=20, help="exchange steps per run")
    ap.add_argument("--threads", type=int, default=0, help="numba threads (0: all)")
    ap.add_argument("--tank", choices=("cylinder", "box"), default="cylinder")
    ap.add_argument("--whole", action="store_true", help="also the whole tank (symmetry none)")
    ap.add_argument("--gas", default="void")
    ap.add_argument("--baseline", default=None, help="source tree of the code to compare with")
    ap.add_argument("--repeat", type=int, default=2, help="with --baseline: alternated runs of each tree")
    ap.add_argument("--json", action="store_true", help="print only the result as JSON (for --baseline)")
    ap.add_argument("--div-tol", type=float, default=None, help="SolverSettings.div_tol of this tree's runs")
    ap.add_argument("--courant", default=None, help="SolverSettings.courant of this tree's runs")
    a = ap.parse_args()
    opts = {k: v for k, v in (("div_tol", a.div_tol), ("courant", a.courant)) if v is not None}
    mine = [f"--{k.replace('_', '-')}={v}" for k, v in opts.items()]
    variants = [("mirror half", True)] + ([("whole tank", False)] if a.whole else [])
    res, base = {}, {}
    if a.baseline:  # both trees in subprocesses, alternated: a shared host's load hits both alike
        cmd = [sys.executable, os.path.abspath(__file__), "--json", "--cells", str(a.cells), "--runs",
               str(a.runs), "--steps", str(a.steps), "--threads", str(a.threads), "--tank", a.tank]
        here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        got: dict[str, list[dict]] = {"base": [], "new": []}
        for _ in range(a.repeat):
            for key, tree in (("base", a.baseline), ("new", here)):
                env = dict(os.environ, PYTHONPATH=os.path.abspath(tree))
                args = cmd + (mine if key == "new" else [])
                out = subprocess.run(args, env=env, capture_output=True, text=True, check=True,
                                     cwd=os.path.abspath(tree)).stdout
                got[key].append(json.loads(out.strip().splitlines()[-1]))
        base["mirror half"] = _merge(got["base"])
        res["mirror half"] = _merge(got["new"])
        variants = variants[1:]
    for name, mirror in variants:
        res[name] = bench(make_grid(a.tank, a.cells, mirror), a.threads, a.runs, a.steps, a.gas, **opts)
    if a.json:
        print(json.dumps(res["mirror half"]))
        return
    cache = 32 << 20
    bw_big = stream_copy(10 * cache)
    cells = res["mirror half"]["cells"]
    bw_grid = stream_copy(8 * cells)
    print(f"STREAM-like copy (numpy, 1 thread): {bw_big:.1f} GB/s at 2 x {10 * cache >> 20} MiB, "
          f"{bw_grid:.1f} GB/s at one level-0 array ({8 * cells >> 10} KiB)")
    for name, r in res.items():
        report(name, r, bw_big)
        if name in base:
            b = base[name]
            split = ", ".join(f"{k} {v:.3f}" for k, v in b["stages"].items())
            print(f"  baseline stages, us/cell/step (median): {split}")
            split = ", ".join(f"{k} {b['stage_min'][k] / max(v, 1e-12):.2f}x" for k, v in r["stage_min"].items()
                              if k in b["stage_min"])
            print(f"  stage speed-up new/baseline (best runs): {split}")
            print(f"  around the sub-steps, baseline: {b['around']:.3f} us per cell per exchange step (median)")
            best = min(b["per_cell"]) / min(r["per_cell"])
            print(f"  baseline ({a.baseline}): {np.median(b['per_cell']):.3f} us/cell/step "
                  f"(min {min(b['per_cell']):.3f}), {b['iterations']:.2f} iterations/step, speed ratio "
                  f"new/baseline {r['speed'] / b['speed']:.2f}x (medians), {best:.2f}x (best runs)")
    if "whole tank" in res:
        ratio = res["mirror half"]["speed"] / res["whole tank"]["speed"]
        print(f"mirror half / whole tank, simulated s per wall s: {ratio:.2f}x (same resolution)")


if __name__ == "__main__":
    main()
