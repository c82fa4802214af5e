"""Brake: a friction torque on each wheelset (paper eq. 11, made a friction law).

Command T(t) = n T_max (1 - exp(-(t - t_a)/tau)) for t > t_a, with n = 2 for
``torque_per = "wheel"`` (the literal eq. 8: 2 T_b per wheelset) and n = 1 for
``"wheelset"``. The torque applied opposes the wheel's rotation and never reverses it
(model-notes item 7): T_applied = T(t) tanh(w / w0). At standstill this holds the wheel like
a very stiff viscous clamp (slip speed below r w0 atanh(load/T)).
"""

from __future__ import annotations

import math

import numpy as np


def commanded_torque(t: float, torque_max: float, per: str, ramp_time: float, t_apply: float) -> float:
    """Brake torque command per wheelset, N m."""
    if t <= t_apply or torque_max == 0.0:
        return 0.0
    n = 2.0 if per == "wheel" else 1.0
    return n * torque_max * (1.0 - math.exp(-(t - t_apply) / ramp_time))


def friction_torque(command: float, omega: np.ndarray, omega0: float) -> tuple[np.ndarray, np.ndarray]:
    """Applied friction torque (opposing forward rolling, N m) and its derivative d/d omega."""
    th = np.tanh(omega / omega0)
    return command * th, command * (1.0 - th * th) / omega0
