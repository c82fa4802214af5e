"""Pressure projection: ghost-fluid Poisson problem, multigrid-preconditioned CG.

Chorin's projection (1968) on the MAC grid: the predicted face velocities u* are made
divergence-free in every liquid cell by u = u* - (dt / rho) G p, with p solving

    A p = -(rho / dt) D u*,     A = -D G,

D the FAVOR-weighted divergence (open face fractions times face areas, Hirt & Sicilian
1985) and G the face gradient; both use the same face fractions, so A is symmetric
positive definite and the discrete hydrostatic state is exact. The unknowns are the
liquid cells only (f >= 1/2); the gas is a void at uniform pressure 0. Across a face from a
liquid cell to a gas cell the pressure is extrapolated linearly to the interface, found at
the fraction theta of the spacing from the liquid centre along the PLIC plane (ghost fluid,
Gibou, Fedkiw, Cheng & Kang, J. Comput. Phys. 176, 2002):

    p_ghost = p_i (1 - 1 / theta),   i.e. a diagonal term  a A_f / (h theta)  in A.

This reproduces a linear (hydrostatic) pressure exactly. A closed tank with a free surface
has no null space.

The linear solver (multigrid-preconditioned CG, linear cost) is in :mod:`.multigrid`.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernel import parallel_kernel
from .multigrid import Poisson
from .vof import EPS_F

# ------------------------------------------------------------------ level-0 assembly


@njit(cache=True, inline="always")
def _theta(
    f: np.ndarray,
    nrm: np.ndarray,
    alpha: np.ndarray,
    li: int,
    lj: int,
    lk: int,
    gi: int,
    gj: int,
    gk: int,
    d: int,
    s: float,
    theta_min: float,
) -> float:
    """Fraction of the spacing from the liquid centre (li, lj, lk) to the interface,
    towards the gas cell (gi, gj, gk) along s e_d, from the PLIC plane of the liquid cell
    (or else of the gas cell); linear interpolation of f = 1/2 as the fallback."""
    th = -1.0
    fl = f[li, lj, lk]
    fg = f[gi, gj, gk]
    if EPS_F < fl < 1.0 - EPS_F:
        nd = nrm[d, li, lj, lk] * s
        if nd > 1e-6:
            nc = 0.5 * (nrm[0, li, lj, lk] + nrm[1, li, lj, lk] + nrm[2, li, lj, lk])
            th = (alpha[li, lj, lk] - nc) / nd
    if th < 0.0 and EPS_F < fg < 1.0 - EPS_F:
        nd = nrm[d, gi, gj, gk] * s
        if nd > 1e-6:
            nc = 0.5 * (nrm[0, gi, gj, gk] + nrm[1, gi, gj, gk] + nrm[2, gi, gj, gk])
            th = 1.0 + (alpha[gi, gj, gk] - nc) / nd
    if th < 0.0:
        den = fl - fg
        th = (fl - 0.5) / den if den > 0.0 else 0.5
    return min(max(th, theta_min), 1.0)


@njit(cache=True, inline="always")
def _lower(d: int, a: int, b: int, c: int) -> tuple[int, int, int]:
    """The cell on the lower side (along d) of the d-face (a, b, c); the upper one is (a, b, c)."""
    if d == 0:
        return a - 1, b, c
    if d == 1:
        return a, b - 1, c
    return a, b, c - 1


@njit(cache=True, inline="always")
def _surface_sum(
    cc: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    az: np.ndarray,
    tx: np.ndarray,
    ty: np.ndarray,
    tz: np.ndarray,
    k: np.ndarray,
    pg: np.ndarray,
    unit: bool,
    i: int,
    j: int,
    l: int,
) -> float:
    """sum over the liquid-gas faces of liquid cell (i, j, l) of a k w / theta, w = 1
    (``unit``: the ghost-fluid diagonal) or the gas cell's pg (its right-hand side)."""
    nx, ny, nz = cc.shape
    s = 0.0
    for d in range(3):
        for side in range(2):
            di = (2 * side - 1) if d == 0 else 0
            dj = (2 * side - 1) if d == 1 else 0
            dl = (2 * side - 1) if d == 2 else 0
            gi, gj, gl = i + di, j + dj, l + dl
            if gi < 0 or gj < 0 or gl < 0 or gi >= nx or gj >= ny or gl >= nz or cc[gi, gj, gl]:
                continue
            fi, fj, fl = i + max(di, 0), j + max(dj, 0), l + max(dl, 0)  # the face between them
            if d == 0:
                a, t = ax[fi, fj, fl], tx[fi, fj, fl]
            elif d == 1:
                a, t = ay[fi, fj, fl], ty[fi, fj, fl]
            else:
                a, t = az[fi, fj, fl], tz[fi, fj, fl]
            if a <= 0.0:
                continue
            c = a * k[d]
            if not unit:
                c = c * pg[gi, gj, gl]
            s += c / t
    return s


