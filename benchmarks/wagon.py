"""Wall time of the 80 s rigid-cargo run of examples/paper.toml (median of 5), and of the
80 s coupled mechanical-analogue run, with the empty-wagon run as the in-run baseline.

Usage: python benchmarks/wagon.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import railslosh

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def timed(overrides: list[str]) -> tuple[float, float, dict]:
    """(wall of build + run, wall of the time loop alone, summary)."""
    sc = railslosh.load_scenario(EXAMPLE, overrides)
    t0 = time.perf_counter()
    res = railslosh.simulate(sc)
    return time.perf_counter() - t0, res.summary["wall_time_s"], res.summary


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    timed(["run.end_time=1"])  # numba kernels compiled / loaded from cache
    cases = {"empty (baseline)": ["slosh.model=none"], "rigid": ["slosh.model=rigid"],
             "mechanical": ["slosh.model=mechanical"], "quasi_static": ["slosh.model=quasi_static"]}
    base = None
    print(f"80 s runs, median of {args.repeat} (wall s: whole run incl. set-up | time loop only)")
    for name, over in cases.items():
        runs = [timed(over) for _ in range(args.repeat)]
        total = statistics.median(r[0] for r in runs)
        loop = statistics.median(r[1] for r in runs)
        base = base or total
        s = runs[0][2]
        print(f"  {name:18s} {total:7.3f} s | {loop:7.3f} s   ratio to empty {total / base:5.2f}   "
              f"stop {s['stopping_distance_m']:.3f} m, wagon steps {s['wagon_steps']}")


if __name__ == "__main__":
    main()
