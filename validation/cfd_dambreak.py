"""Dam break against Martin & Moyce (1952) (validation-data.md section 3).

A water column of width a and height 2a at the rear wall of a 2-D tank collapses onto
the dry floor; the surge front Z = x/a is compared with the experiment against
T = t sqrt(2 g / a) up to T = 3 (experiment digitised in the PySPH examples; Koshizuka &
Oka 1996 as a second reference).

    python validation/cfd_dambreak.py [--cells-per-a 20] [--a 0.25]
"""

from __future__ import annotations

import argparse

import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDSolver, SolverSettings, box_grid

G = 9.81
MM_T = np.array([0.832, 1.997, 3.345, 5.091, 6.306, 7.439, 9.237])
MM_Z = np.array([1.217, 2.292, 4.134, 6.980, 8.966, 10.963, 13.970])
KO_T = np.array([0.0, 0.769, 1.537, 2.323, 3.096])
KO_Z = np.array([1.0, 1.252, 1.892, 2.615, 3.624])


def run(
    a: float = 0.25,
    cells_per_a: int = 20,
    t_max: float = 3.0,
    mu: float = 1e-3,
    settings: SolverSettings | None = None,
) -> tuple[np.ndarray, np.ndarray, CFDSolver]:
    """Front history (T, Z) of the dam break; returns (T, Z, solver)."""
    L, H = 5.0 * a, 2.4 * a
    n = (int(round(5 * cells_per_a)), 1, int(round(2.4 * cells_per_a)))
    grid = box_grid(L, 0.1 * a, H, n=n)
    s = CFDSolver(grid, 1000.0, mu, settings)
    x = grid.centres(0)[:, None, None] - grid.lo[0]
    z = grid.lo[2] + grid.n[2] * grid.h[2] - grid.centres(2)[None, None, :]  # height above floor
    f = np.clip((a - (x - 0.5 * grid.h[0])) / grid.h[0], 0, 1) * np.clip(
        (2 * a - (z - 0.5 * grid.h[2])) / grid.h[2], 0, 1
    )
    s.set_fraction(np.broadcast_to(f, grid.n))
    st = TankState.at_rest(G)
    s.equilibrate(st)
    scale = np.sqrt(2 * G / a)
    dt = 0.005
    T, Z = [0.0], [1.0]
    t = 0.0
    while t * scale < t_max - 1e-9:
        s.advance(TankMotion(t, dt, st, st))
        t += dt
        bottom = s.f[:, 0, -1]
        wet = np.nonzero(bottom > 0.5)[0]
        last = int(wet.max())
        nxt = bottom[last + 1] if last + 1 < len(bottom) else 0.0
        # where the bottom-row fraction crosses 1/2 (linear between cell centres)
        front = (last + 0.5 + (bottom[last] - 0.5) / (bottom[last] - nxt)) * grid.h[0]
        T.append(t * scale)
        Z.append(front / a)
    return np.array(T), np.array(Z), s


def main() -> None:
    ap = argparse.ArgumentParser(description="CFD dam break vs Martin & Moyce (1952)")
    ap.add_argument("--cells-per-a", type=int, default=20)
    ap.add_argument("--a", type=float, default=0.25)
    args = ap.parse_args()
    T, Z, s = run(args.a, args.cells_per_a)
    print(f"grid {s.grid.n}, {s.steps} steps, volume drift {s.diagnostics()['liquid_volume_drift_rel']:.2e}")
    print("   T     Z_cfd   Z_MM    err%    Z_KO    err%")
    worst = 0.0
    for Tq in (0.832, 1.5, 1.997, 2.5, 3.0):
        zc = float(np.interp(Tq, T, Z))
        zm = float(np.interp(Tq, np.r_[0.0, MM_T], np.r_[1.0, MM_Z]))
        zk = float(np.interp(Tq, KO_T, KO_Z))
        worst = max(worst, abs(zc / zm - 1))
        print(f"{Tq:5.2f}  {zc:6.3f}  {zm:6.3f}  {100 * (zc / zm - 1):6.1f}  {zk:6.3f}  {100 * (zc / zk - 1):6.1f}")
    print(f"max |error| vs Martin & Moyce for T <= 3: {100 * worst:.1f} % (target < 10 %)")


if __name__ == "__main__":
    main()
