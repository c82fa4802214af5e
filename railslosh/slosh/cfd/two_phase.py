"""Two-phase pressure projection (``gas = "air"``): the gas solved with its own density.

The liquid and the gas are one incompressible fluid of density rho_l in the liquid cells of
the pressure solve (the mask c, f >= 1/2) and rho_g in the others. Every open cell is an
unknown, and every open interior face a fluid face. With the liquid density as the scale,

    A p = -(rho_l / dt) D u*,     A = -D beta G,     u = u* - (dt / rho_l) beta G p,

beta = rho_l / rho_face: 1 between two liquid cells, rho_l / rho_g between two gas cells, and
on a face the interface crosses at the fraction theta of the spacing from the liquid centre
(theta from the PLIC plane, as the void's ghost fluid: :func:`.projection._theta`)

    rho_face = theta rho_l + (1 - theta) rho_g.

That is the ghost-fluid discretisation of a jump in 1/rho with p and (1/rho) dp/dn
continuous across the interface (Liu, Fedkiw & Kang, J. Comput. Phys. 160, 2000; Kang,
Fedkiw & Liu, J. Sci. Comput. 15, 2000): it makes each phase's hydrostatic pressure (slope
rho_l g, rho_g g, kinked at the interface) the exact discrete solution at rest, because the
jump of that pressure from centre to centre across the interface is g h (theta rho_l +
(1 - theta) rho_g). A is symmetric positive semi-definite on the closed tank (its null
space the constants, D u* summing to zero over the tank); one pinned cell (``pin``: a
Dirichlet diagonal equal to its face coefficients' sum, value 0) removes it and makes the
pressure gauge against that cell, chosen once as the highest open cell nearest the tank's
middle (in the gas of any tank that is not full). The multigrid of :mod:`.multigrid`
preconditions the CG as for the void; its coarse faces sum the fine coefficients, jumps
included.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .multigrid import Poisson
from .projection import _lower, _theta, assemble_cells
from .vof import EPS_F


@njit(cache=True, parallel=True)
def assemble_two_phase_faces(
    d: int,
    cc: np.ndarray,
    f: np.ndarray,
    nrm: np.ndarray,
    alpha: np.ndarray,
    afrac: np.ndarray,
    kd: float,
    ratio: float,
    coef: np.ndarray,
    beta: np.ndarray,
    theta_min: float,
) -> None:
    """Face coefficients coef = a A_f beta / h of A normal to d, and beta = rho_l / rho_face
    (module docstring; ``ratio`` = rho_g / rho_l); 0 on closed and outer faces."""
    n0, n1, n2 = coef.shape
    nd = cc.shape[d]
    for a_ in prange(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                coef[a, b, c] = 0.0
                beta[a, b, c] = 1.0
                ia = a if d == 0 else (b if d == 1 else c)
                if ia == 0 or ia == nd or afrac[a, b, c] <= 0.0:
                    continue
                i0, j0, k0 = _lower(d, a, b, c)
                lm = cc[i0, j0, k0]
                lp = cc[a, b, c]
                if lm and lp:
                    bf = 1.0
                elif lm:
                    th = _theta(f, nrm, alpha, i0, j0, k0, a, b, c, d, 1.0, theta_min)
                    bf = 1.0 / (th + (1.0 - th) * ratio)
                elif lp:
                    th = _theta(f, nrm, alpha, a, b, c, i0, j0, k0, d, -1.0, theta_min)
                    bf = 1.0 / (th + (1.0 - th) * ratio)
                else:
                    bf = 1.0 / ratio
                beta[a, b, c] = bf
                coef[a, b, c] = afrac[a, b, c] * kd * bf


@njit(cache=True, parallel=True)
def correct_two_phase(
    d: int,
    q: np.ndarray,
    qs: np.ndarray,
    mask: np.ndarray,
    p: np.ndarray,
    beta: np.ndarray,
    dt_rho_h: float,
) -> None:
    """q = qs - (dt / rho_l) beta G p on the fluid d-faces (``dt_rho_h`` = dt / (rho_l h_d))."""
    n0, n1, n2 = q.shape
    for a_ in prange(n0):
        a = np.int64(a_)
        for b in range(n1):
            for c in range(n2):
                if not mask[a, b, c]:
                    continue
                i0, j0, k0 = _lower(d, a, b, c)
                q[a, b, c] = qs[a, b, c] - dt_rho_h * beta[a, b, c] * (p[a, b, c] - p[i0, j0, k0])


@njit(cache=True, parallel=True)
def masked_sum(x: np.ndarray, cc: np.ndarray, part: np.ndarray) -> float:
    """sum of x over the cells with cc = 1 (part: scratch of length >= nx)."""
    nx, ny, nz = x.shape
    for i in prange(nx):
        s = 0.0
        for j in range(ny):
            for k in range(nz):
                if cc[i, j, k]:
                    s += x[i, j, k]
        part[i] = s
    return part[:nx].sum()


@njit(cache=True, parallel=True)
def wall_floor(
    start: np.ndarray,
    jk: np.ndarray,
    cc: np.ndarray,
    f: np.ndarray,
    p: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    az: np.ndarray,
    rho_f: float,
    hn: float,
    hmax: float,
    floor: np.ndarray,
) -> None:
    """The floor of each wall cell's pressure (:func:`.loads.wall_loads`: max(p(r), floor) on
    its walls): a gas cell's own pressure (the gas on its walls, the liquid above it where the
    extrapolated liquid pressure exceeds it); a liquid cell's lowest gas neighbour through an
    open face (the pressure at its free surface); a liquid cell without one that holds gas
    (f < 1: a gas film thinner than half a cell, under a roof) the pressure at its surface,
    (f - 1/2) hn above its centre, p - rho_f (f - 1/2) hn (``rho_f``: rho_l times the largest
    body force; ``hn`` = sum_d |g_d| h_d / |g|, the cell's extent along g_eff); a full liquid
    cell without one its own pressure less 3 rho_f hmax (the largest spacing), so that its
    linear pressure is integrated unclipped. Never exactly 0 (0
    means no floor)."""
    nx, ny, nz = cc.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        for m in range(start[i], start[i + 1]):
            j = jk[m, 0]
            k = jk[m, 1]
            if not cc[i, j, k]:
                v = p[i, j, k]
            else:
                v = np.inf
                if i > 0 and ax[i, j, k] > 0.0 and not cc[i - 1, j, k]:
                    v = min(v, p[i - 1, j, k])
                if i < nx - 1 and ax[i + 1, j, k] > 0.0 and not cc[i + 1, j, k]:
                    v = min(v, p[i + 1, j, k])
                if j > 0 and ay[i, j, k] > 0.0 and not cc[i, j - 1, k]:
                    v = min(v, p[i, j - 1, k])
                if j < ny - 1 and ay[i, j + 1, k] > 0.0 and not cc[i, j + 1, k]:
                    v = min(v, p[i, j + 1, k])
                if k > 0 and az[i, j, k] > 0.0 and not cc[i, j, k - 1]:
                    v = min(v, p[i, j, k - 1])
                if k < nz - 1 and az[i, j, k + 1] > 0.0 and not cc[i, j, k + 1]:
                    v = min(v, p[i, j, k + 1])
                if v == np.inf:
                    fc = f[i, j, k]
                    v = p[i, j, k] - rho_f * ((fc - 0.5) * hn if fc < 1.0 - EPS_F else 3.0 * hmax)
            floor[m] = v if v != 0.0 else 1e-300


def pin_cell(vol: np.ndarray) -> tuple[int, int, int]:
    """The reference cell of the two-phase pressure: among the open cells (the fullest
    ones), the highest (z points down, docs/conventions.md: the smallest k), then the
    nearest the middle in x and y."""
    n = vol.shape
    best = float(vol.max())
    cand = np.argwhere(vol >= min(best, 1.0) - 1e-9)
    top = cand[cand[:, 2] == cand[:, 2].min()]
    mid = np.array([(n[0] - 1) / 2.0, (n[1] - 1) / 2.0])
    q = int(np.argmin(((top[:, :2] - mid) ** 2).sum(axis=1)))
    return int(top[q, 0]), int(top[q, 1]), int(top[q, 2])


class TwoPhasePoisson(Poisson):
    """The pressure problem on every open cell with the two densities (module docstring)."""

    def __init__(self, n: tuple[int, int, int], h: np.ndarray, ratio: float, pin: tuple[int, int, int],
                 theta_min: float = 1e-6) -> None:
        super().__init__(n, h, theta_min=theta_min)
        self.ratio = float(ratio)
        self.pin = pin
        self.bx = np.ones((n[0] + 1, n[1], n[2]))
        self.by = np.ones((n[0], n[1] + 1, n[2]))
        self.bz = np.ones((n[0], n[1], n[2] + 1))

    def pin_divergence(self, cc: np.ndarray, p: np.ndarray) -> float:
        """The pinned cell's share of -(rho_l / dt) D u beyond its residual, dd p_pin, if it is a
        liquid cell (else 0). With A' = A + dd e e^T the pin absorbs the residual's sum,
        p_pin = (sum b - sum r) / dd, since the columns of A sum to zero; the divergence left in
        the liquid, which the VOF turns into volume, is then -(dt / rho_l) (sum_liquid r + dd p_pin)."""
        i, j, k = self.pin
        return float(self.levels[0].dd[i, j, k] * p[i, j, k]) if cc[i, j, k] else 0.0

    @property
    def betas(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """rho_l / rho_face on the faces, per direction."""
        return self.bx, self.by, self.bz

    def assemble(
        self,
        cc: np.ndarray,
        opened: np.ndarray,
        f: np.ndarray,
        nrm: np.ndarray,
        alpha: np.ndarray,
        fr: tuple[np.ndarray, np.ndarray, np.ndarray],
    ) -> None:
        """Build A on the open cells (``opened``) with the phases of the mask cc, the pinned
        cell, and the coarse levels."""
        L0 = self.levels[0]
        for d, (c, bt) in enumerate(zip((L0.cx, L0.cy, L0.cz), self.betas, strict=True)):
            assemble_two_phase_faces(d, cc, f, nrm, alpha, fr[d], float(self.k[d]), self.ratio, c, bt,
                                     self.theta_min)
        # every open neighbour of an open cell is open: no ghost-fluid faces, dd = 0
        assemble_cells(opened, *fr, self.tx, self.ty, self.tz, L0.cx, L0.cy, L0.cz, self.k, L0.dd, L0.diag)
        i, j, k = self.pin
        L0.dd[i, j, k] = L0.diag[i, j, k]
        L0.diag[i, j, k] *= 2.0
        self.build_coarse()
