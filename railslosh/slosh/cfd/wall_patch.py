"""Pressure loads of single wall faces and of cut-cell wall patches, the pieces
:func:`.loads.wall_loads` sums (paper eqs. 24-25 on one face).

The wall pressure is linear about a reference cell, p(r) = p_ref + rho F.(r - r_ref), F the
body force density of eq. (20) without Coriolis (u = 0 at walls). A face the free surface
crosses (p changes sign over it) is integrated where p > 0 on an NSUB x NSUB sub-grid; a cut
cell's wall is one plane patch (the divergence theorem on its open part), sampled the same
way. Kernels take arrays and scalars only.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .vof import plane_alpha

NSUB = 8  # sub-grid per direction on a face crossed by the free surface
TIE = 1e-9  # normal components closer than this count as equal (the cut-cell patch's tangents)
# a cell open to within 1e-9 of its volume is full, not cut: the tanks' FAVOR fractions give many
# interior cells 1 - 2e-16 (on the paper's grid 25,444 of the 35,053 cells below 1), whose wall
# patch (W of round-off size) carries no load
FULL = 1.0 - 1e-9


@njit(cache=True, inline="always")
def force_density(
    x: float, y: float, z: float, g: np.ndarray, om: np.ndarray, al: np.ndarray
) -> tuple[float, float, float]:
    """g_eff - alpha x r - omega x (omega x r) at r (no Coriolis: u = 0 at walls)."""
    # omega x r
    wx = om[1] * z - om[2] * y
    wy = om[2] * x - om[0] * z
    wz = om[0] * y - om[1] * x
    # omega x (omega x r)
    cx = om[1] * wz - om[2] * wy
    cy = om[2] * wx - om[0] * wz
    cz = om[0] * wy - om[1] * wx
    ax = al[1] * z - al[2] * y
    ay = al[2] * x - al[0] * z
    az = al[0] * y - al[1] * x
    return g[0] - ax - cx, g[1] - ay - cy, g[2] - az - cz


@njit(cache=True, inline="always")
def cross(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)  # not inlined (compile time): scalars and one array, on the few flat wall faces
def face_load(
    pref: float,
    rx: float,
    ry: float,
    rz: float,
    fx: float,
    fy: float,
    fz: float,
    rho: float,
    cx: float,
    cy: float,
    cz: float,
    d: int,
    sgn: float,
    h: np.ndarray,
) -> tuple[float, float, float, float, float, float]:
    """Pressure force and moment about O of the wall face centred at (cx, cy, cz) with
    outward normal sgn e_d, for the linear pressure p(r) = pref + rho F.(r - r_ref) where
    positive (the wetted part)."""
    t1 = (d + 1) % 3
    t2 = (d + 2) % 3
    p0 = pref + rho * (fx * (cx - rx) + fy * (cy - ry) + fz * (cz - rz))
    F1 = fx if t1 == 0 else (fy if t1 == 1 else fz)
    F2 = fx if t2 == 0 else (fy if t2 == 1 else fz)
    g1 = rho * F1
    g2 = rho * F2
    h1 = h[t1]
    h2 = h[t2]
    area = h1 * h2
    n0 = sgn if d == 0 else 0.0
    n1 = sgn if d == 1 else 0.0
    n2 = sgn if d == 2 else 0.0
    span = 0.5 * (abs(g1) * h1 + abs(g2) * h2)
    if p0 + span <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if p0 - span >= 0.0:
        # int (c + s) x (p0 + G.s) n dA = c x (p0 A n) + (int s (G.s) dA) x n
        f0, f1, f2 = p0 * area * n0, p0 * area * n1, p0 * area * n2
        m0, m1, m2 = cross(cx, cy, cz, f0, f1, f2)
        s1 = g1 * h1 * h1 * area / 12.0
        s2 = g2 * h2 * h2 * area / 12.0
        q0 = (s1 if t1 == 0 else 0.0) + (s2 if t2 == 0 else 0.0)
        q1 = (s1 if t1 == 1 else 0.0) + (s2 if t2 == 1 else 0.0)
        q2 = (s1 if t1 == 2 else 0.0) + (s2 if t2 == 2 else 0.0)
        e0, e1, e2 = cross(q0, q1, q2, n0, n1, n2)
        return f0, f1, f2, m0 + e0, m1 + e1, m2 + e2
    da = area / (NSUB * NSUB)
    F = 0.0
    m0 = 0.0
    m1 = 0.0
    m2 = 0.0
    for a in range(NSUB):
        o1 = ((a + 0.5) / NSUB - 0.5) * h1
        for b in range(NSUB):
            o2 = ((b + 0.5) / NSUB - 0.5) * h2
            ps = p0 + g1 * o1 + g2 * o2
            if ps <= 0.0:
                continue
            q0 = cx + (o1 if t1 == 0 else 0.0) + (o2 if t2 == 0 else 0.0)
            q1 = cy + (o1 if t1 == 1 else 0.0) + (o2 if t2 == 1 else 0.0)
            q2 = cz + (o1 if t1 == 2 else 0.0) + (o2 if t2 == 2 else 0.0)
            fs = ps * da
            e0, e1, e2 = cross(q0, q1, q2, fs * n0, fs * n1, fs * n2)
            F += fs
            m0 += e0
            m1 += e1
            m2 += e2
    return F * n0, F * n1, F * n2, m0, m1, m2


@njit(cache=True)  # not inlined: compile time (the set-up's, or the gas's branch)
def gas_wall(
    i: int, j: int, k: int, xc: float, yc: float, zc: float, pw: float, vc: float, ax: np.ndarray,
    ay: np.ndarray, az: np.ndarray, h: np.ndarray, ymir: bool, ay_mir: np.ndarray, part: np.ndarray,
    px: float, py: float, pz: float,
) -> None:
    """Add the force pw W of a uniform pressure pw on the walls of cell (i, j, k), W = sum_d
    (a- - a+) A_d e_d, and its moment: a full cell's closed faces each at its centre, a cut
    cell's patch at (px, py, pz)."""
    aym = ay_mir[i, k] if (ymir and j == 0) else ay[i, j, k]
    W0, W1, W2 = patch_area(i, j, k, ax, ay, az, h, ymir, ay_mir)
    if vc >= FULL:  # full cell: its closed faces, each at its own centre
        for d in range(3):
            for side in range(2):
                if d == 0:
                    a = ax[i + side, j, k]
                elif d == 1:
                    a = (aym if side == 0 else ay[i, j + 1, k])
                else:
                    a = az[i, j, k + side]
                if a > 0.0 or (ymir and d == 1 and side == 0 and j == 0):
                    continue
                sgn = -1.0 if side == 0 else 1.0
                ar = h[(d + 1) % 3] * h[(d + 2) % 3]
                off = 0.5 * sgn * h[d]
                cx = xc + (off if d == 0 else 0.0)
                cy = yc + (off if d == 1 else 0.0)
                cz = zc + (off if d == 2 else 0.0)
                F0 = pw * ar * sgn if d == 0 else 0.0
                F1 = pw * ar * sgn if d == 1 else 0.0
                F2 = pw * ar * sgn if d == 2 else 0.0
                add_load(part, i, cx, cy, cz, F0, F1, F2)
        return
    add_load(part, i, px, py, pz, pw * W0, pw * W1, pw * W2)


