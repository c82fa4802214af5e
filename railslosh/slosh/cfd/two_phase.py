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

With a compressible gas (``SolverSettings.air_compressible``, the default) each open gas cell
obeys the adiabatic continuity D u = -(V_g / (gamma p)) dp/dt (p absolute, V_g its gas):
backward Euler adds c = rho_l V_g / (gamma p dt^2) to A's diagonal and c p^n to the right
side, (A + C) p = -(rho_l / dt) D u* + C p^n (:func:`compressibility`). A then has no null
space and no cell is pinned; a sealed pocket is an adiabatic gas spring. Regions of fewer
than ``gas_min_cells`` cells of gas stay incompressible and those up to ``gas_ramp_cells``
more keep a linearly rising share of c (:func:`drop_small_regions`; docs/cfd.md
"Two-phase air", "Compressible gas").
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .grid import drop_slivers
from .kernel import parallel_kernel
from .multigrid import Poisson
from .projection import _lower, assemble_cells, face_phases
from .repair import _open_nb
from .vof import EPS_F


@parallel_kernel(cache=True)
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
                kind, th = face_phases(d, cc, f, nrm, alpha, afrac, a, b, c, nd, theta_min)
                if kind < 0:
                    coef[a, b, c] = 0.0
                    beta[a, b, c] = 1.0
                    continue
                bf = 1.0 if kind == 2 else (1.0 / (th + (1.0 - th) * ratio) if kind == 1 else 1.0 / ratio)
                beta[a, b, c] = bf
                coef[a, b, c] = afrac[a, b, c] * kd * bf


@parallel_kernel(cache=True)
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


@parallel_kernel(cache=True)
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


@njit(cache=True, inline="always")
def _upper_gas(cc: np.ndarray, p: np.ndarray, afrac: np.ndarray, i: int, j: int, k: int, d: int, s: int,
               g: np.ndarray, h: np.ndarray, best: float, v: float) -> tuple[float, float]:
    """(best, v) updated with the neighbour of (i, j, k) at s e_d if it is a gas cell through an
    open face lying higher along g (g_d s h_d < best: the most upward one wins)."""
    a, b, c = i + (s if d == 0 else 0), j + (s if d == 1 else 0), k + (s if d == 2 else 0)
    n = cc.shape
    if a < 0 or b < 0 or c < 0 or a >= n[0] or b >= n[1] or c >= n[2] or cc[a, b, c]:
        return best, v
    fi, fj, fk = max(i, a), max(j, b), max(k, c)  # the face between them
    if afrac[fi, fj, fk] <= 0.0:
        return best, v
    up = g[d] * s * h[d]
    if up < best:
        return up, p[a, b, c]
    return best, v


@parallel_kernel(cache=True)
def wall_floor(
    start: np.ndarray,
    jk: np.ndarray,
    cc: np.ndarray,
    f: np.ndarray,
    p: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    az: np.ndarray,
    g: np.ndarray,
    h: np.ndarray,
    rho_f: float,
    hn: float,
    floor: np.ndarray,
) -> None:
    """The floor of each wall cell's pressure (:func:`.loads.wall_loads`: max(p(r), floor) on
    its walls), the pressure of the gas where the cell has gas:

    - a gas cell: its own pressure (the gas on its walls; the liquid in it where the liquid
      neighbour's extrapolated pressure exceeds it);
    - a partly filled liquid cell (f < 1): the pressure of its gas neighbour through an open
      face that lies highest along g (at or above it: the ullage over its surface), else
      (a gas film under the roof thinner than half a cell) the pressure at its surface,
      (f - 1/2) hn above its centre: p - rho_f (f - 1/2) hn (``rho_f``: rho_l times the
      largest body force; ``hn`` = sum_d |g_d| h_d / |g|, the cell's extent along g);
    - a full liquid cell: its own pressure less 3 rho_f max(h), so that its linear pressure
      is integrated unclipped (its walls are all wetted).

    Never exactly 0 (0 means no floor)."""
    nx = cc.shape[0]
    hmax = max(h[0], max(h[1], h[2]))
    for i_ in prange(nx):
        i = np.int64(i_)
        for m in range(start[i], start[i + 1]):
            j = jk[m, 0]
            k = jk[m, 1]
            fc = f[i, j, k]
            if not cc[i, j, k]:
                v = p[i, j, k]
            elif fc >= 1.0 - EPS_F:
                v = p[i, j, k] - 3.0 * rho_f * hmax
            else:
                best, v = 1e-300, np.inf  # only neighbours at or above the cell (g_d s h_d <= 0)
                for d in range(3):
                    afr = ax if d == 0 else (ay if d == 1 else az)
                    for s in (-1, 1):
                        best, v = _upper_gas(cc, p, afr, i, j, k, d, s, g, h, best, v)
                if v == np.inf:
                    v = p[i, j, k] - rho_f * (fc - 0.5) * hn
            floor[m] = v if v != 0.0 else 1e-300


