"""Momentum balance of the discrete liquid: the force and moment it exerts on the tank.

In the tank frame the liquid feels the body force of eq. (20) per unit mass,
b(r, u) = g_eff - alpha x r - omega x (omega x r) - 2 omega x u, and the walls. Newton's
second law for the whole liquid, and its moment about O, give the load on the tank
(the reaction of the walls' load on the liquid):

    F = int rho b dV - dP/dt,      P = int rho u dV
      = m (g_eff - alpha x c - omega x (omega x c)) - 2 omega x P - dP/dt
    M = int rho r x b dV - dL/dt,  L = int rho r x u dV
      = rho m1 x g_eff - rho (alpha tr S - S alpha) + rho omega x (S omega)
        - 2 (omega tr Q - Q omega) - dL/dt

with m1 = int r dV (first moment of the liquid), S = int r r^T dV (second moments; both from
:func:`liquid_moments`) and
Q_de = int rho u_d r_e dV; L_a = eps_abc Q_cb. (r x (alpha x r) = alpha |r|^2 - r (r.alpha),
r x (omega x (omega x r)) = -(omega x r)(omega . r), r x (omega x u) = omega (r.u) - u (r.omega).)

P and Q are sums over the MAC faces of the face velocity times the liquid of the two half
cells beside it (the momentum the discrete equations carry); dP/dt and dL/dt are the
difference quotients over an exchange step. At rest P = Q = 0 and the balance is the weight
m g_eff and its moment rho m1 x g_eff exactly, on any grid.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .kernel import parallel_kernel
from .vof import EPS_F


@parallel_kernel(cache=True, allocates=True)
def momentum_moments(
    u: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    f: np.ndarray,
    vol: np.ndarray,
    lo: np.ndarray,
    h: np.ndarray,
    part: np.ndarray,
    out: np.ndarray,
) -> None:
    """out[0:3] = P = sum_faces u_d m_face, out[3 + 3 d + e] = Q_de = sum_faces u_d m_face r_e,
    in cell volumes (times rho and the cell volume: kg m/s, kg m^2/s); m_face is the liquid
    (f vol) of the half cells either side, r the face centre. part (nx + 1, 12) is scratch."""
    nx, ny, nz = f.shape
    for i_ in prange(nx + 1):  # one slab per i, summed in order below: the same sums on any thread count
        i = np.int64(i_)
        acc = np.zeros(12)
        xf = lo[0] + i * h[0]
        xc = xf + 0.5 * h[0]
        for j in range(ny):
            yc = lo[1] + (j + 0.5) * h[1]
            for k in range(nz):
                zc = lo[2] + (k + 0.5) * h[2]
                if 0 < i < nx:
                    m = 0.5 * (f[i - 1, j, k] * vol[i - 1, j, k] + f[i, j, k] * vol[i, j, k])
                    q = u[i, j, k] * m
                    acc[0] += q
                    acc[3] += q * xf
                    acc[4] += q * yc
                    acc[5] += q * zc
                if i < nx:
                    mc = 0.5 * f[i, j, k] * vol[i, j, k]
                    if mc == 0.0:
                        continue
                    y0 = lo[1] + j * h[1]
                    z0 = lo[2] + k * h[2]
                    qa = v[i, j, k] * mc
                    qb = v[i, j + 1, k] * mc
                    acc[1] += qa + qb
                    acc[6] += (qa + qb) * xc
                    acc[7] += qa * y0 + qb * (y0 + h[1])
                    acc[8] += (qa + qb) * zc
                    qa = w[i, j, k] * mc
                    qb = w[i, j, k + 1] * mc
                    acc[2] += qa + qb
                    acc[9] += (qa + qb) * xc
                    acc[10] += (qa + qb) * yc
                    acc[11] += qa * z0 + qb * (z0 + h[2])
        for q in range(12):
            part[i, q] = acc[q]
    for q in range(12):
        out[q] = part[:, q].sum()


@parallel_kernel(cache=True, allocates=True)
def liquid_moments(
    f: np.ndarray,
    vol: np.ndarray,
    nrm: np.ndarray,
    lo: np.ndarray,
    h: np.ndarray,
    part: np.ndarray,
    out: np.ndarray,
) -> None:
    """Moments of the liquid in cell volumes: out[0] = sum f vol, out[1:4] = sum f vol r_liq
    and out[4:10] = (S_xx, S_yy, S_zz, S_xy, S_xz, S_yz) = sum f vol r r^T at the cell
    centres (times m, m^2). In an interface cell the liquid centroid r_liq is the cell
    centre moved by (1 - f) h / 2 against the dominant component of the PLIC normal (exact
    for a surface parallel to a cell face; ``nrm`` from :func:`.vof.reconstruct` of this f).
    ``part`` (nx, 10) is scratch: one slab per i, summed in order (the same on any thread count)."""
    nx, ny, nz = f.shape
    for i_ in prange(nx):
        i = np.int64(i_)
        acc = np.zeros(10)
        x = lo[0] + (i + 0.5) * h[0]
        for j in range(ny):
            y = lo[1] + (j + 0.5) * h[1]
            for k in range(nz):
                fc = f[i, j, k]
                m = fc * vol[i, j, k]
                if m == 0.0:
                    continue
                z = lo[2] + (k + 0.5) * h[2]
                acc[4] += m * x * x
                acc[5] += m * y * y
                acc[6] += m * z * z
                acc[7] += m * x * y
                acc[8] += m * x * z
                acc[9] += m * y * z
                c0, c1, c2 = x, y, z  # scalars, not a list: a list is a heap allocation per cell
                if fc < 1.0 - EPS_F:
                    a0, a1, a2 = abs(nrm[0, i, j, k]), abs(nrm[1, i, j, k]), abs(nrm[2, i, j, k])
                    d = 0 if (a0 >= a1 and a0 >= a2) else (1 if a1 >= a2 else 2)
                    nd = nrm[d, i, j, k]
                    if nd != 0.0:
                        sh = np.sign(nd) * 0.5 * (1.0 - fc) * h[d]
                        if d == 0:
                            c0 -= sh
                        elif d == 1:
                            c1 -= sh
                        else:
                            c2 -= sh
                acc[0] += m
                acc[1] += m * c0
                acc[2] += m * c1
                acc[3] += m * c2
        for q in range(10):
            part[i, q] = acc[q]
    for q in range(10):
        out[q] = 0.0
        for i in range(nx):
            out[q] += part[i, q]


def unfold_mirror(P: np.ndarray, Q: np.ndarray, S: np.ndarray) -> None:
    """Whole-tank P (3), Q (3, 3) and S (3, 3) from those of the half y >= 0, in place: the
    mirror image has v and y odd, u, w, x, z even, so the entries even in y double and the
    odd ones vanish."""
    ev = np.array([1.0, 0.0, 1.0])
    P *= 2.0 * ev
    odd = np.outer(ev, 1.0 - ev) + np.outer(1.0 - ev, ev)  # one index y, the other not
    Q *= 2.0 * (1.0 - odd)
    S *= 2.0 * (1.0 - odd)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors: np.cross's arithmetic (a1 b2 - a2 b1, ...) without its
    general-axis set-up, which costs some 60 us a call (six calls per exchange step)."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def body_load(
    rho: float,
    volume: float,
    m1: np.ndarray,
    S: np.ndarray,
    P: np.ndarray,
    Q: np.ndarray,
    g: np.ndarray,
    om: np.ndarray,
    al: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(int rho b dV, int rho r x b dV) for the liquid of ``volume`` (m^3), first moment m1
    (m^4), second moments S (m^5), momentum P (kg m/s) and Q (kg m^2/s); see the module doc."""
    m = rho * volume
    c = m1 / volume
    F = m * (g - cross(al, c) - cross(om, cross(om, c))) - 2.0 * cross(om, P)
    M = (
        rho * cross(m1, g)
        - rho * (al * np.trace(S) - S @ al)
        + rho * cross(om, S @ om)
        - 2.0 * (om * np.trace(Q) - Q @ om)
    )
    return F, M


def angular_momentum(Q: np.ndarray) -> np.ndarray:
    """L = int rho r x u dV from Q_de = int rho u_d r_e dV: L_a = eps_abc Q_cb."""
    return np.array([Q[2, 1] - Q[1, 2], Q[0, 2] - Q[2, 0], Q[1, 0] - Q[0, 1]])

