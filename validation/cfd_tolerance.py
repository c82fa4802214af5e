"""The pressure tolerance's effect on the 50 % prescribed braking case (docs/cfd.md, "Pressure
tolerance and volume conservation"; the figures: docs/cfd-journal.md, "Eleventh session"): for
each fixed tolerance (and the default rule), the PCG iterations per sub-step, the peak F_x and
the largest change of F_x from the tightest tolerance's run.

    python validation/cfd_tolerance.py [--cells 132352] [--end 7] [--tols 1e-9 1e-8 1e-7 1e-6]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from railslosh.build import build_model
from railslosh.build import plan as make_plan
from railslosh.scenario import load_scenario
from railslosh.simulation import simulate

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def run(cells: int, end: float, tol: float | None) -> dict:
    """One run; ``tol`` None: the default rule, else a fixed max |div u| dt per cell."""
    sc = load_scenario(PAPER, ["run.mode=prescribed", f"slosh.cells={cells}", "motion.deceleration=0.49",
                               f"run.end_time={end}", "output.figures=false"])
    p = make_plan(sc)
    model = build_model(p)
    s = model.slosh.solver
    if tol is not None:
        s.set.div_tol = s.set.div_floor = tol  # min(tol, max(tol, .)) = tol
    t0 = time.perf_counter()
    res = simulate(sc, model=model, plan=p)
    return {"fx": np.asarray(res.timeseries["F_fx"].values), "it": s.pressure_iterations / max(1, s.steps),
            "wall": time.perf_counter() - t0, "drift": model.slosh.diagnostics()["liquid_volume_drift_rel"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=132352)
    ap.add_argument("--end", type=float, default=7.0)
    ap.add_argument("--tols", type=float, nargs="+", default=[1e-9, 1e-8, 1e-7, 1e-6])
    a = ap.parse_args()
    print(f"50 % braking, prescribed, {a.cells} target cells, 0-{a.end} s")
    print("tolerance      iterations/sub-step  peak |F_x| N   its change   largest change of F_x, N (of peak)  drift")
    base = None
    for tol in sorted(a.tols) + [None]:
        r = run(a.cells, a.end, tol)
        if base is None:
            base = r["fx"]
        d = np.abs(r["fx"] - base)
        peak = np.abs(r["fx"]).max()
        name = f"{tol:g}" if tol is not None else "default rule"
        print(f"{name:14s} {r['it']:8.2f}             {peak:11.2f}   {peak - np.abs(base).max():+8.2f}   "
              f"{d.max():8.2f} ({d.max() / np.abs(base).max():.1e})                    {r['drift']:+.1e}", flush=True)


if __name__ == "__main__":
    main()