@njit(cache=True)  # not inlined: compile time (the set-up's, or the gas's branch)
def add_load(part: np.ndarray, i: int, x: float, y: float, z: float, F0: float, F1: float, F2: float) -> None:
    """part[i, 0:3] += F, part[i, 3:6] += r x F (the force F applied at r = (x, y, z))."""
    e0, e1, e2 = cross(x, y, z, F0, F1, F2)
    add_wrench(part, i, F0, F1, F2, e0, e1, e2)


@njit(cache=True, inline="always")
def add_wrench(part: np.ndarray, i: int, F0: float, F1: float, F2: float, M0: float, M1: float, M2: float) -> None:
    """part[i, 0:3] += F, part[i, 3:6] += M."""
    part[i, 0] += F0
    part[i, 1] += F1
    part[i, 2] += F2
    part[i, 3] += M0
    part[i, 4] += M1
    part[i, 5] += M2


@njit(cache=True, inline="always")
def patch_area(
    i: int, j: int, k: int, ax: np.ndarray, ay: np.ndarray, az: np.ndarray, h: np.ndarray, ymir: bool,
    ay_mir: np.ndarray,
) -> tuple[float, float, float]:
    """The area vector W = sum_d (a- - a+) A_d e_d of the walls in cell (i, j, k), outward
    (the divergence theorem on its open part; on the mirror plane the whole grid's fraction)."""
    aym = ay_mir[i, k] if (ymir and j == 0) else ay[i, j, k]
    return ((ax[i, j, k] - ax[i + 1, j, k]) * h[1] * h[2], (aym - ay[i, j + 1, k]) * h[0] * h[2],
            (az[i, j, k] - az[i, j, k + 1]) * h[0] * h[1])


