"""The car-body roll mode with the CFD liquid: whole tank, mirror half, quasi-static model.

The coupled wagon (default scenario: the paper's tank, default wagon heights) with its car
body rolled by ``--roll`` rad at the start, braking from ``--speed`` m/s (0: at standstill).
Prints the largest |roll - equilibrium| in each half second for

- the quasi-static model (``slosh.model = "quasi_static"``);
- the whole-tank CFD (``slosh.symmetry = "none"``: the antisymmetric flow solved);
- the mirror half (``"auto"``), whose lateral loads are the quasi-static liquid's first-order
  response (``railslosh/slosh/cfd/lateral.py``);
- with ``--old``, the mirror half with the zero lateral loads it had before 2026-12-22, which
  let the roll mode grow (docs/cfd.md, "Mirror plane"; the figures: docs/cfd-journal.md,
  "The mirror half's lateral loads").

    python validation/cfd_mirror_roll.py [--fill 0.7] [--cells 3000] [--end 4] [--speed 0] [--old]
"""

from __future__ import annotations

import argparse
import time

from railslosh.build import build
from railslosh.scenario import scenario_from_dict
from railslosh.wagon import layout as L


def envelope(data: dict, roll: float, end: float, old: bool = False) -> list[float]:
    """Largest |roll - equilibrium| in each 0.5 s (every exchange step) after the start."""
    _, model = build(scenario_from_dict(data))
    if old:
        model.slosh.lateral = None
    model.y[L.PHC] += roll
    dt = data["run"]["exchange_step"]
    per = int(round(0.5 / dt))
    out: list[float] = []
    for k in range(int(round(end / dt))):
        model.advance(dt)
        phi = abs(float(model.y[L.PHC] - model.q_eq[L.PHC]))
        if k % per == 0:
            out.append(phi)
        out[-1] = max(out[-1], phi)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fill", type=float, default=0.7)
    ap.add_argument("--cells", type=int, default=3000)
    ap.add_argument("--end", type=float, default=4.0)
    ap.add_argument("--speed", type=float, default=0.0, help="initial speed, m/s")
    ap.add_argument("--roll", type=float, default=1e-4, help="initial car-body roll, rad")
    ap.add_argument("--old", action="store_true", help="also the mirror half with zero lateral loads")
    a = ap.parse_args()
    run = {"end_time": a.end, "exchange_step": 0.01, "initial_speed": a.speed}
    cases = [("quasi-static model", {"model": "quasi_static"}, False),
             ("whole tank (symmetry none)", {"model": "cfd", "cells": a.cells, "symmetry": "none"}, False),
             ("mirror half, lateral loads", {"model": "cfd", "cells": a.cells}, False)]
    if a.old:
        cases.append(("mirror half, zero lateral loads", {"model": "cfd", "cells": a.cells}, True))
    print(f"fill {a.fill}, {a.cells} target cells, v0 {a.speed} m/s, roll {a.roll:g} rad at t = 0")
    print("largest |roll| [rad] in each 0.5 s:")
    for label, slosh, old in cases:
        t0 = time.perf_counter()
        env = envelope({"liquid": {"fill": a.fill}, "slosh": slosh, "run": run}, a.roll, a.end, old)
        print(f"  {label:32s} " + " ".join(f"{x:.2e}" for x in env) + f"   ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
