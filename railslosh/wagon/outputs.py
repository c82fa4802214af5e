"""Brake and adhesion figures of a run for ``summary.json`` (issue 11).

- Wheel locking: a wheelset counts as locked while the wagon moves (v > run.stop_speed) and
  its rolling speed r_w beta' is below 10 % of v (slip ratio above 0.9).
- Sliding distance: the distance the wagon travels while a wheelset is locked (the largest
  over the wheelsets), trapezoidal over the recorded samples.
- Holding capacity: the steepest gradient the fully applied brake holds at standstill,
  min(brake force at standstill, adhesion mu_adh N of every wheel (saturating creep law
  only)) / (M g), as per mille (tan of the angle).
"""

from __future__ import annotations

import math

import numpy as np

from . import brake

LOCK_SLIP = 0.9


def locking(ts: np.ndarray, v: np.ndarray, roll: np.ndarray, stop_speed: float) -> dict:
    """Locked-wheel figures from sampled times (n,), wagon speeds (n,) and wheelset rolling
    speeds r_w beta' (n, 4), m/s."""
    moving = v > stop_speed
    locked = moving[:, None] & (roll < (1.0 - LOCK_SLIP) * v[:, None])
    longest, slide = 0.0, 0.0
    for j in range(locked.shape[1]):
        lk = locked[:, j].astype(float)
        seg = 0.5 * (lk[1:] + lk[:-1]) * np.diff(ts)
        slide = max(slide, float(np.sum(seg * 0.5 * (v[1:] + v[:-1]))))
        run, best = 0.0, 0.0
        for k in range(1, len(ts)):
            run = run + ts[k] - ts[k - 1] if locked[k, j] and locked[k - 1, j] else 0.0
            best = max(best, run)
        longest = max(longest, best)
    return {"wheels_locked": bool(locked.any()), "max_locked_time_s": longest, "sliding_distance_m": slide}


def holding_force(wagon, friction_coefficient: float, angle: float) -> float:
    """Longitudinal force the fully applied brake holds at standstill, N: the brake's holding
    force, limited by adhesion mu W cos(angle) where the creep law saturates."""
    F = brake.holding_force(wagon.brake_params, wagon.p.r_w)
    if wagon.creep_law != "linear":
        F = min(F, friction_coefficient * wagon.total_mass * wagon.g * math.cos(angle))
    return F


def holding(wagon, friction_coefficient: float, gradient: float, angle: float) -> dict:
    """Holding capacity of the fully applied brake on a gradient (per mille), whether it holds
    ``gradient`` (per mille; ``angle`` the same in rad), the brake kind and its cylinder pressure."""
    weight = wagon.total_mass * wagon.g
    F = holding_force(wagon, friction_coefficient, angle)
    cap = 1000.0 * math.tan(math.asin(min(F / weight, 1.0))) if weight > 0 else math.inf
    out = {"holding_capacity_per_mille": cap, "brake_holds_gradient": bool(abs(gradient) <= cap),
           "brake_kind": wagon.bc.kind}
    if wagon.bc.kind == "pneumatic":
        out["max_cylinder_pressure_Pa"] = float(wagon.brake_params[1])
    return out
