"""Momentum advection on the staggered grid: limited upwind finite-volume fluxes.

For a velocity component q (on the faces normal to d) and each direction e, the advective
term ``a_e dq/dx_e`` is written as a flux difference minus ``q`` times the divergence of the
advecting velocity, with the advected value at the mid-points reconstructed by MUSCL
(van Leer 1979 limiter) on the upwind side:

    (a.grad q)_P = sum_e [A_{e+} (Q_{e+} - q_P) - A_{e-} (Q_{e-} - q_P)] / h_e

(A: advecting velocity at the mid-points, by averaging the two nearest staggered values).
It is TVD under forward Euler for Courant numbers below 1/2 and second order away from
extrema. Walls carry A = 0, so no ghost values are needed. With ``ymir`` the lower y
boundary is a symmetry plane: values beyond it are mirror images (u, w even; v odd), so
the limited slopes next to the plane are those of the whole domain.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def sh(i: int, j: int, k: int, d: int, s: int) -> tuple[int, int, int]:
    """(i, j, k) shifted by s along direction d."""
    if d == 0:
        return i + s, j, k
    if d == 1:
        return i, j + s, k
    return i, j, k + s


@njit(cache=True, inline="always")
def at_clamped(q: np.ndarray, i: int, j: int, k: int, e: int, s: int, d: int = 0, ymir: bool = False) -> float:
    """q (component d) at (i, j, k) shifted by s along e, clamped to the array (zero
    gradient); with ``ymir`` mirrored across the lower y boundary (v odd, u and w even)."""
    n0, n1, n2 = q.shape
    if e == 0:
        ii = min(max(i + s, 0), n0 - 1)
        return q[ii, j, k]
    if e == 1:
        jj = j + s
        if ymir and jj < 0:
            if d == 1:
                return -q[i, min(-jj, n1 - 1), k]
            return q[i, min(-jj - 1, n1 - 1), k]
        jj = min(max(jj, 0), n1 - 1)
        return q[i, jj, k]
    kk = min(max(k + s, 0), n2 - 1)
    return q[i, j, kk]


@njit(cache=True, inline="always")
def _vl(a: float, b: float) -> float:
    """van Leer limited slope from two one-sided differences."""
    p = a * b
    return 2.0 * p / (a + b) if p > 0.0 else 0.0


@njit(cache=True, inline="always")
def advection_term(
    d: int,
    q: np.ndarray,
    vel: tuple[np.ndarray, np.ndarray, np.ndarray],
    i: int,
    j: int,
    k: int,
    h: np.ndarray,
    ymir: bool = False,
) -> float:
    """(u . grad) q at the interior q-point (i, j, k) of component d."""
    q0 = q[i, j, k]
    tot = 0.0
    for e in range(3):
        qm2 = qm1 = qp1 = qp2 = 0.0
        for t in range(4):  # one call site, not four (compile time): shifts -2, -1, 1, 2
            qs = at_clamped(q, i, j, k, e, t - 2 if t < 2 else t - 1, d, ymir)
            if t == 0:
                qm2 = qs
            elif t == 1:
                qm1 = qs
            elif t == 2:
                qp1 = qs
            else:
                qp2 = qs
        if e == d:
            ap = 0.5 * (q0 + qp1)
            am = 0.5 * (qm1 + q0)
        else:
            ve = vel[e]
            a0, b0, c0 = sh(i, j, k, d, -1)
            a1, b1, c1 = sh(a0, b0, c0, e, 1)
            a2, b2, c2 = sh(i, j, k, e, 1)
            ap = 0.5 * (ve[a1, b1, c1] + ve[a2, b2, c2])
            am = 0.5 * (ve[a0, b0, c0] + ve[i, j, k])
        if ap > 0.0:
            qp = q0 + 0.5 * _vl(q0 - qm1, qp1 - q0)
        else:
            qp = qp1 - 0.5 * _vl(qp1 - q0, qp2 - qp1)
        if am > 0.0:
            qm = qm1 + 0.5 * _vl(qm1 - qm2, q0 - qm1)
        else:
            qm = q0 - 0.5 * _vl(q0 - qm1, qp1 - q0)
        tot += (ap * (qp - q0) - am * (qm - q0)) / h[e]
    return tot


@njit(cache=True, inline="always")
def velocity_at_face(d: int, e: int, vel: tuple[np.ndarray, np.ndarray, np.ndarray], i: int, j: int, k: int) -> float:
    """Component e of the velocity at the interior d-face (i, j, k): the face value for
    e == d, else the mean of the four nearest e-faces."""
    if e == d:
        return vel[d][i, j, k]
    ve = vel[e]
    a0, b0, c0 = sh(i, j, k, d, -1)
    a1, b1, c1 = sh(a0, b0, c0, e, 1)
    a2, b2, c2 = sh(i, j, k, e, 1)
    return 0.25 * (ve[a0, b0, c0] + ve[i, j, k] + ve[a1, b1, c1] + ve[a2, b2, c2])
