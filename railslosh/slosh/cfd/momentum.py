"""The explicit momentum predictor, fusing advection, viscosity and body force.

    u* = u^n + dt [ -(u.grad)u + nu lap(u) + F ]      on every fluid face,

F from :mod:`.body_force` (eq. 20), advection from :mod:`.advection`, viscosity from
:mod:`.viscosity`. A fluid face is an open interior face next to at least one liquid
cell (the faces whose velocity the projection determines); the other faces keep their
(extrapolated) values. One pass per component reads each array once.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .advection import advection_term
from .body_force import body_term
from .kernel import parallel_kernel
from .viscosity import laplacian_term


@parallel_kernel(cache=True)
def fluid_faces(d: int, cc: np.ndarray, afrac: np.ndarray, mask: np.ndarray) -> None:
    """mask = 1 on open interior d-faces with a liquid cell (cc = 1) on either side."""
    n0, n1, n2 = mask.shape
    nd = cc.shape[d]
    for a_ in prange(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                ia = a if d == 0 else (b if d == 1 else c)
                m = 0
                if 0 < ia < nd and afrac[a, b, c] > 0.0:
                    if d == 0:
                        m = cc[a - 1, b, c] | cc[a, b, c]
                    elif d == 1:
                        m = cc[a, b - 1, c] | cc[a, b, c]
                    else:
                        m = cc[a, b, c - 1] | cc[a, b, c]
                mask[a, b, c] = m


@parallel_kernel(cache=True)
def predict(
    d: int,
    u: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    mask: np.ndarray,
    out: np.ndarray,
    lo: np.ndarray,
    h: np.ndarray,
    dt: float,
    nu: float,
    g: np.ndarray,
    om: np.ndarray,
    al: np.ndarray,
    advect: bool,
    ymir: bool = False,
) -> None:
    """out = u* for component d (see module docstring); ``ymir``: the lower y boundary is a
    symmetry plane."""
    vel = (u, v, w)
    q = vel[d]
    n0, n1, n2 = q.shape
    for a0 in prange(n0):
        a = np.int64(a0)
        for b0 in range(n1):
            b = np.int64(b0)
            for c0 in range(n2):
                c = np.int64(c0)
                if not mask[a, b, c]:
                    out[a, b, c] = q[a, b, c]
                    continue
                rhs = body_term(d, vel, a, b, c, lo, h, g, om, al)
                if nu > 0.0:
                    rhs += nu * laplacian_term(d, q, a, b, c, h, ymir)
                if advect:
                    rhs -= advection_term(d, q, vel, a, b, c, h, ymir)
                out[a, b, c] = q[a, b, c] + dt * rhs


@parallel_kernel(cache=True)
def max_speed(q: np.ndarray, mask: np.ndarray, part: np.ndarray) -> float:
    """max |q| over the fluid faces (NaN propagates). ``part`` (n0,) is scratch."""
    n0, n1, n2 = q.shape
    for a_ in prange(n0):
        a = np.int64(a_)
        m = 0.0
        for b in range(n1):
            for c in range(n2):
                if mask[a, b, c]:
                    x = abs(q[a, b, c])
                    if not (x <= m) and m == m:  # NaN wins and stays (m == m: m is not NaN yet)
                        m = x
        part[a] = m
    r = 0.0
    for a in range(n0):
        x = part[a]
        if not (x <= r) and r == r:
            r = x
    return r


@njit(cache=True, inline="always")
def _nan_max(m: float, x: float) -> float:
    """max(m, x) where a NaN, once met, wins and stays (numba's max drops it by argument order)."""
    return x if (not (x <= m) and m == m) else m


@parallel_kernel(cache=True)
def velocity_limits(
    u: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    mu: np.ndarray,
    mv: np.ndarray,
    mw: np.ndarray,
    h: np.ndarray,
    part: np.ndarray,
    out: np.ndarray,
) -> None:
    """One pass for the time step's velocity limits: out[0:3] = max |q_d| over the fluid faces
    (m/s, as :func:`max_speed`: NaN propagates), out[3] = the local Courant rate: the largest
    over the cells of sum_d max(|q_d-|, |q_d+|) / h_d over the fluid faces of the cell (1/s;
    meaningless if a speed is NaN). ``part`` (nx, 4) is scratch."""
    nx, ny, nz = mu.shape[0] - 1, mu.shape[1], mu.shape[2]
    for i_ in prange(nx):
        i = np.int64(i_)
        su = 0.0
        sv = 0.0
        sw = 0.0
        r = 0.0
        for j in range(ny):
            for k in range(nz):
                a0 = abs(u[i, j, k]) if mu[i, j, k] else 0.0
                a1 = abs(u[i + 1, j, k]) if mu[i + 1, j, k] else 0.0
                b0 = abs(v[i, j, k]) if mv[i, j, k] else 0.0
                b1 = abs(v[i, j + 1, k]) if mv[i, j + 1, k] else 0.0
                c0 = abs(w[i, j, k]) if mw[i, j, k] else 0.0
                c1 = abs(w[i, j, k + 1]) if mw[i, j, k + 1] else 0.0
                su = _nan_max(_nan_max(su, a0), a1)
                sv = _nan_max(_nan_max(sv, b0), b1)
                sw = _nan_max(_nan_max(sw, c0), c1)
                x = max(a0, a1) / h[0] + max(b0, b1) / h[1] + max(c0, c1) / h[2]
                if not (x <= r):
                    r = x
        part[i, 0] = su
        part[i, 1] = sv
        part[i, 2] = sw
        part[i, 3] = r
    for q in range(4):
        r = 0.0
        for i in range(nx):
            r = _nan_max(r, part[i, q])
        out[q] = r
