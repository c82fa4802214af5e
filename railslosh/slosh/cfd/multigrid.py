"""Matrix-free geometric multigrid-preconditioned conjugate gradients for the pressure.

The operator is A x = diag x - sum_faces c_f x_nb on cell-centred unknowns (cells with
diag = 0 carry none), assembled by :mod:`.projection`. One symmetric V-cycle
preconditions CG (Tatebe 1993): coarse face coefficients are the sums of the fine ones over
each coarse face divided by the coarsening ratio normal to it (the rediscretised operator),
the Dirichlet diagonal is summed over the children, residuals are summed over
children, prolongation is piecewise constant (its transpose), red-black Gauss-Seidel
smoothing with the post-smoother the adjoint of the pre-smoother, and a fixed symmetric
sweep sequence on the coarsest level -- so the preconditioner is a fixed symmetric positive
definite operator and CG applies. The iteration count does not grow with the grid.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from ...errors import NumericalError
from .kernel import parallel_kernel
from .krylov import cg_direction, cg_update, dot, extrapolate_guess, mask_inactive, max_abs

DD_SCALE = 1.0  # coarse Dirichlet diagonal = DD_SCALE * sum over the children (measured best)

# ------------------------------------------------------------------ matrix-free kernels


@njit(inline="always")
def box_sum(arr, a0, a1, b0, b1, c0, c1):
    """Sum of arr[a0:a1, b0:b1, c0:c1] (the fine entries under one coarse cell or face)."""
    s = 0.0
    for a in range(a0, a1):
        for b in range(b0, b1):
            for c in range(c0, c1):
                s += arr[a, b, c]
    return s


@njit(inline="always")
def neighbour_sum(x, cx, cy, cz, i, j, k, nx, ny, nz):
    """sum over the 6 faces of cell (i, j, k) of c_face * x_neighbour (the off-diagonal part of
    the 7-point operator A x = diag x - sum c x_nb; closed or outer faces contribute 0).
    Indexing is unsigned (no negative-index wraparound test per access)."""
    iu, ju, ku = np.uint64(i), np.uint64(j), np.uint64(k)
    s = 0.0
    if i > 0:
        s += cx[iu, ju, ku] * x[iu - 1, ju, ku]
    if i < nx - 1:
        s += cx[iu + 1, ju, ku] * x[iu + 1, ju, ku]
    if j > 0:
        s += cy[iu, ju, ku] * x[iu, ju - 1, ku]
    if j < ny - 1:
        s += cy[iu, ju + 1, ku] * x[iu, ju + 1, ku]
    if k > 0:
        s += cz[iu, ju, ku] * x[iu, ju, ku - 1]
    if k < nz - 1:
        s += cz[iu, ju, ku + 1] * x[iu, ju, ku + 1]
    return s


@parallel_kernel(cache=True)
def apply_a(x: np.ndarray, cx: np.ndarray, cy: np.ndarray, cz: np.ndarray, diag: np.ndarray, out: np.ndarray) -> None:
    """out = A x = diag x - sum_faces c x_nb."""
    nx, ny, nz = x.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for j in range(ny):
            for k in range(nz):
                iu, ju, ku = np.uint64(i), np.uint64(j), np.uint64(k)
                dg = diag[iu, ju, ku]
                if dg == 0.0:
                    out[iu, ju, ku] = 0.0
                    continue
                s = dg * x[iu, ju, ku]
                s -= neighbour_sum(x, cx, cy, cz, i, j, k, nx, ny, nz)
                out[iu, ju, ku] = s


@parallel_kernel(cache=True)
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
                iu, ju, ku = np.uint64(i), np.uint64(j), np.uint64(k)
                dg = diag[iu, ju, ku]
                if dg == 0.0:
                    r[iu, ju, ku] = 0.0
                    continue
                s = dg * x[iu, ju, ku]
                s -= neighbour_sum(x, cx, cy, cz, i, j, k, nx, ny, nz)
                r[iu, ju, ku] = b[iu, ju, ku] - s


@parallel_kernel(cache=True)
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
                iu, ju, ku = np.uint64(i), np.uint64(j), np.uint64(k)
                dg = diag[iu, ju, ku]
                if dg == 0.0:
                    continue
                s = b[iu, ju, ku]
                s += neighbour_sum(x, cx, cy, cz, i, j, k, nx, ny, nz)
                x[iu, ju, ku] = s / dg


@parallel_kernel(cache=True)
def smooth_first(x: np.ndarray, b: np.ndarray, diag: np.ndarray) -> None:
    """The first red half-sweep from x = 0: x = b / diag where (i + j + k) % 2 == 0, x = 0
    elsewhere (no neighbour is non-zero yet)."""
    nx, ny, nz = x.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for j in range(ny):
            for k in range(nz):
                dg = diag[i, j, k]
                x[i, j, k] = b[i, j, k] / dg if (dg != 0.0 and (i + j + k) % 2 == 0) else 0.0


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
                        s += neighbour_sum(x, cx, cy, cz, i, j, k, nx, ny, nz)
                        x[i, j, k] = s / dg


@parallel_kernel(cache=True)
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
    it (rediscretisation), Dirichlet diagonal summed over the children (x DD_SCALE)."""
    n0, n1, n2 = ddf.shape
    m0, m1, m2 = ddc.shape
    for I_ in prange(m0 + 1):
        I = np.int64(I_)
        for J in range(m1 + 1):
            for K in range(m2 + 1):
                a0, b0, c0 = r0 * I, r1 * J, r2 * K
                a1, b1, c1 = min(a0 + r0, n0), min(b0 + r1, n1), min(c0 + r2, n2)
                if J < m1 and K < m2:
                    cxc[I, J, K] = (box_sum(cxf, a0, a0 + 1, b0, b1, c0, c1) if a0 <= n0 else 0.0) / r0
                if I < m0 and K < m2:
                    cyc[I, J, K] = (box_sum(cyf, a0, a1, b0, b0 + 1, c0, c1) if b0 <= n1 else 0.0) / r1
                if I < m0 and J < m1:
                    czc[I, J, K] = (box_sum(czf, a0, a1, b0, b1, c0, c0 + 1) if c0 <= n2 else 0.0) / r2
                if I < m0 and J < m1 and K < m2:
                    ddc[I, J, K] = DD_SCALE * box_sum(ddf, a0, a1, b0, b1, c0, c1)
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


