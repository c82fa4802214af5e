"""The two-phase air on a grid ladder (issue 26, items 2 and 4): every run must complete.

The paper's tank (cylinder 12.5 m x R 1.285 m), water, `slosh.gas = "air"` (compressible in
sealed pockets, the default; ``--incompressible``: `slosh.gas_compressible = false`), prescribed
braking from 5 m/s at a(t) = -d (1 - exp(-t / tau)) until the stop, exchange step 0.01 s:

- ``braking``: d = 0.49 m/s^2, tau = 1 s (the interFoam comparison's case);
- ``emergency``: d = 1.5 m/s^2, tau = 0.5 s (stop at about 3.8 s, then free sloshing).

For each fill and grid, one line: the computed cells and cell edge, whether the run
completed (or the time and message of its failure), the largest exchange-step |F_x| in
units of m_f d (the issue's bound: 2), when, the first roof contact (the first exchange step
at which some cross-section x = const with at least half the median gas layer at rest has
lost 95 % of that gas) and the peak |F_x|
up to 1 s after it, the fastest face, the sub-steps and the liquid-volume drift (bound
1e-9), and the wall time. Per fill and case, the first-contact peak's successive-grid
changes, its observed order of convergence p from the three finest grids that completed
(the ratio of cell sizes varies: p by the fixed-point iteration of Celik et al., J. Fluids
Eng. 130, 078001, 2008) and, where p is a plausible order (0.5 .. 3), the Richardson estimate
of the converged peak with the grid convergence index (GCI, safety factor 1.25) of the
finest grid; and the three finest grids' mid-range and half-range, the spread that stands for
the uncertainty where the changes are not monotone.

Each run's line and history go to ``--save DIR`` (one JSON and one npz per run); a run
already there is read back, not run again, so the ladder can be resumed or extended.

    python validation/cfd_air_ladder.py [--fill 0.90 0.95 0.956 0.98] [--case braking emergency]
        [--cells 3000 12000 43000 80000 132352] [--end 8] [--save DIR] [--threads N] [--incompressible]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the sibling script, also when loaded by path
from cfd_loads_balance import Braking, G  # noqa: E402  (a(t) = -d (1 - exp(-t / tau)) while v > 0)

from railslosh.build import build  # noqa: E402
from railslosh.errors import NumericalError  # noqa: E402
from railslosh.scenario import scenario_from_dict  # noqa: E402
from railslosh.slosh.base import TankMotion  # noqa: E402

CASES = {"braking": (0.49, 1.0), "emergency": (1.5, 0.5)}  # d (m/s^2), tau (s)
V0 = 5.0
DT = 0.01


def _column_gas(s) -> np.ndarray:
    """The gas volume of each cross-section i (cell volumes)."""
    return ((s.vol > 0) * s.vol * (1.0 - s.f)).sum(axis=(1, 2))


def run(cells: int, fill: float, case: str, end: float, compressible: bool = True) -> tuple[dict, np.ndarray]:
    """One run: (its summary, its history rows (t, F_x, fastest face, sub-steps, the smallest
    fraction of a cross-section's gas at rest left))."""
    d, tau = CASES[case]
    sc = scenario_from_dict({
        "tank": {"shape": "cylinder", "length": 12.5, "radius": 1.285},
        "liquid": {"fill": fill, "density": 1000.0, "viscosity": 1e-3},
        "slosh": {"model": "cfd", "cells": cells, "gas": "air", "gas_compressible": compressible},
        "run": {"mode": "prescribed", "end_time": end, "exchange_step": DT, "gravity": G},
        "motion": {"kind": "braking", "initial_speed": V0, "deceleration": d, "ramp_time": tau},
    })
    model = build(sc)[1].slosh
    s = model.solver
    mo = Braking(V0, d, tau)
    t_wall = time.perf_counter()
    model.initialize(mo.state(0.0))
    gas0 = _column_gas(s)
    ok = gas0 >= 0.5 * np.median(gas0[gas0 > 0])  # the cross-sections with a full gas layer at rest
    rows, t_contact, failure = [], math.nan, None
    for i in range(int(round(end / DT))):
        t0 = i * DT
        steps0 = s.steps
        try:
            ld = model.advance(TankMotion(t0, DT, mo.state(t0), mo.state(t0 + DT)))
        except NumericalError as e:
            failure = f"t = {t0:.2f} s: {str(e).splitlines()[0][:160]}"
            break
        gas_left = float((_column_gas(s)[ok] / gas0[ok]).min())
        rows.append((t0 + DT, ld.force[0], float(s.speeds().max()), s.steps - steps0, gas_left))
        if math.isnan(t_contact) and gas_left < 0.05:
            t_contact = t0 + DT
    h = np.array(rows) if rows else np.zeros((0, 5))
    ma = model.mass * d
    diag = s.diagnostics()
    out = {"cells_target": cells, "fill": fill, "case": case, "end": end, "cells": diag["cells"],
           "h": float(s.h.max()), "completed": failure is None, "failure": failure, "ma": ma,
           "wall_s": time.perf_counter() - t_wall, "drift": diag["liquid_volume_drift_rel"]}
    if len(h):
        k = int(np.argmax(np.abs(h[:, 1])))
        out.update(peak=float(abs(h[k, 1]) / ma), t_peak=float(h[k, 0]), fastest=float(h[:, 2].max()),
                   substeps_max=int(h[:, 3].max()), t_contact=t_contact)
        if not math.isnan(t_contact):
            w = h[:, 0] <= t_contact + 1.0
            out["contact_peak"] = float(np.abs(h[w, 1]).max() / ma)
    return out, h


def richardson(hs: list[float], fs: list[float]) -> tuple[float, float, float] | None:
    """(observed order p, Richardson estimate f_0, GCI of the finest grid) from three grids,
    h coarse to fine: e32 = f3 - f2, e21 = f2 - f1 with h1 < h2 < h3, r21 = h2/h1, r32 = h3/h2,
    p = |ln|e32/e21| + q(p)| / ln r21, q = ln((r21^p - s)/(r32^p - s)), s = sign(e32/e21)
    (Celik et al., J. Fluids Eng. 130, 078001, 2008); None where the changes are not monotone
    (oscillatory convergence: no order)."""
    h3, h2, h1 = hs
    f3, f2, f1 = fs
    e32, e21 = f3 - f2, f2 - f1
    if e21 == 0.0 or e32 == 0.0 or e32 / e21 < 0:
        return None
    r21, r32 = h2 / h1, h3 / h2
    s = 1.0
    p = 2.0
    for _ in range(200):
        q = math.log((r21**p - s) / (r32**p - s))
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-10:
            break
        p = p_new
    f0 = f1 + (f1 - f2) / (r21**p - 1.0)
    gci = 1.25 * abs((f1 - f2) / f1) / (r21**p - 1.0)
    return p, f0, gci


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fill", type=float, nargs="+", default=[0.90, 0.95, 0.956, 0.98])
    ap.add_argument("--case", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--cells", type=int, nargs="+", default=[3000, 12000, 43000, 80000, 132352])
    ap.add_argument("--end", type=float, default=8.0)
    ap.add_argument("--save", default=None, help="directory for each run's summary and history")
    ap.add_argument("--incompressible", action="store_true", help="slosh.gas_compressible = false")
    ap.add_argument("--compressible", action="store_true", help="the default (kept for the journal's commands)")
    ap.add_argument("--markdown", action="store_true",
                    help="also print a Markdown table per case (docs/cfd-journal.md)")
    ap.add_argument("--threads", type=int, default=0, help="Numba threads (0: Numba's default)")
    a = ap.parse_args()
    if a.threads:
        import numba

        numba.set_num_threads(a.threads)
    save = Path(a.save) if a.save else None
    if save:
        save.mkdir(parents=True, exist_ok=True)
    print("case       fill  target   cells  h, m     done  max|F_x|/(m d)  at s   contact s  contact peak"
          "  fastest m/s  sub-steps  drift     wall s")
    table: dict[tuple[str, float, int], dict] = {}
    for case in a.case:
        for fill in a.fill:
            done = []
            for cells in a.cells:
                name = f"{case}_{fill:g}_{cells}_{a.end:g}" + ("" if a.incompressible else "_compressible")
                path = save / f"{name}.json" if save else None
                if path is not None and path.exists():
                    out = json.loads(path.read_text())
                else:
                    out, h = run(cells, fill, case, a.end, not a.incompressible)
                    if path is not None:
                        np.save(save / f"{name}.npy", h)
                        tmp = path.with_suffix(".tmp")
                        tmp.write_text(json.dumps(out))
                        tmp.replace(path)
                ok = "yes" if out["completed"] else "NO"
                line = (f"{case:10s} {fill:5.3f} {cells:7d} {out['cells']:7d}  {out['h']:.4f}  {ok:4s}"
                        f"  {out.get('peak', math.nan):8.3f}      {out.get('t_peak', math.nan):6.2f}"
                        f"  {out.get('t_contact', math.nan):6.2f}     {out.get('contact_peak', math.nan):8.3f}"
                        f"      {out.get('fastest', math.nan):8.2f}   {out.get('substeps_max', 0):6d}"
                        f"   {out['drift']:+.1e}  {out['wall_s']:7.1f}")
                if not out["completed"]:
                    line += f"  FAILED {out['failure']}"
                print(line, flush=True)
                table[(case, fill, cells)] = out
                if out["completed"] and "contact_peak" in out:
                    done.append(out)
            if len(done) >= 2:
                pk = [o["contact_peak"] for o in done]
                ch = ", ".join(f"{b / c - 1:+.1%}" for c, b in zip(pk[:-1], pk[1:], strict=True))
                msg = f"  {case} {fill:g}: first-contact peak / (m d) " + " / ".join(f"{q:.3f}" for q in pk)
                msg += f"; successive grids {ch}"
                if len(done) >= 3:
                    last = pk[-3:]
                    mid, half = 0.5 * (max(last) + min(last)), 0.5 * (max(last) - min(last))
                    msg += f"; three finest {mid:.3f} +- {half:.3f} ({half / mid:.1%})"
                    rr = richardson([o["h"] for o in done[-3:]], last)
                    if rr is None:
                        msg += ", not monotone: no observed order"
                    elif not 0.5 <= rr[0] <= 3.0:  # beyond any order the scheme has: scatter, not convergence
                        msg += f", apparent order {rr[0]:.1f} (outside 0.5 .. 3: scatter, no estimate)"
                    else:
                        p, f0, gci = rr
                        msg += f"; observed order {p:.2f}, Richardson {f0:.3f}, GCI {gci:.1%}"
                print(msg, flush=True)
    if a.markdown:
        _markdown(table, a.case, a.fill, a.cells)


def _markdown(table: dict, cases: list[str], fills: list[float], cells: list[int]) -> None:
    """Per case: one row per fill, one column per grid: the largest exchange-step |F_x| / (m d)
    and, after the slash, the first-contact peak; a failed run as 'failed at t'."""
    for case in cases:
        d, tau = CASES[case]
        print(f"\n{case}: {d:g} m/s^2, {tau:g} s ramp; largest exchange-step |F_x| / (m_f d) / first-contact peak\n")
        head = [f"{c:,} ({table[(case, fills[0], c)]['cells']:,})" if (case, fills[0], c) in table else f"{c:,}"
                for c in cells]
        print("| fill | " + " | ".join(head) + " |")
        print("|---" * (len(cells) + 1) + "|")
        for fill in fills:
            row = []
            for c in cells:
                o = table.get((case, fill, c))
                if o is None:
                    row.append("–")
                elif not o["completed"]:
                    row.append("failed " + (o["failure"] or "").split(":")[0])
                else:
                    row.append(f"{o['peak']:.2f} / {o.get('contact_peak', math.nan):.2f}")
            print(f"| {fill:.1%} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
