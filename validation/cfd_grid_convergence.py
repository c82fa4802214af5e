"""Grid convergence of the coupled 50 % CFD braking case at the paper's three meshes.

The paper (section 4.3, Fig. 8) compared the liquid centroid's longitudinal history cg_x(t)
at 81,900 / 132,352 / 211,276 cells and kept the middle one. This runs the coupled paper
case (examples/paper.toml: 50 % water, T_bmax per wheel, 5 m/s) at the three target cell
counts (slosh.symmetry "auto": the mirror half, so the grids hold half these cells at the
same spacing) and prints, for cg_x, the differences between successive meshes (max and
RMS over the run), the observed order of convergence from the three, and the stopping
distance and peak slosh force per mesh.

    python validation/cfd_grid_convergence.py [--end 40] [--cells 81900 132352 211276]
        [--reuse 132352=runs/paper_study/cases/fill-0.5_viscosity-0.001]

``--reuse CELLS=DIR`` takes that mesh's run from a finished run directory (summary.json and
timeseries.nc of the same scenario, e.g. the paper study's 50 % water case) instead of
running it again.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

import railslosh
from railslosh.scenario import load_scenario

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def reuse(folder: Path) -> tuple[dict, np.ndarray, np.ndarray, float]:
    """A finished run's summary, time and cg_x (and its wall time)."""
    import json

    import xarray as xr

    s = json.loads((folder / "summary.json").read_text())
    with xr.open_dataset(folder / "timeseries.nc") as ds:
        return s, np.asarray(ds["time"]), np.asarray(ds["cg_x"]), float(s["wall_time_s"])


def run(cells: int, end: float) -> tuple[dict, np.ndarray, np.ndarray, float]:
    sc = load_scenario(EXAMPLE, [f"slosh.cells={cells}", f"run.end_time={end}"])
    t0 = time.perf_counter()
    res = railslosh.simulate(sc)
    wall = time.perf_counter() - t0
    ds = res.timeseries
    return res.summary, np.asarray(ds["time"]), np.asarray(ds["cg_x"]), wall


def _f(x: float | None, digits: int) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--end", type=float, default=40.0, help="simulated time, s")
    ap.add_argument("--cells", type=int, nargs=3, default=[81900, 132352, 211276])
    ap.add_argument("--reuse", action="append", default=[], metavar="CELLS=DIR")
    a = ap.parse_args()
    done = {int(k): Path(v) for k, v in (r.split("=", 1) for r in a.reuse)}
    runs = []
    print("| target cells | grid cells (half) | edge [m] | stop distance [m] | stop time [s] | peak F_x [N] "
          "| max cg_x [m] | drift | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for c in a.cells:
        s, t, x, wall = reuse(done[c]) if c in done else run(c, a.end)
        keep = t <= a.end + 1e-9
        t, x = t[keep], x[keep]
        runs.append((s, t, x))
        edge = (2 * 1.285 * 2 * 1.285 * 12.5 / c) ** (1 / 3)  # the cube edge tank_grid uses
        print(f"| {c} | {int(s['cells'])} | {edge:.4f} | {_f(s['stopping_distance_m'], 4)} "
              f"| {_f(s['stopping_time_s'], 3)} "
              f"| {s['max_abs_slosh_force_x_N']:.0f} | {np.abs(x).max():.4f} | {s['liquid_volume_drift_rel']:.1e} "
              f"| {wall:.0f} |", flush=True)
    t = runs[0][1]
    xs = [np.interp(t, r[1], r[2]) for r in runs]
    d12, d23 = xs[1] - xs[0], xs[2] - xs[1]
    amp = np.abs(xs[2]).max()
    print()
    print(f"cg_x differences over 0 .. {a.end:g} s (amplitude max|cg_x| = {amp:.4f} m on the finest mesh):")
    for name, d in ((f"{a.cells[1]} - {a.cells[0]}", d12), (f"{a.cells[2]} - {a.cells[1]}", d23)):
        dm = np.abs(d).max()
        print(f"  {name}: max {dm:.4f} m ({dm / amp:.1%}), RMS {np.sqrt(np.mean(d**2)):.4f} m")
    h = [(1.0 / c) ** (1 / 3) for c in a.cells]  # cell edge ~ target^(-1/3)
    r12, r23 = h[0] / h[1], h[1] / h[2]
    e12, e23 = np.sqrt(np.mean(d12**2)), np.sqrt(np.mean(d23**2))
    # observed order p: with E_i = C h_i^p, e12 / e23 = r23^p (r12^p - 1) / (r23^p - 1)
    def gap(p: float) -> float:
        return r23**p * (r12**p - 1) / (r23**p - 1) - e12 / e23

    if gap(0.05) * gap(8.0) < 0:
        order = f"{brentq(gap, 0.05, 8.0):.2f}"
    else:
        order = "undefined (the differences do not shrink like a power of h)"
    print(f"  refinement ratios {r12:.3f}, {r23:.3f}; RMS ratio {e12 / e23:.2f}; observed order {order}")
    for w in (2, 5, 10, 20, 40, 80):
        if w <= a.end:
            k = int(np.argmin(np.abs(t - w)))
            print(f"  cg_x(t = {t[k]:.0f} s): " + ", ".join(f"{x[k]:+.4f}" for x in xs) + " m")


if __name__ == "__main__":
    main()
