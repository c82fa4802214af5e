"""The energy balance of an undamped train with the mechanical liquid (issue 25's acceptance).

A locomotive (DB 151) and two tank wagons at 50 %, mechanical analogue, 100 km/h, the emergency
brake in P propagating at 250 m/s from the front, linear couplings of 5 MN/m with no damping.
``train_energy.EnergyBalance`` keeps kinetic + potential + coupling + liquid + dissipated less
its initial value; one line per run: the exchange (``coupling.liquid = "implicit"``: the analogues
inside the train's ODE), the time simulated, the largest residual
over the initial kinetic energy (the issue's bound: 1e-4), the energy dissipated, the liquid
energy's largest magnitude and the wall time.

    python validation/train_energy_balance.py [--end 60]
"""

from __future__ import annotations

import argparse
import time

from railslosh.build import build
from railslosh.scenario import scenario_from_dict
from railslosh.train_energy import EnergyBalance


def run(dt: float, iterations: int, end: float, slosh: str = "mechanical", liquid: str = "exchanged") -> str:
    data = {"run": {"initial_speed": 27.78, "end_time": end, "exchange_step": dt, "rtol": 1e-6, "atol": 1e-8},
            "slosh": {"model": slosh}, "coupling": {"iterations": iterations, "tolerance": 1e-9, "liquid": liquid},
            "train": {"vehicles": [{"kind": "vehicle", "preset": "db151"}, {"kind": "tank_wagon", "count": 2}],
                      "coupling": {"kind": "linear", "stiffness": 5e6, "damping": 0.0}}}
    m = build(scenario_from_dict(data))[1]
    bal, swing, t0 = EnergyBalance(m), 0.0, time.perf_counter()
    for _ in range(int(round(end / dt))):
        m.advance(dt)
        bal.update()
        swing = max(swing, abs(bal.stored["liquid"]))
    wall = time.perf_counter() - t0
    kind = "implicit" if liquid == "implicit" else "explicit" if iterations == 1 else f"iterated ({iterations})"
    return (f"{slosh:10s} {kind:14s} dt {dt:6.3f} s  {end:5.1f} s  residual {bal.worst / bal.kinetic0:8.2e} of "
            f"{bal.kinetic0 / 1e6:6.1f} MJ  dissipated {sum(bal.dissipated.values()) / 1e6:6.1f} MJ  "
            f"liquid up to {swing / 1e3:7.1f} kJ  stop {m.events()['stop_time']}  wall {wall:5.1f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--end", type=float, default=60.0, help="time simulated by the long runs, s")
    a = ap.parse_args()
    for args in ((0.01, 1, a.end, "mechanical", "implicit"), (0.01, 30, a.end), (0.01, 1, a.end), (0.01, 1, 5.0),
                 (0.005, 1, 5.0), (0.01, 1, 5.0, "rigid")):
        print(run(*args), flush=True)


if __name__ == "__main__":
    main()
