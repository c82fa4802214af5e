"""Sweep throughput: the same cases with 1 and with N local workers.

    python benchmarks/sweep.py [--cases 8] [--workers N] [--model rigid] [--end-time 40]

Prints wall time per worker count and the speed-up. Includes process start-up, the
per-process numba warm-up and the writing of every case directory (in the sweep process).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from railslosh.sweep import run_sweep, study_from_dict


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=8)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--model", default="rigid")
    ap.add_argument("--end-time", type=float, default=40.0)
    args = ap.parse_args()
    raw = {
        "scenario": {"slosh": {"model": args.model},
                     "run": {"end_time": args.end_time, "exchange_step": 0.05},
                     "output": {"figures": False}},
        "sweep": {"liquid.fill": [round(0.2 + 0.6 * i / max(args.cases - 1, 1), 4)
                                  for i in range(args.cases)]},
    }
    study = study_from_dict(raw, Path("benchmark.toml"))
    times = {}
    for n in sorted({1, args.workers}):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            res = run_sweep(study, d, workers=n, progress=False)
            times[n] = time.perf_counter() - t0
            sim = sum(o.summary["wall_time_s"] for o in res.outcomes)
        print(f"{args.cases} {args.model} cases, {args.end_time:g} s each, {n} worker(s): "
              f"{times[n]:.2f} s wall (simulation {sim:.2f} s summed over cases), exit {res.exit_code}")
    if len(times) > 1:
        print(f"speed-up {times[1] / times[args.workers]:.2f} with {args.workers} workers")


if __name__ == "__main__":
    main()