@parallel_kernel(cache=True)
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


@parallel_kernel(cache=True)
def prolong_add(xf: np.ndarray, xc: np.ndarray, diagf: np.ndarray, r0: int, r1: int, r2: int, omega: float) -> None:
    """xf += omega xc of the parent cell (piecewise-constant prolongation, the transpose of
    :func:`restrict`, with the over-correction omega that compensates its weakness; Braess
    1995), active cells only. Ratios 1 or 2 (the parent index is a shift, not a division)."""
    n0, n1, n2 = xf.shape
    s0, s1, s2 = r0 - 1, r1 - 1, r2 - 1
    for a_ in prange(n0):
        a = np.int64(a_)
        pa = a >> s0
        for b in range(n1):
            pb = b >> s1
            for c in range(n2):
                if diagf[a, b, c] != 0.0:
                    xf[a, b, c] += omega * xc[pa, pb, c >> s2]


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
    """Multigrid hierarchy and PCG solver for a cell-centred 7-point SPD operator; level 0
    is filled by a subclass (:class:`.projection.GhostFluidPoisson`), then
    :meth:`build_coarse`; ``solve`` runs PCG from a warm start (``extrapolate``: the last
    two solutions extrapolated linearly in t, which saves about one iteration in ten)."""

    def __init__(
        self,
        n: tuple[int, int, int],
        h: np.ndarray,
        smooth_sweeps: int = 2,
        coarse_sweeps: int = 20,
        theta_min: float = 1e-3,
        coarsest_cells: int = 64,
        over_correction: float = 1.0,
        extrapolate: bool = True,
        serial_cells: int = 8192,
    ) -> None:
        self.h = np.asarray(h, float)
        self.origin = np.zeros(3)  # lower corner of the grid, for messages
        self.area = np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]])
        self.k = self.area / self.h  # a A_f / h for an open face
        self.theta_min = theta_min
        self.omega = over_correction
        self.nu = smooth_sweeps
        self.nc = coarse_sweeps
        self.extrapolate = extrapolate
        self.levels = [_Level(n)]
        while int(np.prod(self.levels[-1].n)) > coarsest_cells and max(self.levels[-1].n) > 1:
            m = self.levels[-1].n
            ratio = tuple(2 if m[d] > 1 else 1 for d in range(3))
            self.levels[-1].ratio = ratio  # type: ignore[assignment]
            self.levels.append(_Level(tuple((m[d] + ratio[d] - 1) // ratio[d] for d in range(3))))  # type: ignore[arg-type]
        # the levels below serial_cells run on one thread (a parallel launch costs more)
        small = [q for q, L in enumerate(self.levels) if int(np.prod(L.n)) < serial_cells]
        self.serial_from = small[0] if small else len(self.levels)
        self.tx = np.ones((n[0] + 1, n[1], n[2]))
        self.ty = np.ones((n[0], n[1] + 1, n[2]))
        self.tz = np.ones((n[0], n[1], n[2] + 1))
        self.p = np.zeros(n)
        self.q = np.zeros(n)
        self.r = np.zeros(n)
        self.z = np.zeros(n)
        self.x_prev = np.zeros(n)
        self.t_prev = (np.nan, np.nan)  # times of the last two solves
        self.part = np.zeros(max(n[0] + 1, 1))
        self.iterations = 0
        self.dirichlet = 0.0

    def build_coarse(self) -> None:
        """After level 0 (cx, cy, cz, dd, diag) is assembled: the coarse levels."""
        L0 = self.levels[0]
        self.dirichlet = float(L0.dd.sum())
        for lf, lc in zip(self.levels[:-1], self.levels[1:], strict=True):
            coarsen(lf.cx, lf.cy, lf.cz, lf.dd, lc.cx, lc.cy, lc.cz, lc.dd, lc.diag, *lf.ratio)

    def apply(self, x: np.ndarray, out: np.ndarray) -> None:
        """out = A x on level 0."""
        L0 = self.levels[0]
        apply_a(x, L0.cx, L0.cy, L0.cz, L0.diag, out)

    def _vcycle(self, lev: int, b: np.ndarray, x: np.ndarray) -> None:
        if lev == self.serial_from and numba.get_num_threads() > 1:
            before = numba.get_num_threads()
            numba.set_num_threads(1)
            try:
                self._vcycle_level(lev, b, x)
            finally:
                numba.set_num_threads(before)
        else:
            self._vcycle_level(lev, b, x)

    def _vcycle_level(self, lev: int, b: np.ndarray, x: np.ndarray) -> None:
        L = self.levels[lev]
        args = (L.cx, L.cy, L.cz, L.diag)
        if lev == len(self.levels) - 1:
            smooth_symmetric(x, b, *args, self.nc)
            return
        smooth_first(x, b, L.diag)
        smooth(x, b, *args, 1)
        for _ in range(self.nu - 1):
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

    def _guess(self, x: np.ndarray, t: float) -> None:
        """With ``extrapolate``: x (the last solution, at t2) += (t - t2) / (t2 - t1) (x - x(t1))."""
        if not self.extrapolate:
            return
        t1, t2 = self.t_prev
        if not t > t2:  # the first solve, or again at the same time: no history
            np.copyto(self.x_prev, x)
            self.t_prev = (np.nan, t)
            return
        if t2 > t1:
            extrapolate_guess(x, self.x_prev, (t - t2) / (t2 - t1))
        else:
            np.copyto(self.x_prev, x)
        self.t_prev = (t2, t)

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
        self._guess(x, t)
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
        idx = np.unravel_index(int(np.argmax(np.abs(r))), r.shape)
        pos = self.origin + (np.array(idx) + 0.5) * self.h
        raise NumericalError(
            f"pressure solver did not converge (max residual {rmax:.3g} > {tol:.3g} after "
            f"{self.iterations} iterations; worst cell {tuple(int(x) for x in idx)} at "
            f"r = {np.round(pos, 3).tolist()} m)",
            t,
            "reduce run.exchange_step or slosh.cfl; check for a nearly full tank or a cell "
            "cut off from the free surface",
        )
