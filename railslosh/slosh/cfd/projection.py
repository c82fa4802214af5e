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

Solver: conjugate gradients preconditioned by one symmetric geometric multigrid V-cycle
(matrix-free, cell-centred; coarse face coefficients are the sums of the fine face
coefficients over the coarse face divided by the coarsening ratio -- the rediscretised
operator -- residuals summed over children, piecewise-constant prolongation, red-black
Gauss-Seidel smoothing, the post-smoother the adjoint of the pre-smoother). The iteration
count does not grow with the grid, so the cost is linear in the number of cells.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ...errors import NumericalError
from .vof import EPS_F

# ------------------------------------------------------------------ level-0 assembly


@njit(cache=True)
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


@njit(cache=True)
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
    for a_ in range(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                coef[a, b, c] = 0.0
                theta[a, b, c] = 1.0
                ia = a if d == 0 else (b if d == 1 else c)
                if ia == 0 or ia == nd or afrac[a, b, c] <= 0.0:
                    continue
                i0, j0, k0 = a, b, c
                if d == 0:
                    i0 -= 1
                elif d == 1:
                    j0 -= 1
                else:
                    k0 -= 1
                lm = cc[i0, j0, k0]
                lp = cc[a, b, c]
                if lm and lp:
                    coef[a, b, c] = afrac[a, b, c] * kd
                elif lm:
                    theta[a, b, c] = _theta(f, nrm, alpha, i0, j0, k0, a, b, c, d, 1.0, theta_min)
                elif lp:
                    theta[a, b, c] = _theta(f, nrm, alpha, a, b, c, i0, j0, k0, d, -1.0, theta_min)


@njit(cache=True)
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
    for i_ in range(nx):
        i = np.int64(i_)
        for j in range(ny):
            for l in range(nz):
                if not cc[i, j, l]:
                    dd[i, j, l] = 0.0
                    diag[i, j, l] = 0.0
                    continue
                s = 0.0
                if i > 0 and not cc[i - 1, j, l] and ax[i, j, l] > 0.0:
                    s += ax[i, j, l] * k[0] / tx[i, j, l]
                if i < nx - 1 and not cc[i + 1, j, l] and ax[i + 1, j, l] > 0.0:
                    s += ax[i + 1, j, l] * k[0] / tx[i + 1, j, l]
                if j > 0 and not cc[i, j - 1, l] and ay[i, j, l] > 0.0:
                    s += ay[i, j, l] * k[1] / ty[i, j, l]
                if j < ny - 1 and not cc[i, j + 1, l] and ay[i, j + 1, l] > 0.0:
                    s += ay[i, j + 1, l] * k[1] / ty[i, j + 1, l]
                if l > 0 and not cc[i, j, l - 1] and az[i, j, l] > 0.0:
                    s += az[i, j, l] * k[2] / tz[i, j, l]
                if l < nz - 1 and not cc[i, j, l + 1] and az[i, j, l + 1] > 0.0:
                    s += az[i, j, l + 1] * k[2] / tz[i, j, l + 1]
                dd[i, j, l] = s
                diag[i, j, l] = (
                    s + cx[i, j, l] + cx[i + 1, j, l] + cy[i, j, l] + cy[i, j + 1, l] + cz[i, j, l] + cz[i, j, l + 1]
                )


@njit(cache=True)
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
    for i_ in range(nx):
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
def correct(
    d: int,
    q: np.ndarray,
    qs: np.ndarray,
    mask: np.ndarray,
    p: np.ndarray,
    cc: np.ndarray,
    theta: np.ndarray,
    dt_rho_h: float,
) -> None:
    """q = qs - (dt / rho) G p on the fluid d-faces (ghost-fluid gradient at the surface)."""
    n0, n1, n2 = q.shape
    for a_ in range(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                if not mask[a, b, c]:
                    continue
                i0, j0, k0 = a, b, c
                if d == 0:
                    i0 -= 1
                elif d == 1:
                    j0 -= 1
                else:
                    k0 -= 1
                lm = cc[i0, j0, k0]
                lp = cc[a, b, c]
                if lm and lp:
                    gp = p[a, b, c] - p[i0, j0, k0]
                elif lm:
                    gp = -p[i0, j0, k0] / theta[a, b, c]
                else:
                    gp = p[a, b, c] / theta[a, b, c]
                q[a, b, c] = qs[a, b, c] - dt_rho_h * gp


# ------------------------------------------------------------------ matrix-free kernels


@njit(parallel=True, cache=True)
def apply_a(x: np.ndarray, cx: np.ndarray, cy: np.ndarray, cz: np.ndarray, diag: np.ndarray, out: np.ndarray) -> None:
    """out = A x = diag x - sum_faces c x_nb."""
    nx, ny, nz = x.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for j in range(ny):
            for k in range(nz):
                dg = diag[i, j, k]
                if dg == 0.0:
                    out[i, j, k] = 0.0
                    continue
                s = dg * x[i, j, k]
                if i > 0:
                    s -= cx[i, j, k] * x[i - 1, j, k]
                if i < nx - 1:
                    s -= cx[i + 1, j, k] * x[i + 1, j, k]
                if j > 0:
                    s -= cy[i, j, k] * x[i, j - 1, k]
                if j < ny - 1:
                    s -= cy[i, j + 1, k] * x[i, j + 1, k]
                if k > 0:
                    s -= cz[i, j, k] * x[i, j, k - 1]
                if k < nz - 1:
                    s -= cz[i, j, k + 1] * x[i, j, k + 1]
                out[i, j, k] = s


@njit(parallel=True, cache=True)
def residual(
    x: np.ndarray,
    b: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    cz: np.ndarray,
    diag: np.ndarray,
    r: np.ndarray,
) -> None:
    """r = b - A x."""
    nx, ny, nz = x.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for j in range(ny):
            for k in range(nz):
                dg = diag[i, j, k]
                if dg == 0.0:
                    r[i, j, k] = 0.0
                    continue
                s = dg * x[i, j, k]
                if i > 0:
                    s -= cx[i, j, k] * x[i - 1, j, k]
                if i < nx - 1:
                    s -= cx[i + 1, j, k] * x[i + 1, j, k]
                if j > 0:
                    s -= cy[i, j, k] * x[i, j - 1, k]
                if j < ny - 1:
                    s -= cy[i, j + 1, k] * x[i, j + 1, k]
                if k > 0:
                    s -= cz[i, j, k] * x[i, j, k - 1]
                if k < nz - 1:
                    s -= cz[i, j, k + 1] * x[i, j, k + 1]
                r[i, j, k] = b[i, j, k] - s


@njit(parallel=True, cache=True)
def smooth(
    x: np.ndarray,
    b: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    cz: np.ndarray,
    diag: np.ndarray,
    color: int,
) -> None:
    """One Gauss-Seidel half-sweep over the cells with (i + j + k) % 2 == color."""
    nx, ny, nz = x.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for j in range(ny):
            k0 = (color + i + j) % 2
            for k in range(k0, nz, 2):
                dg = diag[i, j, k]
                if dg == 0.0:
                    continue
                s = b[i, j, k]
                if i > 0:
                    s += cx[i, j, k] * x[i - 1, j, k]
                if i < nx - 1:
                    s += cx[i + 1, j, k] * x[i + 1, j, k]
                if j > 0:
                    s += cy[i, j, k] * x[i, j - 1, k]
                if j < ny - 1:
                    s += cy[i, j + 1, k] * x[i, j + 1, k]
                if k > 0:
                    s += cz[i, j, k] * x[i, j, k - 1]
                if k < nz - 1:
                    s += cz[i, j, k + 1] * x[i, j, k + 1]
                x[i, j, k] = s / dg


@njit(cache=True)
def smooth_symmetric(
    x: np.ndarray,
    b: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    cz: np.ndarray,
    diag: np.ndarray,
    sweeps: int,
) -> None:
    """x = 0, then ``sweeps`` red-black and ``sweeps`` black-red Gauss-Seidel sweeps in one
    serial call (the coarsest level: a symmetric, fixed linear approximate solve)."""
    x[:] = 0.0
    nx, ny, nz = x.shape
    for it in range(2 * sweeps):
        for half in range(2):
            color = half if it < sweeps else 1 - half
            for i in range(nx):
                for j in range(ny):
                    for k in range((color + i + j) % 2, nz, 2):
                        dg = diag[i, j, k]
                        if dg == 0.0:
                            continue
                        s = b[i, j, k]
                        if i > 0:
                            s += cx[i, j, k] * x[i - 1, j, k]
                        if i < nx - 1:
                            s += cx[i + 1, j, k] * x[i + 1, j, k]
                        if j > 0:
                            s += cy[i, j, k] * x[i, j - 1, k]
                        if j < ny - 1:
                            s += cy[i, j + 1, k] * x[i, j + 1, k]
                        if k > 0:
                            s += cz[i, j, k] * x[i, j, k - 1]
                        if k < nz - 1:
                            s += cz[i, j, k + 1] * x[i, j, k + 1]
                        x[i, j, k] = s / dg


@njit(parallel=True, cache=True)
def coarsen(
    cxf: np.ndarray,
    cyf: np.ndarray,
    czf: np.ndarray,
    ddf: np.ndarray,
    cxc: np.ndarray,
    cyc: np.ndarray,
    czc: np.ndarray,
    ddc: np.ndarray,
    diagc: np.ndarray,
    r0: int,
    r1: int,
    r2: int,
) -> None:
    """Coarse operator: face coefficients summed over each coarse face / ratio normal to
    it (rediscretisation), Dirichlet diagonal summed over the children / 2."""
    n0, n1, n2 = ddf.shape
    m0, m1, m2 = ddc.shape
    for I_ in prange(m0 + 1):
        I = np.int64(I_)
        for J in range(m1 + 1):
            for K in range(m2 + 1):
                if J < m1 and K < m2:
                    s = 0.0
                    a = r0 * I
                    if a <= n0:
                        for b in range(r1 * J, min(r1 * J + r1, n1)):
                            for c in range(r2 * K, min(r2 * K + r2, n2)):
                                s += cxf[a, b, c]
                    cxc[I, J, K] = s / r0
                if I < m0 and K < m2:
                    s = 0.0
                    b = r1 * J
                    if b <= n1:
                        for a in range(r0 * I, min(r0 * I + r0, n0)):
                            for c in range(r2 * K, min(r2 * K + r2, n2)):
                                s += cyf[a, b, c]
                    cyc[I, J, K] = s / r1
                if I < m0 and J < m1:
                    s = 0.0
                    c = r2 * K
                    if c <= n2:
                        for a in range(r0 * I, min(r0 * I + r0, n0)):
                            for b in range(r1 * J, min(r1 * J + r1, n1)):
                                s += czf[a, b, c]
                    czc[I, J, K] = s / r2
                if I < m0 and J < m1 and K < m2:
                    s = 0.0
                    for a in range(r0 * I, min(r0 * I + r0, n0)):
                        for b in range(r1 * J, min(r1 * J + r1, n1)):
                            for c in range(r2 * K, min(r2 * K + r2, n2)):
                                s += ddf[a, b, c]
                    ddc[I, J, K] = 0.5 * s
    for I_ in prange(m0):
        I = np.int64(I_)
        for J in range(m1):
            for K in range(m2):
                diagc[I, J, K] = (
                    ddc[I, J, K]
                    + cxc[I, J, K]
                    + cxc[I + 1, J, K]
                    + cyc[I, J, K]
                    + cyc[I, J + 1, K]
                    + czc[I, J, K]
                    + czc[I, J, K + 1]
                )


@njit(parallel=True, cache=True)
def restrict(rf: np.ndarray, bc: np.ndarray, r0: int, r1: int, r2: int) -> None:
    """bc = sum of the fine residuals over the children of each coarse cell."""
    n0, n1, n2 = rf.shape
    m0, m1, m2 = bc.shape
    for I_ in prange(m0):
        I = np.int64(I_)
        for J in range(m1):
            for K in range(m2):
                s = 0.0
                for a in range(r0 * I, min(r0 * I + r0, n0)):
                    for b in range(r1 * J, min(r1 * J + r1, n1)):
                        for c in range(r2 * K, min(r2 * K + r2, n2)):
                            s += rf[a, b, c]
                bc[I, J, K] = s


@njit(parallel=True, cache=True)
def prolong_add(xf: np.ndarray, xc: np.ndarray, diagf: np.ndarray, r0: int, r1: int, r2: int, omega: float) -> None:
    """xf += omega xc of the parent cell (piecewise-constant prolongation, the transpose of
    :func:`restrict`, with the over-correction omega that compensates its weakness; Braess
    1995), active cells only."""
    n0, n1, n2 = xf.shape
    for a_ in prange(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                if diagf[a, b, c] != 0.0:
                    xf[a, b, c] += omega * xc[a // r0, b // r1, c // r2]


@njit(parallel=True, cache=True)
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


@njit(parallel=True, cache=True)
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


@njit(parallel=True, cache=True)
def cg_direction(p: np.ndarray, z: np.ndarray, beta: float) -> None:
    """p = z + beta p."""
    n0, n1, n2 = p.shape
    for i_ in prange(n0):
        i = np.int64(i_)
        for j in range(n1):
            for k in range(n2):
                p[i, j, k] = z[i, j, k] + beta * p[i, j, k]


@njit(parallel=True, cache=True)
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


# ------------------------------------------------------------------ the solver object


class _Level:
    """Arrays of one multigrid level."""

    def __init__(self, n: tuple[int, int, int]) -> None:
        self.n = n
        self.cx = np.zeros((n[0] + 1, n[1], n[2]))
        self.cy = np.zeros((n[0], n[1] + 1, n[2]))
        self.cz = np.zeros((n[0], n[1], n[2] + 1))
        self.dd = np.zeros(n)
        self.diag = np.zeros(n)
        self.x = np.zeros(n)
        self.b = np.zeros(n)
        self.r = np.zeros(n)
        self.ratio = (1, 1, 1)


class Poisson:
    """The ghost-fluid pressure Poisson problem on the liquid cells and its MG-PCG solver.

    ``assemble`` builds level 0 from the liquid mask and the PLIC planes and the coarse
    levels from it; ``solve`` runs PCG from a warm start.
    """

    def __init__(
        self,
        n: tuple[int, int, int],
        h: np.ndarray,
        smooth_sweeps: int = 2,
        coarse_sweeps: int = 20,
        theta_min: float = 1e-3,
        coarsest_cells: int = 64,
        over_correction: float = 1.0,
    ) -> None:
        self.h = np.asarray(h, float)
        self.area = np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]])
        self.k = self.area / self.h  # a A_f / h for an open face
        self.theta_min = theta_min
        self.omega = over_correction
        self.nu = smooth_sweeps
        self.nc = coarse_sweeps
        self.levels = [_Level(n)]
        while int(np.prod(self.levels[-1].n)) > coarsest_cells and max(self.levels[-1].n) > 1:
            m = self.levels[-1].n
            ratio = tuple(2 if m[d] > 1 else 1 for d in range(3))
            self.levels[-1].ratio = ratio  # type: ignore[assignment]
            self.levels.append(_Level(tuple((m[d] + ratio[d] - 1) // ratio[d] for d in range(3))))  # type: ignore[arg-type]
        self.tx = np.ones((n[0] + 1, n[1], n[2]))
        self.ty = np.ones((n[0], n[1] + 1, n[2]))
        self.tz = np.ones((n[0], n[1], n[2] + 1))
        self.p = np.zeros(n)
        self.q = np.zeros(n)
        self.z = np.zeros(n)
        self.r = np.zeros(n)
        self.part = np.zeros(max(n[0] + 1, 1))
        self.iterations = 0
        self.dirichlet = 0.0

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
        self.dirichlet = float(L0.dd.sum())
        for lf, lc in zip(self.levels[:-1], self.levels[1:], strict=True):
            coarsen(lf.cx, lf.cy, lf.cz, lf.dd, lc.cx, lc.cy, lc.cz, lc.dd, lc.diag, *lf.ratio)

    def apply(self, x: np.ndarray, out: np.ndarray) -> None:
        """out = A x on level 0."""
        L0 = self.levels[0]
        apply_a(x, L0.cx, L0.cy, L0.cz, L0.diag, out)

    def _vcycle(self, lev: int, b: np.ndarray, x: np.ndarray) -> None:
        L = self.levels[lev]
        args = (L.cx, L.cy, L.cz, L.diag)
        if lev == len(self.levels) - 1:
            smooth_symmetric(x, b, *args, self.nc)
            return
        x[:] = 0.0
        for _ in range(self.nu):
            smooth(x, b, *args, 0)
            smooth(x, b, *args, 1)
        residual(x, b, *args, L.r)
        C = self.levels[lev + 1]
        restrict(L.r, C.b, *L.ratio)
        self._vcycle(lev + 1, C.b, C.x)
        prolong_add(x, C.x, L.diag, *L.ratio, self.omega)
        for _ in range(self.nu):
            smooth(x, b, *args, 1)
            smooth(x, b, *args, 0)

    def precondition(self, r: np.ndarray, z: np.ndarray) -> None:
        """z = M^-1 r (one symmetric V-cycle)."""
        self._vcycle(0, r, z)

    def solve(self, b: np.ndarray, x: np.ndarray, tol: float, maxit: int, t: float) -> int:
        """PCG for A x = b from the initial guess x until max |b - A x| <= tol. Raises
        NumericalError when ``maxit`` iterations do not reach ``tol``."""
        L0 = self.levels[0]
        if self.dirichlet <= 0.0 and L0.diag.any():
            raise NumericalError(
                "pressure problem without a free surface (every cell at least half liquid)",
                t,
                "lower liquid.fill or refine the grid (slosh.cells) so that the top cells hold gas",
            )
        mask_inactive(x, L0.diag)
        r, z, p, q, part = self.r, self.z, self.p, self.q, self.part
        residual(x, b, L0.cx, L0.cy, L0.cz, L0.diag, r)
        rmax = max_abs(r, part)
        self.iterations = 0
        if not np.isfinite(rmax):
            raise NumericalError("non-finite pressure right-hand side", t, "reduce slosh.cfl or the exchange step")
        if rmax <= tol:
            return 0
        self.precondition(r, z)
        p[:] = z
        rz = dot(r, z, part)
        for it in range(1, maxit + 1):
            self.apply(p, q)
            pq = dot(p, q, part)
            if not pq > 0.0:
                break
            a = rz / pq
            rmax = cg_update(x, r, p, q, a, part)
            self.iterations = it
            if rmax <= tol:
                return it
            self.precondition(r, z)
            rz_new = dot(r, z, part)
            cg_direction(p, z, rz_new / rz)
            rz = rz_new
        raise NumericalError(
            f"pressure solver did not converge (max residual {rmax:.3g} > {tol:.3g} after "
            f"{self.iterations} iterations)",
            t,
            "reduce the exchange step or slosh.cfl; check for a nearly full tank",
        )
