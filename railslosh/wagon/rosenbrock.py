"""The wagon's adaptive Rosenbrock 2(3) loop as one Numba kernel.

``integrators.ROS23`` steps any ``fun``/``jac`` from Python, one call per step; for the wagon
the per-step Python (error norm, step-size control, event check) cost more than the fused
step itself. ``advance`` runs the same control law inside Numba from t to ``t_bound``:

- error norm  ||e|| = sqrt(mean((e_i / (atol + rtol max(|y_i|, |y_new_i|)))^2)) (``error_norm``);
- a rejected step shrinks h by max(0.2, 0.9 ||e||^(-1/3)) (0.2 on a non-finite error), at most
  60 times, and fails below 1e-14 max(1, |t|);
- an accepted step's successor is h min(5, 0.9 ||e||^(-1/3)), and a step cut short only to land
  on t_bound keeps the size it had earned (Shampine & Reichelt, SIAM J. Sci. Comput. 18, 1997;
  the controller of MATLAB's ode23s).

It returns after a step in which y[ev_i] - ev_c crossed zero in the direction ev_dir (-1, +1 or
0 for either; ev_i < 0 watches nothing), so that ``integrators.Stepper`` locates the event on
the step's dense output as it does for every solver. Arrays and scalars only (``kernels.py``'s
parameter layout).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..integrators import FUSED
from .kernels import ros23_step

#: status codes of ``advance``: the protocol's three (``integrators.FUSED``), then the failures
OK, EVENT, STALLED = FUSED["ok"], FUSED["event"], FUSED["stalled"]
TOO_SMALL, REJECTED, NON_FINITE = 3, 4, 5
MESSAGES = {TOO_SMALL: "step size too small", REJECTED: "too many rejected steps", NON_FINITE: "non-finite state"}


@njit(cache=True)
def error_norm(err, y, y_new, rtol, atol):
    """RMS of the error scaled by atol + rtol max(|y|, |y_new|)."""
    s = 0.0
    for i in range(err.shape[0]):
        e = err[i] / (atol + rtol * max(abs(y[i]), abs(y_new[i])))
        s += e * e
    return math.sqrt(s / err.shape[0])


@njit(cache=True)
def _crossed(g0, g1, direction):
    falling, rising = g0 >= 0.0 > g1, g0 <= 0.0 < g1
    if direction < 0.0:
        return falling
    if direction > 0.0:
        return rising
    return falling or rising


@njit(cache=True)
def advance(t, y, f, h_abs, t_bound, rtol, atol, max_step, max_steps, ev_i, ev_c, ev_dir,
            pf, Qg, Ktot, C, Minv, ext1, dext, zw, phw, bw, thb):
    """Adaptive ros23 steps from (t, y, f = rhs(t, y)) towards t_bound (see the module doc).
    Returns (t, y, f, h_abs, h_prev, t_old, y_old, f_old, steps, status)."""
    t_old, y_old, f_old, h_prev = t, y, f, 0.0
    steps = 0
    while t < t_bound - 1e-12 * max(1.0, t_bound):
        if steps > max_steps:
            return t, y, f, h_abs, h_prev, t_old, y_old, f_old, steps, STALLED
        h_try = min(h_abs, max_step)
        h_cut = min(h_try, abs(t_bound - t))
        h = h_cut
        status = REJECTED
        for _ in range(60):
            y_new, f_new, err = ros23_step(t, y, f, h, pf, Qg, Ktot, C, Minv, ext1, dext, zw, phw, bw, thb)
            en = error_norm(err, y, y_new, rtol, atol)
            if math.isfinite(en) and en <= 1.0:
                status = OK
                break
            h *= 0.2 if not math.isfinite(en) else max(0.2, 0.9 * en ** (-1.0 / 3.0))
            if h < 1e-14 * max(1.0, abs(t)):
                status = TOO_SMALL
                break
        if status != OK:
            return t, y, f, h_abs, h_prev, t_old, y_old, f_old, steps, status
        t_old, y_old, f_old = t, y, f
        t = t + h if abs(t_bound - (t + h)) > 1e-14 * max(1.0, abs(t)) else t_bound
        y, f, h_prev = y_new, f_new, h
        h_next = h * min(5.0, 0.9 * max(en, 1e-10) ** (-1.0 / 3.0))
        if h == h_cut and h_cut < h_try:
            h_next = max(h_next, h_try)
        h_abs = h_next
        steps += 1
        if not np.all(np.isfinite(y)):
            return t, y, f, h_abs, h_prev, t_old, y_old, f_old, steps, NON_FINITE
        if ev_i >= 0 and _crossed(y_old[ev_i] - ev_c, y[ev_i] - ev_c, ev_dir):
            return t, y, f, h_abs, h_prev, t_old, y_old, f_old, steps, EVENT
    return t, y, f, h_abs, h_prev, t_old, y_old, f_old, steps, OK
