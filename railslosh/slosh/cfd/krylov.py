"""Vector kernels of the conjugate-gradient iteration (:class:`.multigrid.Poisson`): dot
products, the x / r update with the max-norm of the residual, the new search direction.
The maxima are NaN-safe (a NaN wins), so a blown-up solve is seen."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernel import parallel_kernel


@parallel_kernel(cache=True)
def dot(a: np.ndarray, b: np.ndarray, part: np.ndarray) -> float:
    """sum a * b (part: (n0,) scratch)."""
    n0, n1, n2 = a.shape
    for i_ in prange(n0):
        i = np.int64(i_)
        s = 0.0
        for j in range(n1):
            for k in range(n2):
                s += a[i, j, k] * b[i, j, k]
        part[i] = s
    return part[:n0].sum()


@parallel_kernel(cache=True)
def cg_update(x: np.ndarray, r: np.ndarray, p: np.ndarray, q: np.ndarray, alpha: float, part: np.ndarray) -> float:
    """x += alpha p; r -= alpha q; return max |r|."""
    n0, n1, n2 = x.shape
    for i_ in prange(n0):
        i = np.int64(i_)
        m = 0.0
        for j in range(n1):
            for k in range(n2):
                x[i, j, k] += alpha * p[i, j, k]
                rv = r[i, j, k] - alpha * q[i, j, k]
                r[i, j, k] = rv
                if not (abs(rv) <= m):
                    m = abs(rv)
        part[i] = m
    m = 0.0
    for i in range(n0):
        if not (part[i] <= m):
            m = part[i]
    return m


@parallel_kernel(cache=True)
def cg_direction(p: np.ndarray, z: np.ndarray, beta: float) -> None:
    """p = z + beta p."""
    n0, n1, n2 = p.shape
    for i_ in prange(n0):
        i = np.int64(i_)
        for j in range(n1):
            for k in range(n2):
                p[i, j, k] = z[i, j, k] + beta * p[i, j, k]


@parallel_kernel(cache=True)
def max_abs(a: np.ndarray, part: np.ndarray) -> float:
    """max |a| (NaN propagates)."""
    n0, n1, n2 = a.shape
    for i_ in prange(n0):
        i = np.int64(i_)
        m = 0.0
        for j in range(n1):
            for k in range(n2):
                if not (abs(a[i, j, k]) <= m):
                    m = abs(a[i, j, k])
        part[i] = m
    m = 0.0
    for i in range(n0):
        if not (part[i] <= m):
            m = part[i]
    return m


@njit(cache=True)
def mask_inactive(x: np.ndarray, diag: np.ndarray) -> None:
    """x = 0 where the cell carries no unknown."""
    n0, n1, n2 = x.shape
    for i_ in range(n0):
        i = np.int64(i_)
        for j in range(n1):
            for k in range(n2):
                if diag[i, j, k] == 0.0:
                    x[i, j, k] = 0.0


@parallel_kernel(cache=True)
def extrapolate_guess(x: np.ndarray, x_prev: np.ndarray, c: float) -> None:
    """x, x_prev <- x + c (x - x_prev), x (the warm start's linear extrapolation, one pass)."""
    n0, n1, n2 = x.shape
    for i_ in prange(n0):
        i = np.int64(i_)
        for j in range(n1):
            for k in range(n2):
                xo = x[i, j, k]
                x[i, j, k] = xo + c * (xo - x_prev[i, j, k])
                x_prev[i, j, k] = xo
