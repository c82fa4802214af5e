"""Constant deceleration held with a viscous liquid (validation-data.md section 4).

A 2-D box (1 m x 0.6 m, 0.3 m deep) is decelerated by a (smooth 2 s ramp, then held);
with a viscous liquid (mu = 10 Pa s) the slosh dies out and the free surface must be a
plane at atan(a/g) (target within 2 %), the longitudinal force m a (target within 1 %),
the centroid that of the liquid below the tilted plane, x_c = L^2 tan(theta) / (12 h).

    python validation/cfd_deceleration.py [--a 1.0] [--nx 16 32] [--time 6]
"""

from __future__ import annotations

import argparse

import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, box_grid

G = 9.81


def run(nx: int, a: float, t_end: float, mu: float = 10.0) -> dict:
    """One run; returns the figures at t_end."""
    L, H, depth = 1.0, 0.6, 0.3
    m = CFDModel(box_grid(L, 0.1, H, n=(nx, 1, int(round(nx * H / L)))), depth / H, 1000.0, mu, G)
    m.initialize(TankState.at_rest(G))

    def st(t: float) -> TankState:
        r = min(t / 2.0, 1.0)
        r = r * r * (3 - 2 * r)
        return TankState(np.array([a * r, 0.0, G]), np.zeros(3), np.zeros(3))

    dt = 0.02
    for i in range(int(round(t_end / dt))):
        loads = m.advance(TankMotion(i * dt, dt, st(i * dt), st((i + 1) * dt)))
    s = m.solver
    col = (s.f * s.vol).sum(axis=2)[:, 0] * s.h[2]
    x = s.grid.centres(0)
    slope = np.polyfit(x[2:-2], col[2:-2], 1)[0]
    return {
        "angle_rel": np.arctan(slope) / np.arctan(a / G) - 1,
        "fx_rel": loads.force[0] / (m.mass * a) - 1,
        "fz_rel": loads.force[2] / (m.mass * G) - 1,
        "xc_rel": loads.centroid[0] / (L**2 * (a / G) / (12 * depth)) - 1,
        "mb_rel": loads.extra["mb_force_x"] / (m.mass * a) - 1,
        "umax": float(s.speeds().max()),
        "drift": m.diagnostics()["liquid_volume_drift_rel"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description="CFD steady-deceleration limit")
    ap.add_argument("--a", type=float, default=1.0)
    ap.add_argument("--nx", type=int, nargs="+", default=[16, 32])
    ap.add_argument("--time", type=float, default=6.0)
    args = ap.parse_args()
    print(f"a = {args.a} m/s^2, theory angle {np.degrees(np.arctan(args.a / G)):.3f} deg")
    print("nx   angle err %  Fx/(m a)-1 %  Fz/(m g)-1 %  x_c err %  F_mom/(m a)-1 %  max|u| m/s  drift")
    for nx in args.nx:
        r = run(nx, args.a, args.time)
        print(
            f"{nx:3d}   {100 * r['angle_rel']:+.3f}      {100 * r['fx_rel']:+.3f}        "
            f"{100 * r['fz_rel']:+.3f}        {100 * r['xc_rel']:+.2f}      {100 * r['mb_rel']:+.3f}"
            f"          {r['umax']:.1e}    {r['drift']:+.1e}"
        )


if __name__ == "__main__":
    main()
