"""Near-full tank: the void model against adiabatic bubbles (slosh.gas), under grid refinement.

The paper's tank (cylinder 12.5 m x R 1.285 m), water, prescribed braking from 5 m/s at
a(t) = -0.49 (1 - exp(-t / 1 s)) m/s^2 until the stop, 20 s, exchange step 0.01 s, at the
fills and grids given. For each run: the largest |F_x| of a single exchange step in units of
m_f a (m_f the liquid mass, a = 0.49 m/s^2; the issue's bound is 2), where and when, the
bubbles at the end and the largest gauge pressure, and per fill the successive-grid change of
that largest force (the issue's bound at 95 %: 10 % between the two finest). Three exchange-
step forces: the reported one (the wall integral averaged over the step's sub-steps plus the
blend's correction C, cfd/model.py: the step's impulse over dt), the end-of-step value (the
wall integral at the step's end plus C: what was reported before issue #13's change to step
means) and the momentum balance; and the largest 0.1 s
running mean of the reported force. ``--figure`` writes
F_x(t) / (m_f a) of every run to a PNG (docs/figures/cfd_gas_95.png).

    python validation/cfd_gas_cushion.py [--fill 0.95] [--cells 6000 15000 40000] [--end 20]
        [--gas void adiabatic] [--figure docs/figures/cfd_gas_95.png] [--save runs.npz]
"""

from __future__ import annotations

import argparse

import numpy as np
from cfd_loads_balance import Braking, G

from railslosh.build import build
from railslosh.scenario import scenario_from_dict
from railslosh.slosh.base import TankMotion

A = 0.49
STATS = {  # the largest |F_x| of: a single step (reported, step mean), the 0.1 s running mean
    "reported": lambda h: np.abs(h[:, 1]).max(),
    "end of step": lambda h: np.abs(h[:, 2]).max(),
    "0.1 s mean": lambda h: np.abs(np.convolve(h[:, 1], np.ones(10) / 10, "valid")).max(),
}


def run(cells: int, fill: float, end: float, decel: float, gas: str) -> dict:
    """One braking run: rows (t, reported F_x, end-of-step F_x, balance F_x) and the model."""
    sc = scenario_from_dict({
        "tank": {"shape": "cylinder", "length": 12.5, "radius": 1.285},
        "liquid": {"fill": fill, "density": 1000.0, "viscosity": 1e-3},
        "slosh": {"model": "cfd", "cells": cells, "gas": gas},
        "run": {"mode": "prescribed", "end_time": end, "exchange_step": 0.01, "gravity": G},
        "motion": {"kind": "braking", "initial_speed": 5.0, "deceleration": decel, "ramp_time": 1.0},
    })
    model = build(sc)[1].slosh
    mo, dt, rows = Braking(5.0, decel), 0.01, []
    model.initialize(mo.state(0.0))
    for i in range(int(round(end / dt))):
        t0, t1 = i * dt, (i + 1) * dt
        ld = model.advance(TankMotion(t0, dt, mo.state(t0), mo.state(t1)))
        e = ld.extra
        rows.append((t1, ld.force[0], ld.force[0] - e["mean_force_x"] + e["wall_force_x"], e["mb_force_x"]))
    return {"h": np.array(rows), "model": model}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fill", type=float, nargs="+", default=[0.95])
    ap.add_argument("--cells", type=int, nargs="+", default=[6000, 15000, 40000])
    ap.add_argument("--end", type=float, default=20.0)
    ap.add_argument("--gas", nargs="+", default=["void", "adiabatic"])
    ap.add_argument("--figure", default=None)
    ap.add_argument("--save", default=None)
    ap.add_argument("--load", nargs="*", default=[], help="histories of other runs (--save files) to add")
    a = ap.parse_args()
    hist = {}
    for path in a.load:
        with np.load(path) as z:
            for key in z.files:
                if key.endswith("_ma"):
                    continue
                f, g, c = key.split("_")
                hist[(float(f), g, int(c))] = (z[key], float(z[key + "_ma"]) if key + "_ma" in z.files else np.nan)
    print("fill  gas        target   cells   max|F_x|/(m a)  at t s   peak/void  step end   balance  bubbles"
          "  gauge max Pa  drift")
    for fill in a.fill:
        for gas in a.gas:
            for cells in a.cells:
                if (fill, gas, cells) in hist:
                    continue
                r = run(cells, fill, a.end, A, gas)
                h, model = r["h"], r["model"]
                ma = model.mass * A
                k = int(np.argmax(np.abs(h[:, 1])))
                d = model.diagnostics()
                hist[(fill, gas, cells)] = (h, ma)
                base = hist.get((fill, "void", cells))
                rel = np.abs(h[:, 1]).max() / np.abs(base[0][:, 1]).max() - 1 if base is not None else 0.0
                print(f"{fill:4.0%}  {gas:9s} {cells:7d} {d['cells']:7.0f}   {abs(h[k, 1]) / ma:8.3f}      "
                      f"{h[k, 0]:6.2f}   {rel:+7.2%}   {np.abs(h[:, 2]).max() / ma:7.3f}  "
                      f"{np.abs(h[:, 3]).max() / ma:7.3f}   {d['gas_bubbles']:5.0f}   {d['gas_gauge_max']:10.1f}"
                      f"  {d['liquid_volume_drift_rel']:+.1e}", flush=True)
            for what, stat in STATS.items():
                runs = [hist[(fill, gas, c)] for c in a.cells if (fill, gas, c) in hist]
                peaks = [stat(h) / ma for h, ma in runs]
                ch = ", ".join(f"{p1 / p0 - 1:+.1%}" for p0, p1 in zip(peaks[:-1], peaks[1:], strict=True))
                print(f"      {gas}: largest |F_x| / (m a), {what}: " + " / ".join(f"{q:.2f}" for q in peaks)
                      + f"; successive grids: {ch}")
    if a.save:
        data = {f"{f}_{g}_{c}": v[0] for (f, g, c), v in hist.items()}
        data.update({f"{f}_{g}_{c}_ma": np.array(v[1]) for (f, g, c), v in hist.items()})
        np.savez(a.save, **data)
    if a.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fills = a.fill
        fig, axes = plt.subplots(len(a.gas), len(fills), figsize=(7 * len(fills), 3.2 * len(a.gas)), squeeze=False)
        for i, gas in enumerate(a.gas):
            for j, fill in enumerate(fills):
                ax = axes[i][j]
                for cells in a.cells:
                    if (fill, gas, cells) not in hist:
                        continue
                    h, ma = hist[(fill, gas, cells)]
                    ax.plot(h[:, 0], h[:, 1] / ma, lw=0.7, label=f"{cells} target cells")
                ax.axhline(2.0, color="k", ls=":", lw=0.8)
                ax.set_title(f"{fill:.0%} fill, gas = {gas}")
                ax.set_xlabel("t, s")
                ax.set_ylabel("F_x / (m_f a)")
                ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(a.figure, dpi=110)
        print(f"figure: {a.figure}")


if __name__ == "__main__":
    main()
