"""Loads of the liquid on the tank: wall pressure (paper eqs. 24-25) plus wall shear.

    F = sum_Q p_i A_i n_i + sum_Q tau_i A_i,     M = sum_Q r_i x F_i     (about O)

over the wetted wall faces Q. The wall pressure is the cell pressure extrapolated to the
wall with the local body force (at a wall the normal velocity vanishes, so
dp/dn = rho F.n): p(r) = p_c + rho F.(r - r_c). On a face that the free surface crosses
(the linear pressure changes sign over it) the positive part of p(r) is integrated on a
sub-grid, so that partially wetted faces carry the right force and moment. Cells that hold
liquid but are gas in the pressure solve (f < 1/2) take their pressure from their deepest
liquid neighbour. Shear: tau = mu u_t / (h/2) from the tangential velocity at the cell
centre (no-slip wall half a cell away). The per-face and cut-cell patch integrals are in
:mod:`.wall_patch`.

An independent check is the liquid's momentum balance in the tank frame (paper eq. 20
integrated over the liquid):

    F_on_tank = int rho F dV - d/dt int rho u dV
              = m (g_eff - alpha x c - omega x (omega x c)) - 2 omega x P - dP/dt,

P = int rho u dV (:mod:`.balance`, with the moment of momentum and the difference quotient).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernel import parallel_kernel
from .wall_patch import (
    FULL,
    NSUB,
    cross,
    cut_patch,
    face_load,
    fallback_point,
    force_density,
    gas_wall,
    patch_frame,
    patch_load,
    sample_point,
)


@njit(cache=True)
def wall_cells(vol: np.ndarray, ax: np.ndarray, ay: np.ndarray, az: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cells that can carry a wall load: open (vol > 0) and cut (vol < ``FULL``) or with a
    closed face. Returns (start (nx+1,), jk (M, 2)): the cells of slab i are
    jk[start[i]:start[i+1]], in increasing (j, k). The grid is fixed, so this is built once."""
    nx, ny, nz = vol.shape
    start = np.zeros(nx + 1, np.int64)
    jk = np.empty((vol.size, 2), np.int64)
    m = 0
    for i in range(nx):
        start[i] = m
        for j in range(ny):
            for k in range(nz):
                if vol[i, j, k] <= 0.0:
                    continue
                closed = (
                    ax[i, j, k] <= 0.0 or ax[i + 1, j, k] <= 0.0 or ay[i, j, k] <= 0.0 or ay[i, j + 1, k] <= 0.0
                    or az[i, j, k] <= 0.0 or az[i, j, k + 1] <= 0.0
                )
                if vol[i, j, k] < FULL or closed:
                    jk[m, 0] = j
                    jk[m, 1] = k
                    m += 1
    start[nx] = m
    return start, jk[:m].copy()


@njit(cache=True)
def patch_geometry(
    start: np.ndarray, jk: np.ndarray, vol: np.ndarray, ax: np.ndarray, ay: np.ndarray, az: np.ndarray,
    lo: np.ndarray, h: np.ndarray, ymir: bool, ay_mir: np.ndarray,
) -> np.ndarray:
    """The fixed geometry of the cut-cell wall patches of the cells ``jk`` (of
    :func:`wall_cells`), for :func:`.wall_patch.patch_load`: row m = (the mean r_m of the n
    sample points of :func:`.wall_patch.cut_patch` in the cell (3), m; their central second
    moments (1/n) sum d d^T, d = r_s - r_m, as (xx, yy, zz, xy, xz, yz), m^2; max |d|, m);
    zeros for a cell that is not cut or has no patch. Built once per grid (80 B per wall cell)."""
    nx = vol.shape[0]
    geo = np.zeros((jk.shape[0], 10))
    px = np.empty(NSUB * NSUB)
    py = np.empty(NSUB * NSUB)
    pz = np.empty(NSUB * NSUB)
    for i in range(nx):
        for m in range(start[i], start[i + 1]):
            j, k = jk[m, 0], jk[m, 1]
            vc = vol[i, j, k]
            if vc <= 0.0 or vc >= FULL:
                continue
            W0, W1, W2, q0, q1, q2, t10, t11, t12, t20, t21, t22 = patch_frame(i, j, k, vc, ax, ay, az, h, ymir,
                                                                                 ay_mir)
            if W0 == 0.0 and W1 == 0.0 and W2 == 0.0:
                continue
            n = 0
            for a in range(NSUB):
                for b in range(NSUB):
                    ok, x, y, z = sample_point(i, j, k, a, b, q0, q1, q2, t10, t11, t12, t20, t21, t22, lo, h)
                    if ok:
                        px[n], py[n], pz[n] = x, y, z
                        n += 1
            if n == 0:  # cut_patch's fallback
                px[0], py[0], pz[0] = fallback_point(i, j, k, q0, q1, q2, lo, h)
                n = 1
            mx, my, mz = px[:n].mean(), py[:n].mean(), pz[:n].mean()
            geo[m, 0], geo[m, 1], geo[m, 2] = mx, my, mz
            r2 = 0.0
            for s in range(n):
                d0, d1, d2 = px[s] - mx, py[s] - my, pz[s] - mz
                geo[m, 3] += d0 * d0 / n
                geo[m, 4] += d1 * d1 / n
                geo[m, 5] += d2 * d2 / n
                geo[m, 6] += d0 * d1 / n
                geo[m, 7] += d0 * d2 / n
                geo[m, 8] += d1 * d2 / n
                r2 = max(r2, d0 * d0 + d1 * d1 + d2 * d2)
            geo[m, 9] = np.sqrt(r2)
    return geo


