"""Conservative geometric VOF: PLIC reconstruction and direction-split advection.

* Interface normal: Youngs (1982) 3x3x3 finite-difference gradient of the fraction, in
  index space (cells are unit cubes there; the plane is liquid where ``n . xi <= alpha``,
  ``n`` points out of the liquid).
* Plane constant <-> fraction: the analytical relations of Scardovelli & Zaleski
  (J. Comput. Phys. 164, 2000) for the unit cube; the inverse is a bracketed Newton
  iteration on the same piecewise-cubic volume function.
* Advection: one 1-D geometric sweep per direction (order rotated every step), with the
  dilatation term of Weymouth & Yue (J. Comput. Phys. 229, 2010):

      f <- f - (F_{i+1/2} - F_{i-1/2}) + c_i (C_{i+1/2} - C_{i-1/2})

  with F the geometric fluxes (fractions of a cell), C = u dt / h the face Courant numbers
  and c_i = 1 in the liquid cells of the projection (f^n >= 1/2 with a hysteresis; frozen
  over the three sweeps). With a velocity that is
  discretely divergence-free in the cells with c = 1 the total volume is conserved to
  round-off, and the fraction stays in [0, 1] for sweep Courant numbers below 1/2.

Kernels take arrays and scalars only.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernel import parallel_kernel

EPS_F = 1e-12  # fractions closer than this to 0 or 1 count as empty / full
EPS_N = 1e-7  # normal components below this (after L1 normalisation) count as zero


@njit(cache=True)
def _sz_volume(m1: float, m2: float, m3: float, a: float) -> float:
    """Volume under m . x = a in the unit cube; 0 <= m1 <= m2 <= m3, sum 1, 0 <= a <= 1/2
    (Scardovelli & Zaleski 2000, eq. (21) and its 2-D limit when m1 = 0)."""
    if m1 < EPS_N:
        if m2 < EPS_N:
            return a / m3
        if a < m2:
            return a * a / (2.0 * m2 * m3)
        return (2.0 * a - m2) / (2.0 * m3)
    m12 = m1 + m2
    if a < m1:
        return a * a * a / (6.0 * m1 * m2 * m3)
    if a < m2:
        return a * (a - m1) / (2.0 * m2 * m3) + m1 * m1 / (6.0 * m2 * m3)
    if a < min(m12, m3):
        return (a * a * (3.0 * m12 - a) + m1 * m1 * (m1 - 3.0 * a) + m2 * m2 * (m2 - 3.0 * a)) / (6.0 * m1 * m2 * m3)
    if m3 < m12:
        return (
            a * a * (3.0 - 2.0 * a) + m1 * m1 * (m1 - 3.0 * a) + m2 * m2 * (m2 - 3.0 * a) + m3 * m3 * (m3 - 3.0 * a)
        ) / (6.0 * m1 * m2 * m3)
    return (2.0 * a - m12) / (2.0 * m3)


@njit(cache=True)
def _sz_slope(m1: float, m2: float, m3: float, a: float) -> float:
    """d(volume)/da of :func:`_sz_volume` (the area of the plane inside the cube)."""
    if m1 < EPS_N:
        if m2 < EPS_N:
            return 1.0 / m3
        if a < m2:
            return a / (m2 * m3)
        return 1.0 / m3
    m12 = m1 + m2
    if a < m1:
        return a * a / (2.0 * m1 * m2 * m3)
    if a < m2:
        return (2.0 * a - m1) / (2.0 * m2 * m3)
    if a < min(m12, m3):
        return (2.0 * a * m12 - a * a - m1 * m1 - m2 * m2) / (2.0 * m1 * m2 * m3)
    if m3 < m12:
        return (2.0 * a - 2.0 * a * a - m1 * m1 - m2 * m2 - m3 * m3) / (2.0 * m1 * m2 * m3)
    return 1.0 / m3


@njit(cache=True)
def _sort3(a: float, b: float, c: float) -> tuple[float, float, float]:
    if a > b:
        a, b = b, a
    if b > c:
        b, c = c, b
    if a > b:
        a, b = b, a
    return a, b, c


@njit(cache=True)
def plane_volume(n1: float, n2: float, n3: float, alpha: float) -> float:
    """Fraction of the unit cube [0,1]^3 where n . x <= alpha (any signs of n)."""
    if n1 < 0.0:
        alpha -= n1
        n1 = -n1
    if n2 < 0.0:
        alpha -= n2
        n2 = -n2
    if n3 < 0.0:
        alpha -= n3
        n3 = -n3
    s = n1 + n2 + n3
    if s <= 0.0:
        return 1.0 if alpha >= 0.0 else 0.0
    a = alpha / s
    if a <= 0.0:
        return 0.0
    if a >= 1.0:
        return 1.0
    m1, m2, m3 = _sort3(n1 / s, n2 / s, n3 / s)
    if a > 0.5:
        return 1.0 - _sz_volume(m1, m2, m3, 1.0 - a)
    return _sz_volume(m1, m2, m3, a)


@njit(cache=True)
def plane_alpha(n1: float, n2: float, n3: float, f: float) -> float:
    """The alpha with plane_volume(n, alpha) == f (inverse of :func:`plane_volume`)."""
    shift = 0.0
    if n1 < 0.0:
        shift += n1
        n1 = -n1
    if n2 < 0.0:
        shift += n2
        n2 = -n2
    if n3 < 0.0:
        shift += n3
        n3 = -n3
    s = n1 + n2 + n3
    m1, m2, m3 = _sort3(n1 / s, n2 / s, n3 / s)
    v = min(max(f, 0.0), 1.0)
    flip = v > 0.5
    if flip:
        v = 1.0 - v
    # bracketed Newton on the monotone piecewise cubic V(a), a in [0, 1/2]
    lo, hi = 0.0, 0.5
    a = 0.25
    if m1 >= EPS_N and v < m1 * m1 / (6.0 * m2 * m3):
        a = (6.0 * m1 * m2 * m3 * v) ** (1.0 / 3.0)
    elif m1 < EPS_N and m2 >= EPS_N and v < m2 / (2.0 * m3):
        a = np.sqrt(2.0 * m2 * m3 * v)
    else:
        for _ in range(60):
            r = _sz_volume(m1, m2, m3, a) - v
            if abs(r) < 1e-15:
                break
            if r > 0.0:
                hi = a
            else:
                lo = a
            dv = _sz_slope(m1, m2, m3, a)
            an = a - r / dv if dv > 0.0 else -1.0
            if not (lo < an < hi):
                an = 0.5 * (lo + hi)
            if abs(an - a) < 1e-15:
                a = an
                break
            a = an
    if flip:
        a = 1.0 - a
    return a * s + shift


@njit(cache=True, inline="always")
def _cl(i: int, n: int) -> int:
    return 0 if i < 0 else (n - 1 if i >= n else i)


@njit(cache=True, inline="always")
def _fv(f: np.ndarray, vol: np.ndarray, fc: float, i: int, j: int, k: int, i0: int, j0: int, k0: int) -> float:
    """f at (i, j, k); where that cell is solid, f extrapolated linearly along the
    differencing direction from (i0, j0, k0), the stencil's centre-row cell, and the cell
    beyond it, 2 f_0 - f_2 clipped to [0, 1] (f_0 where the cell beyond is solid; fc where
    the centre-row cell is solid too)."""
    if vol[i, j, k] > 0.0:
        return f[i, j, k]
    if vol[i0, j0, k0] <= 0.0:
        return fc
    i2, j2, k2 = 2 * i0 - i, 2 * j0 - j, 2 * k0 - k
    n0, n1, n2 = f.shape
    if 0 <= i2 < n0 and 0 <= j2 < n1 and 0 <= k2 < n2 and vol[i2, j2, k2] > 0.0:
        return min(max(2.0 * f[i0, j0, k0] - f[i2, j2, k2], 0.0), 1.0)
    return f[i0, j0, k0]


@parallel_kernel(cache=True)
def reconstruct(f: np.ndarray, vol: np.ndarray, nrm: np.ndarray, alpha: np.ndarray) -> None:
    """PLIC in every interface cell: Youngs normal (index space, L1-normalised, pointing
    out of the liquid) into nrm (3, nx, ny, nz) and the plane constant into alpha. A solid
    neighbour (vol = 0) holds the fraction extrapolated from its stencil row (:func:`_fv`),
    so that a flat surface keeps an exactly flat normal in every cut cell, the roof's
    included: with the cell's own fraction there (as before issue #13) a surface near the
    roof tilted, its plane crossed the cell top and its ghost-fluid distances broke the
    discrete hydrostatic state."""
    nx, ny, nz = f.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for j in range(ny):
            for k in range(nz):
                fc = f[i, j, k]
                if fc <= EPS_F or fc >= 1.0 - EPS_F:
                    nrm[0, i, j, k] = 0.0
                    nrm[1, i, j, k] = 0.0
                    nrm[2, i, j, k] = 0.0
                    alpha[i, j, k] = 0.0
                    continue
                gx = 0.0
                gy = 0.0
                gz = 0.0
                ip, im, jp, jm, kp, km = (
                    _cl(i + 1, nx),
                    _cl(i - 1, nx),
                    _cl(j + 1, ny),
                    _cl(j - 1, ny),
                    _cl(k + 1, nz),
                    _cl(k - 1, nz),
                )
                for a in range(-1, 2):
                    wa = 2.0 if a == 0 else 1.0
                    for b in range(-1, 2):
                        wb = 2.0 if b == 0 else 1.0
                        w = wa * wb
                        ja, jb, ia, kb = _cl(j + a, ny), _cl(j + b, ny), _cl(i + a, nx), _cl(k + b, nz)
                        gx += w * (_fv(f, vol, fc, ip, ja, kb, i, ja, kb) - _fv(f, vol, fc, im, ja, kb, i, ja, kb))
                        gy += w * (_fv(f, vol, fc, ia, jp, kb, ia, j, kb) - _fv(f, vol, fc, ia, jm, kb, ia, j, kb))
                        gz += w * (_fv(f, vol, fc, ia, jb, kp, ia, jb, k) - _fv(f, vol, fc, ia, jb, km, ia, jb, k))
                s = abs(gx) + abs(gy) + abs(gz)
                if s <= 0.0:
                    gz = -1.0
                    s = 1.0
                n1 = -gx / s
                n2 = -gy / s
                n3 = -gz / s
                if abs(n1) < EPS_N:
                    n1 = 0.0
                if abs(n2) < EPS_N:
                    n2 = 0.0
                if abs(n3) < EPS_N:
                    n3 = 0.0
                nrm[0, i, j, k] = n1
                nrm[1, i, j, k] = n2
                nrm[2, i, j, k] = n3
                alpha[i, j, k] = plane_alpha(n1, n2, n3, fc)


@parallel_kernel(cache=True)
def sweep_fluxes(
    d: int,
    f: np.ndarray,
    vol: np.ndarray,
    nrm: np.ndarray,
    alpha: np.ndarray,
    vel: np.ndarray,
    afrac: np.ndarray,
    dt_h: float,
    flux: np.ndarray,
) -> None:
    """Geometric flux (liquid volume in cell volumes, signed along +d) through every face
    normal to d: the liquid of the upwind cell inside the slab swept in dt, times the open
    face fraction (FAVOR), never more than the donor holds. vel, afrac, flux have the face
    shape of direction d."""
    n0, n1, n2 = flux.shape
    nx, ny, nz = f.shape
    for a_ in prange(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                cfl = vel[a, b, c] * dt_h
                af = afrac[a, b, c]
                if cfl == 0.0 or af <= 0.0:
                    flux[a, b, c] = 0.0
                    continue
                # donor cell
                i, j, k = a, b, c
                if cfl > 0.0:
                    if d == 0:
                        i -= 1
                    elif d == 1:
                        j -= 1
                    else:
                        k -= 1
                if i < 0 or j < 0 or k < 0 or i >= nx or j >= ny or k >= nz:
                    flux[a, b, c] = 0.0
                    continue
                fd = f[i, j, k]
                if fd <= EPS_F:
                    flux[a, b, c] = 0.0
                    continue
                ac = min(abs(cfl), 1.0)
                if fd >= 1.0 - EPS_F:
                    v = ac
                else:
                    m0 = nrm[0, i, j, k]
                    m1 = nrm[1, i, j, k]
                    m2 = nrm[2, i, j, k]
                    al = alpha[i, j, k]
                    md = m0 if d == 0 else (m1 if d == 1 else m2)
                    if cfl > 0.0:
                        al = al - md * (1.0 - ac)
                    if d == 0:
                        m0 = m0 * ac
                    elif d == 1:
                        m1 = m1 * ac
                    else:
                        m2 = m2 * ac
                    v = plane_volume(m0, m1, m2, al) * ac
                v = min(v * af, max(fd, 0.0) * vol[i, j, k])
                flux[a, b, c] = v if cfl > 0.0 else -v


@parallel_kernel(cache=True)
def sweep_update(
    d: int,
    f: np.ndarray,
    flux: np.ndarray,
    vel: np.ndarray,
    afrac: np.ndarray,
    vol: np.ndarray,
    cc: np.ndarray,
    dt_h: float,
) -> None:
    """f <- f - dF + c_i dC (Weymouth & Yue 2010, eq. 10), FAVOR-weighted by 1/vol."""
    nx, ny, nz = f.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for j in range(ny):
            for k in range(nz):
                if vol[i, j, k] <= 0.0:
                    continue
                if d == 0:
                    fp, fm = flux[i + 1, j, k], flux[i, j, k]
                    cp = vel[i + 1, j, k] * afrac[i + 1, j, k]
                    cm = vel[i, j, k] * afrac[i, j, k]
                elif d == 1:
                    fp, fm = flux[i, j + 1, k], flux[i, j, k]
                    cp = vel[i, j + 1, k] * afrac[i, j + 1, k]
                    cm = vel[i, j, k] * afrac[i, j, k]
                else:
                    fp, fm = flux[i, j, k + 1], flux[i, j, k]
                    cp = vel[i, j, k + 1] * afrac[i, j, k + 1]
                    cm = vel[i, j, k] * afrac[i, j, k]
                df = -(fp - fm)
                if cc[i, j, k]:
                    df += (cp - cm) * dt_h
                f[i, j, k] += df / vol[i, j, k]


@parallel_kernel(cache=True)
def liquid_mask(f: np.ndarray, vol: np.ndarray, cc: np.ndarray, cnt: np.ndarray, hysteresis: float) -> int:
    """Update cc, the cells that are liquid in the pressure solve: a gas cell becomes liquid
    at f >= 1/2, a liquid cell turns gas below 1/2 - hysteresis (a surface lying on the cell
    centres would otherwise flip cells every step, which feeds a ghost-fluid instability).
    Returns the number of liquid cells. ``cnt`` (nx,) is scratch."""
    nx, ny, nz = f.shape
    lo = 0.5 - hysteresis
    for i_ in prange(nx):
        i = np.int64(i_)
        s = 0
        for j in range(ny):
            for k in range(nz):
                fc = f[i, j, k]
                if vol[i, j, k] > 0.0 and (fc >= 0.5 or (cc[i, j, k] and fc >= lo)):
                    cc[i, j, k] = 1
                    s += 1
                else:
                    cc[i, j, k] = 0
        cnt[i] = s
    return int(cnt[:nx].sum())


@njit(cache=True)
def fill_below_plane(f: np.ndarray, lo: np.ndarray, h: np.ndarray, g: np.ndarray, level: float) -> None:
    """f = fraction of each cell where g . r >= level (the liquid under unit gravity g at
    the given level; the tank API's convention), exact for the plane."""
    nx, ny, nz = f.shape
    for i_ in range(nx):
        i = np.int64(i_)
        for j in range(ny):
            for k in range(nz):
                # -g . (corner + h xi) <= -level
                c = -(g[0] * (lo[0] + i * h[0]) + g[1] * (lo[1] + j * h[1]) + g[2] * (lo[2] + k * h[2]))
                f[i, j, k] = plane_volume(-g[0] * h[0], -g[1] * h[1], -g[2] * h[2], -level - c)


def fill_to_volume(
    f: np.ndarray, vol: np.ndarray, lo: np.ndarray, h: np.ndarray, gh: np.ndarray, vc: float, volume: float
) -> float:
    """f: the liquid below the plane normal to the unit vector gh that holds ``volume`` (m^3
    on this grid; vc the cell volume), exact fractions on box cells (:func:`fill_below_plane`)
    times the open ones; the level g_hat . r of the plane by bisection to round-off, returned."""
    n = np.array(f.shape)
    corners = np.array([[lo[d] + c[d] * n[d] * h[d] for d in range(3)] for c in np.ndindex(2, 2, 2)])
    lo_l, hi_l = float((corners @ gh).min()), float((corners @ gh).max())
    for _ in range(200):
        mid = 0.5 * (lo_l + hi_l)
        fill_below_plane(f, lo, h, gh, mid)
        f *= vol > 0
        if float((f * vol).sum()) * vc > volume:
            lo_l = mid
        else:
            hi_l = mid
        if hi_l - lo_l < 1e-15 * max(1.0, abs(mid)):
            break
    level = 0.5 * (lo_l + hi_l)
    fill_below_plane(f, lo, h, gh, level)
    f *= vol > 0
    return level
