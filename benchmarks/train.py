"""Benchmark of the train model (railslosh/train_model.py, issue #12): wall time against
simulated time for a block train of tank wagons.

The case: N tank wagons (the scenario defaults: the paper's wagon and 12.5 m tank, water at
50 %), the slosh model ``--slosh`` (mechanical by default; ``rigid``: rigid cargo), linear
couplings (5 MN/m, 200 kN s/m: with 50 kN s/m the explicit exchange with the mechanical slosh
model diverges after ~8 s at a 0.01 s exchange step, docs/train.md), a pneumatic emergency
application (UIC P, cast-iron blocks)
propagating at 250 m/s from the front, 100 km/h, exchange step 0.01 s, run tolerances
``--rtol`` / ``--atol``. ``--end`` is the simulated time (default 55 s: the stop at about
35 s plus 20 s); ``--end 3`` measures the first 3 s only (the braking phase, the dearest per
simulated second). After an untimed warm-up run (2 wagons, 0.05 s: the Numba kernels
loaded), each case is built (``build.build``, timed apart) and run ``--runs`` times through
``simulation.simulate`` (what ``railslosh run`` does but writing files); it prints the median
wall time of the time loop, the ratio wall /
simulated, the integrator steps and the front vehicle's stop (time, distance) and the peak
coupler compression. ``--scaling 5,10,20,40`` prints the same for each train length, the
wall time per wagon and the CPU time per wagon relative to the first length of the run
(1 or less: no worse than linear in the train length).

    python benchmarks/train.py [--wagons 20] [--slosh mechanical] [--end 55] [--runs 3]
        [--integrator radau] [--scaling 5,10,20,40]

CFD wagons in parallel (docs/train.md, "Parallel CFD wagons"): ``--slosh cfd --cells 6000``
(slosh.cells), ``--locomotive`` (a DB 151 in front) and ``--workers N`` (the processes the CFD
wagons run in, ``railslosh run --workers``); the build time then includes starting the workers,
and the CPU time is this process's only (the workers' is not counted), so compare wall times:

    python benchmarks/train.py --slosh cfd --cells 6000 --wagons 5 --locomotive --brake torque --end 2 --workers 2

On a shared machine compare only figures of one run; the CPU time is printed beside the wall
time for that reason.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from railslosh.build import build
from railslosh.scenario import scenario_from_dict
from railslosh.simulation import simulate


def scenario(n: int, slosh: str, end: float, integrator: str, rtol: float, atol: float, cells: int | None = None,
             locomotive: bool = False, brake: str = "pneumatic"):
    """The benchmark's scenario for a train of n tank wagons (``cells``: slosh.cells of a CFD
    liquid; ``locomotive``: a DB 151 in front; ``brake``: 'pneumatic' (UIC P, cast iron) or
    'torque' (the paper's law, 1 s ramp: the liquid moves from the first second on))."""
    vehicles = [{"kind": "vehicle", "preset": "db151"}] if locomotive else []
    return scenario_from_dict({
        "run": {"initial_speed": 100.0 / 3.6, "end_time": end, "integrator": integrator, "rtol": rtol,
                "atol": atol, "exchange_step": 0.01},
        "brake": {"kind": "pneumatic", "position": "P"} if brake == "pneumatic" else {"kind": "torque"},
        "slosh": {"model": slosh, **({"cells": cells} if cells else {})},
        "output": {"figures": False},
        "train": {"brake_propagation_speed": 250.0, "vehicles": vehicles + [{"kind": "tank_wagon", "count": n}],
                  "coupling": {"kind": "linear", "stiffness": 5.0e6, "damping": 2.0e5}},
    })


def measure(n: int, args) -> dict:
    """Median wall and CPU time of ``args.runs`` runs of the n-wagon train."""
    walls, cpus, builds, res = [], [], [], None
    sc = scenario(n, args.slosh, args.end, args.integrator, args.rtol, args.atol, args.cells, args.locomotive,
                  args.brake)
    for _ in range(args.runs):
        b0 = time.perf_counter()
        plan, model = build(sc, args.workers)
        w0, c0 = time.perf_counter(), time.process_time()
        try:
            res = simulate(sc, plan=plan, model=model)
        finally:
            if hasattr(model, "close"):
                model.close()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
        builds.append(w0 - b0)
    s = res.summary
    return {"n": n, "wall": statistics.median(walls), "cpu": statistics.median(cpus), "steps": s["wagon_steps"],
            "stop": s["train_stopping_time_s"], "distance": s["train_stopping_distance_m"],
            "compression": s["max_coupler_compression_N"], "complete": s["complete"],
            "build": statistics.median(builds)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wagons", type=int, default=20)
    ap.add_argument("--slosh", default="mechanical")
    ap.add_argument("--end", type=float, default=55.0, help="simulated time, s")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--integrator", default="ros23", choices=("ros23", "radau"))
    ap.add_argument("--rtol", type=float, default=1e-4)
    ap.add_argument("--atol", type=float, default=1e-6)
    ap.add_argument("--scaling", default="", help="comma-separated train lengths, e.g. 5,10,20,40")
    ap.add_argument("--cells", type=int, default=None, help="slosh.cells of a CFD liquid (--slosh cfd)")
    ap.add_argument("--locomotive", action="store_true", help="a DB 151 locomotive in front of the wagons")
    ap.add_argument("--brake", default="pneumatic", choices=("pneumatic", "torque"))
    ap.add_argument("--workers", type=int, default=1, help="processes for the CFD wagons (railslosh run --workers)")
    ap.add_argument("--baseline", action="store_true",
                    help="also measure one tank wagon alone (no locomotive, in this process) in the same run and "
                         "print each train's wall time against it")
    args = ap.parse_args()
    sizes = [int(x) for x in args.scaling.split(",")] if args.scaling else [args.wagons]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"train benchmark: slosh {args.slosh}, {args.integrator} rtol {args.rtol:g} atol {args.atol:g}, "
          f"{args.end:g} s simulated, median of {args.runs} runs, load average {load:.1f} on {os.cpu_count()} CPUs"
          + (f", {args.cells} cells" if args.cells else "") + f", {args.brake} brake"
          + (", locomotive" if args.locomotive else "")
          + (f", {args.workers} workers" if args.workers > 1 else ""))
    print(f"{'wagons':>6} {'wall s':>9} {'cpu s':>9} {'wall/sim':>9} {'cpu/sim':>8} {'wall/wagon s':>12} "
          f"{'cpu/wagon rel':>13} {'steps':>7} {'stop s':>7} {'stop dist m':>14} {'max comp N':>14} {'build s':>7}")
    sc = scenario(2, args.slosh, 0.05, args.integrator, args.rtol, args.atol, args.cells)
    plan, model = build(sc)
    simulate(sc, plan=plan, model=model)  # untimed warm-up: loads the Numba kernels (here; workers load their own)
    first = None  # CPU per wagon of the first train length: the scaling's baseline in this run
    alone = None
    if args.baseline:  # one wagon alone: a one-wagon train is the single wagon, bit for bit
        alone = measure(1, argparse.Namespace(**{**vars(args), "locomotive": False, "workers": 1}))
        print(f"{'alone':>6} {alone['wall']:>9.2f} {alone['cpu']:>9.2f} {alone['wall'] / args.end:>9.3f} "
              f"{alone['cpu'] / args.end:>8.3f}   (one tank wagon, no locomotive, in this process)", flush=True)
    for n in sizes:
        r = measure(n, args)
        first = first or r["cpu"] / n
        stop = f"{r['stop']:.2f}" if r["stop"] is not None else "-"
        dist = f"{r['distance']:.6f}" if r["distance"] is not None else "-"
        print(f"{n:>6} {r['wall']:>9.2f} {r['cpu']:>9.2f} {r['wall'] / args.end:>9.3f} {r['cpu'] / args.end:>8.3f} "
              f"{r['wall'] / n:>12.3f} {r['cpu'] / n / first:>13.2f} {r['steps']:>7} {stop:>7} {dist:>14} "
              f"{_num(r['compression']):>14} {r['build']:>7.2f}" + ("" if r["complete"] else "  (incomplete)")
              + (f"  wall {r['wall'] / alone['wall']:.2f}x the wagon alone" if alone else ""), flush=True)


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.4f}"


if __name__ == "__main__":
    main()
