"""Wall time of the 80 s rigid-cargo run of examples/paper.toml (median of 5), and of the
80 s coupled mechanical-analogue run, with the empty-wagon run as the in-run baseline; and a
pneumatic emergency brake from 100 km/h to standstill (position P, cast-iron blocks, the
mechanical analogue at 50 %), as a real-time factor (simulated / wall time of the time loop),
with the CPU time beside it (on a shared machine the CPU time is the steadier figure).

Usage: python benchmarks/wagon.py [--repeat 5] [--skip quasi_static]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import railslosh

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def timed(overrides: list[str], cpu: bool = False) -> tuple[float, float, dict]:
    """(wall of build + run, or with ``cpu`` its CPU time; wall of the time loop alone; summary)."""
    sc = railslosh.load_scenario(EXAMPLE, overrides)
    clock = time.process_time if cpu else time.perf_counter
    t0 = clock()
    res = railslosh.simulate(sc)
    return clock() - t0, res.summary["wall_time_s"], res.summary


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--skip", nargs="*", default=[], help="case names to leave out (e.g. quasi_static)")
    args = ap.parse_args()
    timed(["run.end_time=1"])  # numba kernels compiled / loaded from cache
    cases = {"empty (baseline)": ["slosh.model=none"], "rigid": ["slosh.model=rigid"],
             "mechanical": ["slosh.model=mechanical"], "quasi_static": ["slosh.model=quasi_static"]}
    base = None
    print(f"80 s runs, median of {args.repeat} (wall s: whole run incl. set-up | time loop only)")
    for name, over in cases.items():
        if name in args.skip:
            continue
        runs = [timed(over) for _ in range(args.repeat)]
        total = statistics.median(r[0] for r in runs)
        loop = statistics.median(r[1] for r in runs)
        base = base or total
        s = runs[0][2]
        print(f"  {name:18s} {total:7.3f} s | {loop:7.3f} s   ratio to empty {total / base:5.2f}   "
              f"stop {s['stopping_distance_m']:.3f} m, wagon steps {s['wagon_steps']}")
    pneumatic(args.repeat)


PNEUMATIC = ["slosh.model=mechanical", "brake.kind=pneumatic", "brake.position=P", "brake.friction=cast_iron",
             "run.initial_speed=27.7778"]


def pneumatic(repeat: int) -> None:
    """The pneumatic emergency brake from 100 km/h with the mechanical analogue: to standstill
    (the first exchange step after the stop, found by a first run to 40 s) and to 40 s; median
    wall and CPU times of the time loop and the real-time factor (simulated / wall)."""
    first = timed([*PNEUMATIC, "run.end_time=40"])[2]
    dt = 0.01
    t_stop = math.ceil(first["stopping_time_s"] / dt) * dt
    for label, end in (("to standstill", t_stop), ("to 40 s", 40.0)):
        runs = [timed([*PNEUMATIC, f"run.end_time={end:.2f}"], cpu=True) for _ in range(repeat)]
        loop = statistics.median(r[1] for r in runs)
        cpu = statistics.median(r[0] for r in runs)
        s = runs[0][2]
        print(f"  pneumatic 100 km/h {label:13s} {end:5.2f} s simulated: loop {loop:6.3f} s wall "
              f"({end / loop:5.1f}x real time), whole run {cpu:6.3f} s CPU, stop {s['stopping_distance_m']:.1f} m "
              f"at {s['stopping_time_s']:.2f} s, wagon steps {s['wagon_steps']}")


if __name__ == "__main__":
    main()