@njit(cache=True)  # not inlined: compile time (the set-up's, or the gas's branch)
def patch_frame(
    i: int, j: int, k: int, vc: float, ax: np.ndarray, ay: np.ndarray, az: np.ndarray, h: np.ndarray,
    ymir: bool, ay_mir: np.ndarray,
):
    """The wall patch of cut cell (i, j, k) (open fraction vc): its area vector W = (a- - a+)
    A_d e_d (the divergence theorem on the open part; W = 0: no patch), the foot q of the
    normal from the cell centre to the plane that cuts off the open fraction normal to W (the
    PLIC of the wall; index space) and two unit tangents t1, t2 of that plane (index space)."""
    W0, W1, W2 = patch_area(i, j, k, ax, ay, az, h, ymir, ay_mir)
    if W0 == 0.0 and W1 == 0.0 and W2 == 0.0:
        return W0, W1, W2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    m0, m1, m2 = W0 * h[0], W1 * h[1], W2 * h[2]
    alw = plane_alpha(m0, m1, m2, vc)
    mm = m0 * m0 + m1 * m1 + m2 * m2
    t = (alw - 0.5 * (m0 + m1 + m2)) / mm
    q0, q1, q2 = 0.5 + t * m0, 0.5 + t * m1, 0.5 + t * m2
    mn = np.sqrt(mm)
    u0, u1, u2 = m0 / mn, m1 / mn, m2 / mn
    # tangents: e_a x u normalised (a = the axis least aligned with u, ties
    # within TIE to the lower axis, so that mirror-image cells, whose |u_a|
    # differ by round-off, sample mirror-image points), u x t1
    if abs(u0) <= abs(u1) + TIE and abs(u0) <= abs(u2) + TIE:
        t10, t11, t12 = 0.0, -u2, u1
    elif abs(u1) <= abs(u2) + TIE:
        t10, t11, t12 = u2, 0.0, -u0
    else:
        t10, t11, t12 = -u1, u0, 0.0
    tn = np.sqrt(t10 * t10 + t11 * t11 + t12 * t12)
    t10, t11, t12 = t10 / tn, t11 / tn, t12 / tn
    t20, t21, t22 = cross(u0, u1, u2, t10, t11, t12)
    return W0, W1, W2, q0, q1, q2, t10, t11, t12, t20, t21, t22


@njit(cache=True)  # not inlined: compile time (the set-up's, or the gas's branch)
def sample_point(
    i: int, j: int, k: int, a: int, b: int, q0: float, q1: float, q2: float, t10: float, t11: float, t12: float,
    t20: float, t21: float, t22: float, lo: np.ndarray, h: np.ndarray,
) -> tuple[bool, float, float, float]:
    """The (a, b)-th of the NSUB x NSUB sample points of a cut cell's wall patch (the frame of
    :func:`patch_frame`; the points span 1.8 cells along each tangent): (whether it lies in
    the cell, x, y, z)."""
    o1 = ((a + 0.5) / NSUB - 0.5) * 1.8
    o2 = ((b + 0.5) / NSUB - 0.5) * 1.8
    e0 = q0 + o1 * t10 + o2 * t20
    e1 = q1 + o1 * t11 + o2 * t21
    e2 = q2 + o1 * t12 + o2 * t22
    ok = 0.0 <= e0 <= 1.0 and 0.0 <= e1 <= 1.0 and 0.0 <= e2 <= 1.0
    return ok, lo[0] + (i + e0) * h[0], lo[1] + (j + e1) * h[1], lo[2] + (k + e2) * h[2]


@njit(cache=True)  # not inlined: compile time (the set-up's, or the gas's branch)
def fallback_point(
    i: int, j: int, k: int, q0: float, q1: float, q2: float, lo: np.ndarray, h: np.ndarray
) -> tuple[float, float, float]:
    """The point a patch with no sample in its cell is taken at: the foot of the normal, clamped to the cell."""
    return (lo[0] + (i + min(max(q0, 0.0), 1.0)) * h[0], lo[1] + (j + min(max(q1, 0.0), 1.0)) * h[1],
            lo[2] + (k + min(max(q2, 0.0), 1.0)) * h[2])