@njit(cache=True, inline="always")
def face_phases(
    d: int,
    cc: np.ndarray,
    f: np.ndarray,
    nrm: np.ndarray,
    alpha: np.ndarray,
    afrac: np.ndarray,
    a: int,
    b: int,
    c: int,
    nd: int,
    theta_min: float,
) -> tuple[int, float]:
    """What the d-face (a, b, c) joins: (-1, 1) a closed or outer face; (2, 1) two liquid
    cells; (1, theta) a liquid and a gas cell, theta the interface's distance from the liquid
    centre (:func:`_theta`); (0, 1) two gas cells."""
    ia = a if d == 0 else (b if d == 1 else c)
    if ia == 0 or ia == nd or afrac[a, b, c] <= 0.0:
        return -1, 1.0
    i0, j0, k0 = _lower(d, a, b, c)
    lm = cc[i0, j0, k0]
    lp = cc[a, b, c]
    if lm and lp:
        return 2, 1.0
    if lm:
        return 1, _theta(f, nrm, alpha, i0, j0, k0, a, b, c, d, 1.0, theta_min)
    if lp:
        return 1, _theta(f, nrm, alpha, a, b, c, i0, j0, k0, d, -1.0, theta_min)
    return 0, 1.0


@parallel_kernel(cache=True)
def assemble_faces(
    d: int,
    cc: np.ndarray,
    f: np.ndarray,
    nrm: np.ndarray,
    alpha: np.ndarray,
    afrac: np.ndarray,
    kd: float,
    coef: np.ndarray,
    theta: np.ndarray,
    theta_min: float,
) -> None:
    """Face coefficients of A normal to d: coef = a A_f / h between two liquid cells, else
    0; theta (interface distance from the liquid side) on liquid-gas faces, else 1."""
    n0, n1, n2 = coef.shape
    nd = cc.shape[d]
    for a_ in prange(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                kind, th = face_phases(d, cc, f, nrm, alpha, afrac, a, b, c, nd, theta_min)
                coef[a, b, c] = afrac[a, b, c] * kd if kind == 2 else 0.0
                theta[a, b, c] = th


@parallel_kernel(cache=True)
def assemble_cells(
    cc: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    az: np.ndarray,
    tx: np.ndarray,
    ty: np.ndarray,
    tz: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    cz: np.ndarray,
    k: np.ndarray,
    dd: np.ndarray,
    diag: np.ndarray,
) -> None:
    """Dirichlet (ghost-fluid) diagonal dd and total diagonal of A in every liquid cell."""
    nx, ny, nz = cc.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for j in range(ny):
            for l in range(nz):
                if not cc[i, j, l]:
                    dd[i, j, l] = 0.0
                    diag[i, j, l] = 0.0
                    continue
                s = _surface_sum(cc, ax, ay, az, tx, ty, tz, k, dd, True, i, j, l)
                dd[i, j, l] = s
                diag[i, j, l] = (
                    s + cx[i, j, l] + cx[i + 1, j, l] + cy[i, j, l] + cy[i, j + 1, l] + cz[i, j, l] + cz[i, j, l + 1]
                )


@parallel_kernel(cache=True)
def divergence_rhs(
    cc: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    az: np.ndarray,
    area: np.ndarray,
    scale: float,
    b: np.ndarray,
) -> None:
    """b = -scale * D u (integrated FAVOR divergence, m^3/s) in liquid cells, 0 elsewhere."""
    nx, ny, nz = cc.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for j in range(ny):
            for k in range(nz):
                if not cc[i, j, k]:
                    b[i, j, k] = 0.0
                    continue
                dv = (
                    area[0] * (ax[i + 1, j, k] * u[i + 1, j, k] - ax[i, j, k] * u[i, j, k])
                    + area[1] * (ay[i, j + 1, k] * v[i, j + 1, k] - ay[i, j, k] * v[i, j, k])
                    + area[2] * (az[i, j, k + 1] * w[i, j, k + 1] - az[i, j, k] * w[i, j, k])
                )
                b[i, j, k] = -scale * dv


@njit(cache=True)
def dirichlet_rhs(
    cc: np.ndarray,
    pg: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    az: np.ndarray,
    tx: np.ndarray,
    ty: np.ndarray,
    tz: np.ndarray,
    k: np.ndarray,
    b: np.ndarray,
) -> None:
    """b += sum over the liquid-gas faces of a k pg / theta: the interface value pg (the gauge
    pressure of the gas cell's bubble, :mod:`.bubbles`) in the ghost-fluid condition
    p_ghost = p_i + (pg - p_i) / theta."""
    nx, ny, nz = cc.shape
    for i_ in range(nx):
        i = np.int64(i_)
        for j in range(ny):
            for l in range(nz):
                if not cc[i, j, l]:
                    continue
                b[i, j, l] += _surface_sum(cc, ax, ay, az, tx, ty, tz, k, pg, False, i, j, l)


@parallel_kernel(cache=True)
def correct(
    d: int,
    q: np.ndarray,
    qs: np.ndarray,
    mask: np.ndarray,
    p: np.ndarray,
    cc: np.ndarray,
    theta: np.ndarray,
    dt_rho_h: float,
    pg: np.ndarray,
) -> None:
    """q = qs - (dt / rho) G p on the fluid d-faces (ghost-fluid gradient at the surface,
    where the gas side holds its bubble's gauge pressure pg; 0 for the void)."""
    n0, n1, n2 = q.shape
    for a_ in prange(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                if not mask[a, b, c]:
                    continue
                i0, j0, k0 = _lower(d, a, b, c)
                lm = cc[i0, j0, k0]
                lp = cc[a, b, c]
                if lm and lp:
                    gp = p[a, b, c] - p[i0, j0, k0]
                elif lm:
                    gp = (pg[a, b, c] - p[i0, j0, k0]) / theta[a, b, c]
                else:
                    gp = (p[a, b, c] - pg[i0, j0, k0]) / theta[a, b, c]
                q[a, b, c] = qs[a, b, c] - dt_rho_h * gp


class GhostFluidPoisson(Poisson):
    """The pressure problem on the liquid cells: FAVOR face coefficients, ghost-fluid
    Dirichlet diagonal at the free surface (module docstring)."""

    @property
    def thetas(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Interface distances on the liquid-gas faces, per direction."""
        return self.tx, self.ty, self.tz

    def assemble(
        self,
        cc: np.ndarray,
        f: np.ndarray,
        nrm: np.ndarray,
        alpha: np.ndarray,
        fr: tuple[np.ndarray, np.ndarray, np.ndarray],
    ) -> None:
        """Build A on the liquid cells (cc) and its coarse levels."""
        L0 = self.levels[0]
        for d, (c, t) in enumerate(zip((L0.cx, L0.cy, L0.cz), self.thetas, strict=True)):
            assemble_faces(d, cc, f, nrm, alpha, fr[d], float(self.k[d]), c, t, self.theta_min)
        assemble_cells(cc, *fr, *self.thetas, L0.cx, L0.cy, L0.cz, self.k, L0.dd, L0.diag)
        self.build_coarse()
