"""Wall time of compute_modes for the default tank (12.5 m x R 1.285 m, 50 %, 3 modes per
direction, default grid). Run: python benchmarks/modes.py [repeats]; prints the median."""

from __future__ import annotations

import statistics
import sys
import time

from railslosh.scenario import Scenario
from railslosh.slosh.modal import compute_modes
from railslosh.tank import build_tank


def main(repeats: int = 5) -> None:
    sc = Scenario()
    tank = build_tank(sc.tank)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        r = compute_modes(tank, sc.liquid.fill, sc.liquid.density, sc.run.gravity,
                          n_modes=sc.slosh.modes)
        times.append(time.perf_counter() - t)
    print(f"compute_modes default tank: grid {r.grid_shape}, {r.unknowns} unknowns per half grid")
    print(f"runs {repeats}: median {statistics.median(times):.2f} s, "
          f"min {min(times):.2f} s, max {max(times):.2f} s")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
