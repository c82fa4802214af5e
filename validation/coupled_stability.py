"""Stability of the default (remainder) coupling with every slosh model at 10 ... 95 % fill.

Runs braking from 5 m/s through the stop for each model and fill and prints the peak slosh
force relative to m_f a_max, the peak car-body roll and the lateral force (straight braking:
both must vanish). The naive exchange is run once at 50 % to show the added-mass instability.

Usage: python validation/coupled_stability.py [--end 15] [--cells 12000] [--models rigid,...]
"""

from __future__ import annotations

import argparse
import time

import railslosh
from railslosh.scenario import scenario_from_dict

FILLS = (0.1, 0.3, 0.5, 0.7, 0.95)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--end", type=float, default=15.0)
    ap.add_argument("--cells", type=int, default=12000)
    ap.add_argument("--models", default="rigid,quasi_static,mechanical,cfd")
    a = ap.parse_args()
    print("| model | fill | complete | max slosh F_x / (m_f a_max) | max roll [rad] "
          "| max |F_y| / max |F_x| | wall [s] |")
    print("|---|---|---|---|---|---|---|")
    for model in a.models.split(","):
        for fill in FILLS:
            sc = scenario_from_dict({"liquid": {"fill": fill}, "slosh": {"model": model, "cells": a.cells},
                                     "run": {"end_time": a.end}})
            t0 = time.perf_counter()
            res = railslosh.simulate(sc)
            s, ds = res.summary, res.timeseries
            ratio = s["max_abs_slosh_force_x_N"] / (s["liquid_mass_kg"] * s["max_deceleration_m_s2"])
            lat = float(abs(ds["F_fy"]).max()) / max(s["max_abs_slosh_force_x_N"], 1e-30)
            print(f"| {model} | {fill:.0%} | {s['complete']} | {ratio:.3f} | {s['max_abs_carbody_roll_rad']:.2e} "
                  f"| {lat:.2e} | {time.perf_counter() - t0:.1f} |", flush=True)
    sc = scenario_from_dict({"slosh": {"model": "rigid"}, "coupling": {"scheme": "naive"}, "run": {"end_time": a.end}})
    s = railslosh.simulate(sc).summary
    print(f"\nnaive exchange, rigid liquid, 50 %: complete = {s['complete']}, stopped at t = {s['end_time_s']:.2f} s: "
          f"{s.get('error')}")


if __name__ == "__main__":
    main()