@parallel_kernel(cache=True)
def wall_loads(
    start: np.ndarray,
    jk: np.ndarray,
    geo: np.ndarray,
    f: np.ndarray,
    cc: np.ndarray,
    p: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    vol: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    az: np.ndarray,
    lo: np.ndarray,
    h: np.ndarray,
    rho: float,
    mu: float,
    g: np.ndarray,
    om: np.ndarray,
    al: np.ndarray,
    part: np.ndarray,
    out: np.ndarray,
    ymir: bool,
    ay_mir: np.ndarray,
    pg: np.ndarray,
    floor: np.ndarray,
) -> None:
    """out[0:3] = pressure + shear force of the liquid on the walls, out[3:6] = its moment
    about O, out[6:9] = the shear force alone; tank frame. part (nx, 9) is scratch.

    With ``ymir`` the lower y boundary is a symmetry plane, not a wall: it carries no load,
    and the cut cells next to it take their wall patch from the whole grid's open fractions
    there (``ay_mir`` (nx, nz); any array of that shape without ``ymir``). The result is
    then the half tank's; :func:`mirror_loads` adds the mirror image. ``pg``: the gauge
    pressure of the gas cells' bubbles (:mod:`.bubbles`; zeros for the void), acting on the
    gas part (1 - f) of their walls at the wall's area centre. Only the cells of
    :func:`wall_cells` (``start``, ``jk``) are visited: no other cell has a wall; ``geo`` is
    their :func:`patch_geometry` (a cut-cell patch wholly wet or dry in closed form, one the
    surface crosses sampled). ``floor`` (per wall cell, Pa; zeros for a single-phase gas):
    the wall pressure is max(p(r), floor), i.e. floor uniformly on the cell's walls plus the
    positive part of p(r) - floor (the two-phase gas's pressure in place of the void's 0,
    :func:`.two_phase.wall_floor`)."""
    nx, ny, nz = f.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for q in range(9):
            part[i, q] = 0.0
        xc = lo[0] + (i + 0.5) * h[0]
        for m in range(start[i], start[i + 1]):
            j = jk[m, 0]
            k = jk[m, 1]
            yc = lo[1] + (j + 0.5) * h[1]
            fc = f[i, j, k]
            if vol[i, j, k] <= 0.0:
                continue
            zc = lo[2] + (k + 0.5) * h[2]
            if pg[i, j, k] != 0.0 and not cc[i, j, k] and fc < 1.0:
                gas_wall(i, j, k, xc, yc, zc, (1.0 - fc) * pg[i, j, k], vol[i, j, k], ax, ay, az, h,
                          ymir, ay_mir, part, xc, yc, zc)
            pfl = floor[m]
            if pfl != 0.0:  # uniform on the walls, the cut patch's at its centroid
                gas_wall(i, j, k, xc, yc, zc, pfl, vol[i, j, k], ax, ay, az, h, ymir, ay_mir, part,
                         geo[m, 0], geo[m, 1], geo[m, 2])
            if fc <= 0.0:
                continue
            # pressure reference: the cell itself or its deepest liquid neighbour
            ri, rj, rk = -1, -1, -1
            if cc[i, j, k]:
                ri, rj, rk = i, j, k
            else:
                best = -1e300
                gx, gy, gz = force_density(xc, yc, zc, g, om, al)
                for e in range(3):
                    for s in (-1, 1):
                        a, b, c = i, j, k
                        if e == 0:
                            a += s
                        elif e == 1:
                            b += s
                        else:
                            c += s
                        if a < 0 or b < 0 or c < 0 or a >= nx or b >= ny or c >= nz:
                            continue
                        if not cc[a, b, c]:
                            continue
                        gs = (gx, gy, gz)[e] * s * h[e]
                        if gs > best:
                            best = gs
                            ri, rj, rk = a, b, c
            if ri < 0:
                continue
            rx = lo[0] + (ri + 0.5) * h[0]
            ry = lo[1] + (rj + 0.5) * h[1]
            rz = lo[2] + (rk + 0.5) * h[2]
            fx, fy, fz = force_density(rx, ry, rz, g, om, al)
            pref = p[ri, rj, rk] - pfl
            full = vol[i, j, k] >= FULL
            if not full:
                if patch_load(geo, m, i, j, k, pref, rx, ry, rz, fx, fy, fz, rho, ax, ay, az, h, ymir, ay_mir, part):
                    continue
                cut_patch(i, j, k, pref, rx, ry, rz, fx, fy, fz, rho, vol[i, j, k], ax, ay, az, lo, h, ymir, ay_mir,
                          part)
                continue
            for d in range(3):
                if d == 0:
                    am, ap = ax[i, j, k], ax[i + 1, j, k]
                elif d == 1:
                    am, ap = ay[i, j, k], ay[i, j + 1, k]
                else:
                    am, ap = az[i, j, k], az[i, j, k + 1]
                for side in range(2):
                    sgn = -1.0 if side == 0 else 1.0
                    closed = (am if side == 0 else ap) <= 0.0
                    if not closed or (ymir and d == 1 and side == 0 and j == 0):
                        continue
                    off = 0.5 * sgn * h[d]
                    cx = xc + (off if d == 0 else 0.0)
                    cy = yc + (off if d == 1 else 0.0)
                    cz = zc + (off if d == 2 else 0.0)
                    ld = face_load(pref, rx, ry, rz, fx, fy, fz, rho, cx, cy, cz, d, sgn, h)
                    for q in range(6):
                        part[i, q] += ld[q]
                    # wall shear from the tangential velocity (uncut cells)
                    if mu > 0.0:
                        uc = (
                            0.5 * (u[i, j, k] + u[i + 1, j, k]),
                            0.5 * (v[i, j, k] + v[i, j + 1, k]),
                            0.5 * (w[i, j, k] + w[i, j, k + 1]),
                        )
                        wgt = min(fc, 1.0) * mu * h[(d + 1) % 3] * h[(d + 2) % 3] / (0.5 * h[d])
                        for e in range(3):
                            if e == d:
                                continue
                            fs = wgt * uc[e]
                            e0, e1, e2 = cross(
                                cx,
                                cy,
                                cz,
                                fs if e == 0 else 0.0,
                                fs if e == 1 else 0.0,
                                fs if e == 2 else 0.0,
                            )
                            part[i, e] += fs
                            part[i, 6 + e] += fs
                            part[i, 3] += e0
                            part[i, 4] += e1
                            part[i, 5] += e2
    for q in range(9):
        out[q] = part[:, q].sum()


def mirror_loads(out: np.ndarray) -> None:
    """Loads of the whole tank from those of its half y >= 0 (in place on the 9 values of
    :func:`wall_loads`): the mirror image of a load (F, M) at (x, y, z) is (Fx, -Fy, Fz) at
    (x, -y, z), whose moment is (-Mx, My, -Mz); so F = (2 Fx, 0, 2 Fz), M = (0, 2 My, 0)."""
    for q in (0, 2, 4, 6, 8):
        out[q] *= 2.0
    for q in (1, 3, 5, 7):
        out[q] = 0.0
