"""The paper's case with the torque brake: stopping distances against the code before the
rail-level heights (issue 11), with the integrator converged.

``examples/paper.toml`` (50 % water, torque brake, 5 m/s) with each cargo model, run to 12 s
with run.rtol = 1e-9 and run.atol = 1e-12 (at the defaults the integrator's own error is
about 2e-6 of the empty wagon's distance), in the paper's geometry (every height at the
axles: no load transfer) and with the default heights. BEFORE holds the distances of commit
8da1c36 (the last before the heights) measured the same way. docs/paper-comparison.md gives
the table and the reason for the differences.

Usage: python validation/paper_reproduction.py [--models none rigid mechanical quasi_static]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import railslosh

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"
#: stopping distance, m, of commit 8da1c36 at rtol 1e-9 / atol 1e-12 (run with this script's settings)
BEFORE = {"none": 10.639782356, "rigid": 23.238000290, "mechanical": 22.553099185, "quasi_static": 23.238156891}
TIGHT = ["run.end_time=12", "run.rtol=1e-9", "run.atol=1e-12"]
PAPER_GEOMETRY = [f"wagon.{k}=0.476" for k in ("tank_axis_height", "carbody_cg_height", "pivot_height",
                                                "bogie_cg_height")]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", nargs="*", default=list(BEFORE))
    args = ap.parse_args()
    print(f"{'cargo':13s} {'before':>12s} {'paper geometry':>26s} {'default heights':>26s}")
    for model in args.models:
        row = f"{model:13s} {BEFORE[model]:12.6f}"
        for geometry in (PAPER_GEOMETRY, []):
            sc = railslosh.load_scenario(EXAMPLE, [f"slosh.model={model}", *TIGHT, *geometry])
            d = railslosh.simulate(sc).summary["stopping_distance_m"]
            row += f"  {d:12.6f} m ({d / BEFORE[model] - 1:+.1e})"
        print(row, flush=True)


if __name__ == "__main__":
    main()
