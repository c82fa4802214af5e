"""Conservative repair of the volume fraction after the advection sweeps.

Split geometric VOF keeps f in [0, 1] only up to the splitting error: over-filled small cut
cells and strongly divergent gas-side velocities leave values slightly outside. They are
first moved to open neighbours (:func:`redistribute`), the rest is clipped
(:func:`clip_fraction`), and the clipped volume is put back on the interface cells
(:func:`restore_volume`), so that the liquid volume is conserved to round-off.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernel import parallel_kernel


@njit(cache=True)
def redistribute(
    f: np.ndarray,
    vol: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    az: np.ndarray,
    df: np.ndarray,
    tol: float,
    passes: int,
) -> float:
    """Conservative repair of fractions outside [0, 1] (over-filled small cut cells, split
    sweeps in strongly divergent gas-side velocities): the excess of an over-full cell goes
    to its open face neighbours in proportion to their free room, the deficit of a negative
    cell is taken from them in proportion to their liquid (mass redistribution, e.g.
    Harvie & Fletcher 2000). Each pass computes all transfers from the state before it
    (independent of the loop order, so mirror-symmetric flows stay symmetric); ``passes``
    passes. Values within tol of [0, 1] are left to the final clip. ``df`` is scratch of
    f's shape. Returns the volume (cell volumes) still out of bounds."""
    nx, ny, nz = f.shape
    left = 0.0
    for _p in range(passes):
        df[:] = 0.0
        left = 0.0
        found = False
        for i in range(nx):
            for j in range(ny):
                for k in range(nz):
                    v = f[i, j, k]
                    over = v > 1.0 + tol
                    under = v < -tol
                    if not (over or under):
                        continue
                    found = True
                    vc = vol[i, j, k]
                    amount = (v - 1.0) * vc if over else -v * vc
                    cap = 0.0
                    for q in range(6):
                        a, b, c, ok = _open_nb(i, j, k, q, ax, ay, az)
                        if ok:
                            cap += _room(f[a, b, c], over) * vol[a, b, c]
                    if cap <= 0.0:
                        left += amount
                        continue
                    moved = min(amount, cap)
                    sign = 1.0 if over else -1.0
                    for q in range(6):
                        a, b, c, ok = _open_nb(i, j, k, q, ax, ay, az)
                        if ok:
                            df[a, b, c] += sign * _room(f[a, b, c], over) / cap * moved
                    df[i, j, k] += (-moved if over else moved) / vc
                    left += amount - moved
        if not found:
            break
        for i in range(nx):
            for j in range(ny):
                for k in range(nz):
                    if df[i, j, k] != 0.0:
                        f[i, j, k] += df[i, j, k]
    return left


@njit(cache=True, inline="always")
def _room(fn: float, over: bool) -> float:
    """What a neighbour with fraction fn can take (over: free room 1 - fn) or give (its
    liquid fn), >= 0."""
    return max(1.0 - fn, 0.0) if over else max(fn, 0.0)


@njit(cache=True, inline="always")
def _open_nb(i: int, j: int, k: int, q: int, ax: np.ndarray, ay: np.ndarray, az: np.ndarray):  # noqa: ANN202
    """Neighbour q of (i, j, k) (see ``_nb``) and whether it is inside the grid behind an
    open face."""
    nx, ny, nz = ax.shape[0] - 1, ay.shape[1] - 1, az.shape[2] - 1
    a, b, c, af = _nb(i, j, k, q, ax, ay, az)
    ok = af > 0.0 and 0 <= a < nx and 0 <= b < ny and 0 <= c < nz
    return a, b, c, ok


@njit(cache=True, inline="always")
def _nb(i: int, j: int, k: int, q: int, ax: np.ndarray, ay: np.ndarray, az: np.ndarray):  # noqa: ANN202
    """Neighbour q (0..5: -x, +x, -y, +y, -z, +z) of cell (i, j, k) and the open fraction
    of the face between them."""
    if q == 0:
        return i - 1, j, k, ax[i, j, k]
    if q == 1:
        return i + 1, j, k, ax[i + 1, j, k]
    if q == 2:
        return i, j - 1, k, ay[i, j, k]
    if q == 3:
        return i, j + 1, k, ay[i, j + 1, k]
    if q == 4:
        return i, j, k - 1, az[i, j, k]
    return i, j, k + 1, az[i, j, k + 1]


@parallel_kernel(cache=True)
def clip_fraction(f: np.ndarray, vol: np.ndarray, out: np.ndarray) -> float:
    """Clip f to [0, 1]; return the clipped liquid volume (in cell volumes, signed: > 0
    when liquid was removed). ``out`` (nx,) is scratch."""
    nx, ny, nz = f.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        s = 0.0
        for j in range(ny):
            for k in range(nz):
                v = f[i, j, k]
                if v < 0.0:
                    s += v * vol[i, j, k]
                    f[i, j, k] = 0.0
                elif v > 1.0:
                    s += (v - 1.0) * vol[i, j, k]
                    f[i, j, k] = 1.0
        out[i] = s
    return out[:nx].sum()


@parallel_kernel(cache=True)
def restore_volume(f: np.ndarray, vol: np.ndarray, amount: float, out: np.ndarray) -> float:
    """Add ``amount`` cell volumes of liquid (negative: remove) to the interface cells
    (0 < f < 1) in proportion to w = f (1 - f) vol: a displacement of the free surface
    along its normal, spread over the surface. w vanishes at f = 0 and 1, and each cell is
    kept in [0, 1] (what that cap refuses is returned: the amount that did not fit).
    ``out`` (nx,) is scratch."""
    nx, ny, nz = f.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        s = 0.0
        for j in range(ny):
            for k in range(nz):
                v = f[i, j, k]
                if 0.0 < v < 1.0:
                    s += v * (1.0 - v) * vol[i, j, k]
        out[i] = s
    total = out[:nx].sum()
    if total <= 0.0 or amount == 0.0:
        return amount
    scale = amount / total
    for i_ in prange(nx):
        i = np.int64(i_)
        placed = 0.0
        for j in range(ny):
            for k in range(nz):
                v = f[i, j, k]
                if 0.0 < v < 1.0:
                    dv = scale * v * (1.0 - v)
                    nv = min(max(v + dv, 0.0), 1.0)
                    placed += (nv - v) * vol[i, j, k]
                    f[i, j, k] = nv
        out[i] = placed
    return amount - out[:nx].sum()