@parallel_kernel(cache=True, allocates=True)
def compressibility(
    cc: np.ndarray,
    was: np.ndarray,
    opened: np.ndarray,
    f: np.ndarray,
    vol: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    az: np.ndarray,
    p: np.ndarray,
    scale: float,
    p0: float,
    gamma: float,
    c: np.ndarray,
) -> float:
    """The gas's compressibility on the diagonal of A, c = scale V_g / (gamma (p0 + p)) in the
    open gas cells of the mask cc (0 elsewhere; ``scale`` = rho_l V_cell / dt^2, ``p`` the
    gauge pressure of the last sub-step, ``p0`` the absolute pressure at gauge 0, floored at
    p0 / 100): the adiabatic continuity of the gas, D u = -(V_g / (gamma p)) dp/dt, backward
    Euler in the projection (module docstring). A cell that was liquid in the last sub-step's
    mask ``was`` gets 0: its last pressure is the liquid's, not its gas's, and would carry an
    impact's pressure into a pocket it joins; for this sub-step it joins the gas
    incompressibly and takes the pocket's pressure. V_g (cell volumes) is the cell's gas,
    (1 - f) vol, plus a share of the gas of each partly filled liquid cell beside it (that
    cell's gas over its number of open gas neighbours): the liquid cells' continuity stays
    incompressible, so their gas is compressed through their gas neighbours'. Returns the
    sum of c."""
    nx, ny, nz = cc.shape
    part = np.zeros(nx)
    for i_ in prange(nx):
        i = np.int64(i_)
        acc = 0.0
        for j in range(ny):
            for k in range(nz):
                if cc[i, j, k] or was[i, j, k] or not opened[i, j, k]:
                    c[i, j, k] = 0.0
                    continue
                vg = (1.0 - f[i, j, k]) * vol[i, j, k]
                for e in range(6):
                    a, b, d, ok = _open_nb(i, j, k, e, ax, ay, az)
                    if not ok or not cc[a, b, d] or f[a, b, d] >= 1.0:
                        continue
                    m = 0  # the liquid neighbour's open gas neighbours
                    for e2 in range(6):
                        a2, b2, d2, ok2 = _open_nb(a, b, d, e2, ax, ay, az)
                        if ok2 and not cc[a2, b2, d2]:
                            m += 1
                    vg += (1.0 - f[a, b, d]) * vol[a, b, d] / m
                pa = max(p0 + p[i, j, k], 0.01 * p0)
                v = scale * vg / (gamma * pa)
                c[i, j, k] = v
                acc += v
        part[i] = acc
    return part.sum()


@njit(cache=True)
def drop_small_regions(lab: np.ndarray, n: int, f: np.ndarray, vol: np.ndarray, min_cells: float,
                       c: np.ndarray, ramp_cells: float = 0.0) -> float:
    """c = 0 in the gas regions (labels 1..n of ``lab``, :func:`.bubbles.label_gas`) holding less
    gas, sum (1 - f) vol, than ``min_cells`` cells: a pocket that small is not resolved and stays
    incompressible. With ``ramp_cells`` > 0 a region of G cells of gas between min_cells and
    min_cells + ramp_cells keeps the share (G - min_cells) / ramp_cells of its c, so that a pocket
    shrinking through the bound stiffens continuously instead of switching from its adiabatic
    pressure to the incompressible one in one sub-step. Returns the sum of c left."""
    size = np.zeros(n + 1)
    nx, ny, nz = lab.shape
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                q = lab[i, j, k]
                if q > 0:
                    size[q] += (1.0 - f[i, j, k]) * vol[i, j, k]
    share = np.ones(n + 1)
    for q in range(1, n + 1):
        if size[q] < min_cells:
            share[q] = 0.0
        elif ramp_cells > 0.0 and size[q] < min_cells + ramp_cells:
            share[q] = (size[q] - min_cells) / ramp_cells
    total = 0.0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                q = lab[i, j, k]
                if q > 0 and share[q] < 1.0:
                    c[i, j, k] *= share[q]
                total += c[i, j, k]
    return total


