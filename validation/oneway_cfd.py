"""Accuracy of the one-way CFD path (docs/train.md, "CFD on many wagons"): one wagon's liquid
by coupled CFD against CFD under the tank motion of the coupled mechanical-analogue run.

For each case: the coupled CFD run; the coupled mechanical run, its tank motion written as a
motion table; the CFD liquid alone under that table (run.mode = 'prescribed'). Printed: the
largest |F_x| of single exchange steps and of 0.1 s running means up to the coupled run's stop
(and to the end), both runs, and the RMS difference of F_x(t) over the peak.

Usage: python validation/oneway_cfd.py [--cells 6000] [--case torque emergency]
(6,000 cells: about 1 + 3 minutes per case on a 2-core machine.)
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import railslosh
from railslosh.io.motion_table import write_motion_table

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"
CASES = {"torque": ["run.end_time=20"],
         "emergency": ["brake.kind=pneumatic", "brake.position=P", "brake.friction=cast_iron",
                       "run.initial_speed=27.7778", "motion.initial_speed=27.7778", "run.end_time=40"]}


def _run(over: list[str]):
    return railslosh.simulate(railslosh.load_scenario(EXAMPLE, [*over, "output.figures=false"]))


def _peaks(t: np.ndarray, f: np.ndarray, t_end: float) -> tuple[float, float]:
    m = t <= t_end
    mean = np.convolve(f, np.ones(10) / 10, "same")  # 0.1 s at the 0.01 s output step
    return float(np.max(np.abs(f[m]))), float(np.max(np.abs(mean[m])))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cells", type=int, default=6000)
    ap.add_argument("--case", nargs="*", default=list(CASES))
    args = ap.parse_args()
    for name in args.case:
        base = CASES[name]
        cfd = [*base, f"slosh.cells={args.cells}"]
        coupled = _run(cfd)
        mech = _run([*base, "slosh.model=mechanical"])
        with tempfile.TemporaryDirectory() as tmp:
            table = write_motion_table(mech.timeseries, Path(tmp) / "tank_motion.csv", mech.scenario.run.gravity)
            oneway = _run([*cfd, "run.mode=prescribed", "motion.kind=table", f"motion.file={table}"])
        t, x = coupled.timeseries["time"].values, coupled.timeseries["F_fx"].values
        y = np.interp(t, oneway.timeseries["time"].values, oneway.timeseries["F_fx"].values)
        t_stop = coupled.summary["stopping_time_s"]
        for label, t_end in ((f"to the stop ({t_stop:.2f} s)", t_stop), ("to the end", float(t[-1]))):
            (px, mx), (py, my) = _peaks(t, x, t_end), _peaks(t, y, t_end)
            rms = float(np.sqrt(np.mean((x[t <= t_end] - y[t <= t_end]) ** 2))) / px
            print(f"{name:9s} {label:22s} coupled CFD peak F_x {px / 1e3:6.1f} kN (0.1 s mean {mx / 1e3:6.1f}); "
                  f"one-way {py / px - 1:+6.1%} (0.1 s mean {my / mx - 1:+6.1%}); "
                  f"RMS difference {rms:5.1%} of the peak",
                  flush=True)


if __name__ == "__main__":
    main()
