"""The paper's Table 2 against railslosh with empty and rigid cargo, both brake readings.

Prints a markdown table (model-notes items 15-16). Usage: python validation/table2.py
"""

from __future__ import annotations

import railslosh
from railslosh.scenario import scenario_from_dict

PAPER = {0.3: (19481, 0.64, 27.5, 10.4), 0.5: (32416, 0.49, 37.4, 14.2), 0.7: (45351, 0.37, 47.0, 18.0)}


def run(fill: float, model: str, per: str) -> dict:
    sc = scenario_from_dict({"liquid": {"fill": fill}, "slosh": {"model": model},
                             "brake": {"torque_per": per}, "run": {"end_time": 30.0, "exchange_step": 0.01}})
    return railslosh.simulate(sc).summary


def main() -> None:
    print("| cargo | fill | liquid mass [kg] | brake torque on | max decel. [m/s²] | mean decel. [m/s²] "
          "| stop time [s] | stop distance [m] | paper: mass, max decel., distance, time |")
    print("|---|---|---|---|---|---|---|---|---|")
    for per in ("wheel", "wheelset"):
        s = run(0.5, "none", per)
        print(f"| empty | - | 0 | each {per} | {s['max_deceleration_m_s2']:.3f} | {s['mean_deceleration_m_s2']:.3f} "
              f"| {s['stopping_time_s']:.2f} | {s['stopping_distance_m']:.2f} | - |")
        for fill, (m, a, d, t) in PAPER.items():
            s = run(fill, "rigid", per)
            print(f"| rigid | {fill:.0%} | {s['liquid_mass_kg']:.0f} | each {per} | {s['max_deceleration_m_s2']:.3f} "
                  f"| {s['mean_deceleration_m_s2']:.3f} | {s['stopping_time_s']:.2f} | {s['stopping_distance_m']:.2f} "
                  f"| {m}, {a}, {d}, {t} |")


if __name__ == "__main__":
    main()
