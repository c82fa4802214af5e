"""Timing of the tank-geometry kernels: python benchmarks/tank.py"""

from __future__ import annotations

import time

import numpy as np

from railslosh.scenario import BaffleConfig, TankConfig
from railslosh.tank import build_tank

CASES = {
    "cylinder/flat": TankConfig(),
    "cylinder/ellipsoidal": TankConfig(heads="ellipsoidal"),
    "cylinder/torispherical": TankConfig(heads="torispherical"),
    "cylinder/3 baffles": TankConfig(
        baffles=[BaffleConfig(x=x, opening="circle", size=0.5) for x in (-3.0, 0.0, 3.0)]
    ),
    "box": TankConfig(shape="box"),
}


def _time(f, n: int = 1) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        f()
    return (time.perf_counter() - t0) / n


def main() -> None:
    g = np.array([0.07, 0.0, 1.0])
    g /= np.linalg.norm(g)
    for name, cfg in CASES.items():
        t = build_tank(cfg)
        lo, hi = t.bounds()
        v = 0.3 * t.volume
        d = t.level_for_volume(g, v)
        rb = _time(lambda t=t, d=d: t.region_below(g, d), 50)
        lv = _time(lambda t=t, v=v: t.level_for_volume(g, v), 10)
        row = [f"{name:24s} region_below {rb * 1e3:6.2f} ms  level_for_volume {lv * 1e3:6.2f} ms"]
        for n in ((150, 30, 30), (300, 60, 60)):
            dx = (hi - lo) / np.array(n) * 1.0001
            dt = _time(lambda t=t, lo=lo, dx=dx, n=n: t.cell_fractions(lo, dx, n))
            row.append(f"cells {n}: {dt:.3f} s")
        print("  ".join(row))


if __name__ == "__main__":
    main()