@njit(cache=True)  # not inlined: only the patches the surface crosses come here (compile time)
def cut_patch(
    i: int, j: int, k: int, pref: float, rx: float, ry: float, rz: float, fx: float, fy: float, fz: float,
    rho: float, vc: float, ax: np.ndarray, ay: np.ndarray, az: np.ndarray, lo: np.ndarray, h: np.ndarray,
    ymir: bool, ay_mir: np.ndarray, part: np.ndarray,
) -> None:
    """Add to part[i, 0:6] the pressure force and moment about O of the wall patch of cut cell
    (i, j, k) (:func:`patch_frame`), for the linear pressure p(r) = pref + rho F.(r - r_ref)
    where positive, sampled on NSUB x NSUB points of the patch's plane inside the cell about
    the foot of the normal (:func:`patch_load` is the same for a patch wholly wet or dry)."""
    W0, W1, W2, q0, q1, q2, t10, t11, t12, t20, t21, t22 = patch_frame(i, j, k, vc, ax, ay, az, h, ymir, ay_mir)
    if W0 == 0.0 and W1 == 0.0 and W2 == 0.0:
        return
    cnt = 0
    sp = 0.0
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    for a in range(NSUB):
        for b in range(NSUB):
            ok, px, py, pz = sample_point(i, j, k, a, b, q0, q1, q2, t10, t11, t12, t20, t21, t22, lo, h)
            if not ok:
                continue
            cnt += 1
            pw = pref + rho * (fx * (px - rx) + fy * (py - ry) + fz * (pz - rz))
            if pw > 0.0:
                sp += pw
                s0 += pw * px
                s1 += pw * py
                s2 += pw * pz
    if cnt == 0:
        px, py, pz = fallback_point(i, j, k, q0, q1, q2, lo, h)
        pw = pref + rho * (fx * (px - rx) + fy * (py - ry) + fz * (pz - rz))
        cnt = 1
        if pw > 0.0:
            sp, s0, s1, s2 = pw, pw * px, pw * py, pw * pz
    if sp > 0.0:
        pm = sp / cnt  # mean positive pressure over the patch
        F0, F1, F2 = pm * W0, pm * W1, pm * W2
        # moment: sum r_s p_s dA x n = (sum p_s r_s / cnt) x W
        e0, e1, e2 = cross(s0 / cnt, s1 / cnt, s2 / cnt, W0, W1, W2)
        add_wrench(part, i, F0, F1, F2, e0, e1, e2)


@njit(cache=True, inline="always")
def patch_load(
    geo: np.ndarray, m: int, i: int, j: int, k: int, pref: float, rx: float, ry: float, rz: float, fx: float,
    fy: float, fz: float, rho: float, ax: np.ndarray, ay: np.ndarray, az: np.ndarray, h: np.ndarray, ymir: bool,
    ay_mir: np.ndarray, part: np.ndarray,
) -> bool:
    """:func:`cut_patch` in closed form from the patch's fixed geometry ``geo[m]``
    (:func:`.loads.patch_geometry`: the mean r_m of the n sample points, their central second
    moments C = (1/n) sum (r_s - r_m)(r_s - r_m)^T and largest distance R from r_m). p is
    linear, so where it is positive at every sample (p(r_m) > rho |F| R) the samples' mean
    pressure is p(r_m) and their mean of p r is p(r_m) r_m + rho C F; where it is nowhere
    positive (p(r_m) <= -rho |F| R) the patch is dry. Returns False for a patch the surface
    crosses (the caller samples it): the same sums as the sampling, to round-off."""
    W0, W1, W2 = patch_area(i, j, k, ax, ay, az, h, ymir, ay_mir)
    if W0 == 0.0 and W1 == 0.0 and W2 == 0.0:
        return True
    mx, my, mz = geo[m, 0], geo[m, 1], geo[m, 2]
    pm = pref + rho * (fx * (mx - rx) + fy * (my - ry) + fz * (mz - rz))
    span = rho * np.sqrt(fx * fx + fy * fy + fz * fz) * geo[m, 9]
    if pm + span <= 0.0:
        return True
    if pm - span <= 0.0:
        return False
    g0, g1, g2 = rho * fx, rho * fy, rho * fz
    s0 = pm * mx + geo[m, 3] * g0 + geo[m, 6] * g1 + geo[m, 7] * g2
    s1 = pm * my + geo[m, 6] * g0 + geo[m, 4] * g1 + geo[m, 8] * g2
    s2 = pm * mz + geo[m, 7] * g0 + geo[m, 8] * g1 + geo[m, 5] * g2
    e0, e1, e2 = cross(s0, s1, s2, W0, W1, W2)
    add_wrench(part, i, pm * W0, pm * W1, pm * W2, e0, e1, e2)
    return True