@parallel_kernel(cache=True)
def add_product(b: np.ndarray, c: np.ndarray, p: np.ndarray) -> None:
    """b += c p (no temporary)."""
    nx, ny, nz = b.shape
    for i in prange(nx):
        for j in range(ny):
            for k in range(nz):
                b[i, j, k] += c[i, j, k] * p[i, j, k]


def close_slivers(vol: np.ndarray, fr: tuple[np.ndarray, np.ndarray, np.ndarray], vol_min: float
                  ) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Copies of the grid's open fractions with the cut cells below ``vol_min`` of a cell closed
    (and every face next to them: :func:`.grid.drop_slivers`, which the grid applies at 1e-3).
    The gas needs the larger bound (``SolverSettings.air_min_volume``, 0.01): a sliver's
    pressure follows its larger neighbours, and where they are liquid its gas faces carry the
    liquid's pressure differences at 1/rho_g (docs/cfd.md "Two-phase air", "The roof's sliver cells";
    the measurements: docs/cfd-journal.md "The roof impact on finer grids")."""
    vol = vol.copy()
    fr = tuple(a.copy() for a in fr)
    drop_slivers(vol, *fr, vol_min)
    return vol, fr  # type: ignore[return-value]


def pin_cell(vol: np.ndarray, mirror: bool = False) -> tuple[int, int, int]:
    """The reference cell of the two-phase pressure: the highest open cell (z points down,
    docs/conventions.md: the smallest k with an open cell), the most open of that layer, then
    the nearest the middle in x and y (on a ``mirror`` grid the middle is the plane j = -1/2).
    In the gas of a tank at rest unless its gas layer is thinner than about half that cell;
    a wetted pin is accounted for (:meth:`TwoPhasePoisson.pin_divergence`)."""
    n = vol.shape
    k0 = int(np.argwhere(vol > 0.0)[:, 2].min())
    layer = vol[:, :, k0]
    cand = np.argwhere(layer >= layer.max() - 1e-9)
    mid = np.array([(n[0] - 1) / 2.0, -0.5 if mirror else (n[1] - 1) / 2.0])
    q = int(np.argmin(((cand - mid) ** 2).sum(axis=1)))
    return int(cand[q, 0]), int(cand[q, 1]), k0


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
        self.pinned = True  # whether the pin is in A (not while the gas is compressible: no null space)

    def pin_divergence(self, cc: np.ndarray, p: np.ndarray) -> float:
        """The pinned cell's share of -(rho_l / dt) D u beyond its residual, dd p_pin, if it is a
        liquid cell (else 0). With A' = A + dd e e^T the pin absorbs the residual's sum,
        p_pin = (sum b - sum r) / dd, since the columns of A sum to zero; the divergence left in
        the liquid, which the VOF turns into volume, is then -(dt / rho_l) (sum_liquid r + dd p_pin)."""
        i, j, k = self.pin
        return float(self.levels[0].dd[i, j, k] * p[i, j, k]) if cc[i, j, k] and self.pinned else 0.0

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
        comp: np.ndarray | None = None,
    ) -> None:
        """Build A on the open cells (``opened``) with the phases of the mask cc and the coarse
        levels; with ``comp`` (the gas's compressibility, :func:`compressibility`, not all 0) on
        the diagonal, else the pinned cell."""
        L0 = self.levels[0]
        for d, (c, bt) in enumerate(zip((L0.cx, L0.cy, L0.cz), self.betas, strict=True)):
            assemble_two_phase_faces(d, cc, f, nrm, alpha, fr[d], float(self.k[d]), self.ratio, c, bt,
                                     self.theta_min)
        # every open neighbour of an open cell is open: no ghost-fluid faces, dd = 0
        assemble_cells(opened, *fr, self.tx, self.ty, self.tz, L0.cx, L0.cy, L0.cz, self.k, L0.dd, L0.diag)
        self.pinned = comp is None
        if comp is not None:
            L0.dd += comp
            L0.diag += comp
        else:
            i, j, k = self.pin
            L0.dd[i, j, k] = L0.diag[i, j, k]
            L0.diag[i, j, k] *= 2.0
        self.build_coarse()
