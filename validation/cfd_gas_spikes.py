"""Where the adiabatic bubbles' single-step force spikes come from (issue #13 item 2).

Prescribed braking (5 m/s, 0.49 m/s^2, 1 s ramp) of the paper's cylinder with
``slosh.gas = "adiabatic"``; per exchange step the reported, wall and balance F_x over m_f a,
the number of bubbles (and those above the passive size), the largest gauge pressure, the
smallest live bubble, max |u| and the gas springs' time-step limit. Prints the steps of the
eight largest |F_x| and the largest of each force (docs/cfd.md, "The air cushion"; the figures:
docs/cfd-journal.md, "The adiabatic bubbles").

    python validation/cfd_gas_spikes.py [--cells 6000] [--end 3] [--fill 0.95] [--min-cells 4]
        [--window 5.5 5.7]
"""

from __future__ import annotations

import argparse

import numpy as np
from cfd_loads_balance import Braking

from railslosh.build import build
from railslosh.scenario import scenario_from_dict
from railslosh.slosh.base import TankMotion


def history(cells: int, end: float, fill: float, min_cells: float | None = None,
            window: tuple[float, float] | None = None) -> tuple[np.ndarray, object]:
    """Rows (t, F/ma, wall/ma, mb/ma, bubbles, live, max |pg|, min live V, max |pg| live,
    max |u|, dt_max) per exchange step, and the model; inside ``window`` (t0, t1) each step's
    forces and every bubble's volume (m^3) and gauge pressure (Pa) are printed."""
    sc = scenario_from_dict({"liquid": {"fill": fill}, "slosh": {"model": "cfd", "cells": cells, "gas": "adiabatic"},
                             "run": {"mode": "prescribed", "end_time": end, "exchange_step": 0.01},
                             "motion": {"kind": "braking", "initial_speed": 5.0, "deceleration": 0.49,
                                        "ramp_time": 1.0}})
    m = build(sc)[1].slosh
    if min_cells is not None:  # the passive size, in cell volumes (SolverSettings.gas_min_cells)
        m.solver.bubbles.v_min = min_cells * m.solver.grid.cell_volume * m.solver.halves
    s, mo, dt = m.solver, Braking(5.0, 0.49), 0.01
    m.initialize(mo.state(0.0))
    ma = m.mass * 0.49
    rows = []
    for i in range(int(round(end / dt))):
        t0 = i * dt
        ld = m.advance(TankMotion(t0, dt, mo.state(t0), mo.state(t0 + dt)))
        b = s.bubbles
        p, V = b.pressures()[1:] - b.p0, b.V[1:]
        live = V >= b.v_min
        e = ld.extra
        if window is not None and window[0] <= t0 + dt <= window[1]:
            print(f"t {t0 + dt:6.2f}  F/ma {ld.force[0] / ma:6.2f} wall {e['wall_force_x'] / ma:6.2f} "
                  f"mb {e['mb_force_x'] / ma:6.2f}  V " + " ".join(f"{v:.3f}" for v in V) + "  pg "
                  + " ".join(f"{q:.0f}" for q in p) + f"  max|u| {s.speeds().max():.2f}", flush=True)
        rows.append((t0 + dt, ld.force[0] / ma, e["wall_force_x"] / ma, e["mb_force_x"] / ma, len(V), live.sum(),
                     np.abs(p).max() if len(p) else 0.0, V[live].min() if live.any() else 0.0,
                     np.abs(p[live]).max() if live.sum() > 1 else 0.0, s.speeds().max(), b.dt_max))
    return np.array(rows, float), m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells", type=int, default=6000)
    ap.add_argument("--end", type=float, default=3.0)
    ap.add_argument("--fill", type=float, default=0.95)
    ap.add_argument("--min-cells", type=float, default=None, help="passive size in cell volumes (default 4)")
    ap.add_argument("--window", type=float, nargs=2, default=None, help="print every step between t0 and t1")
    a = ap.parse_args()
    h, m = history(a.cells, a.end, a.fill, a.min_cells, a.window)
    print(f"grid {m.solver.grid.n}, passive below {m.solver.bubbles.v_min:.3f} m^3")
    print("t s     F/ma   wall/ma    mb/ma  bubbles  live  max|pg| Pa  min V live  max|pg| live  max|u|   dt_max")
    for r in h[np.sort(np.argsort(-np.abs(h[:, 1]))[:8])]:
        print(" ".join(f"{x:9.3g}" for x in r))
    print(f"largest |F_x| / m_f a: reported {np.abs(h[:, 1]).max():.2f}, wall {np.abs(h[:, 2]).max():.2f}, "
          f"balance {np.abs(h[:, 3]).max():.2f}")


if __name__ == "__main__":
    main()
