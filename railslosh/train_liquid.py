"""The mechanical analogue of a train's tank wagons inside the train's ODE
(``coupling.liquid = "implicit"``, docs/train.md "The liquid inside the train's ODE").

Each such wagon's oscillator states (d_n, then d_n') join the train's state vector, after the
couplings' states (wagon after wagon), and its liquid loads are
evaluated in the right-hand side at the same state instead of crossing once per exchange step.
The wagon's equation is (M + A) q'' = Q(t, q, q') + a G + T R(d, d', g_eff, alpha) + A q''
(``tank_wagon``: A the analogue's instantaneous part in the mass matrix, T tank loads to
generalised forces, R the oscillators' share of the liquid loads, ``slosh.oscillators.loads``),
and g_eff and alpha hold q'' (``frame.tank_kinematics``). A q'' cancels the linear part of T R
in q'', so the fixed point q'' = (M + A)^-1 (...) converges fast (by the oscillators' stiffness
change with g_eff,z and the car body's tilt, about 1e-2 per iteration); it is iterated to
``TOL``. Then d_n'' = ``oscillators.accelerations`` at that q''.

The Jacobian keeps the wagon's own block (``kernels.jac``, its liquid held) and adds the liquid
columns, linearised (``jac_all``): d q''/d(d, d') and d d''/d(d, d'). The liquid's share of the
wagon's columns (d q''/d(q, q'), d d''/d(q, q')) is left out: it is not stiff (the modes are
below 2 Hz; with it, by finite differences, the step took 4 % more steps at twice the cost
each), and the Rosenbrock step tolerates it (ode23s is a W-method, of order 2
with any matrix: Shampine & Reichelt, SIAM J. Sci. Comput. 18, 1997). The stop of a wagon's
liquid at every exchange step is gone, and with it the lag: the train's energy balance closes
(``tests/test_train_energy.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import frame
from .slosh import oscillators as osc
from .wagon import kernels
from .wagon import layout as L

N = L.N_DOF
TOL = 1e-12  # the fixed point's relative change at which it stops
_THB0, _THB1 = int(L.THETA_B[0]), int(L.THETA_B[1])
MAXIT = 30


@njit(cache=True)
def wagon_with_liquid(t, y, g_cpl, b, PF, QG, KT, CC, MI, zw, phw, bw, thb, A, d, v, m, lam, zeta, axis, pxe,
                      arm, corr, gravity, pivot_z, bogie_arm, grade):
    """dy/dt (2 N) of one wagon with its analogue's loads at the same q'' (module docstring),
    the net coupler force g_cpl entering as b g_cpl; and the oscillators' (d', d'')."""
    n = y.size // 2
    zero = np.zeros(n)
    out = kernels.rhs(t, y, PF, QG, KT, CC, MI, zero, zero, zw, phw, bw, thb)  # the wagon's own forces
    base = out[n:].copy()
    for k in range(n):
        base[k] += b[k] * g_cpl
    acc = base.copy()
    out[n:] = acc
    for _ in range(MAXIT):
        S = frame.tank_kinematics(y, out, gravity, pivot_z, bogie_arm, grade)
        dF, dM, _ = osc.loads(m, d, v, zeta, lam, axis, pxe, arm, corr, S[0:3], S[6:9])
        ext = frame.generalized_at(dF, dM, y[L.THC], y[L.PHC], pivot_z, bogie_arm) + A @ acc
        new = base + MI @ ext
        change, scale = 0.0, 0.0
        for k in range(n):
            change = max(change, abs(new[k] - acc[k]))
            scale = max(scale, abs(new[k]))
        acc = new
        out[n:] = acc
        if change <= TOL * (1.0 + scale):
            break
    S = frame.tank_kinematics(y, out, gravity, pivot_z, bogie_arm, grade)
    return out, v.copy(), osc.accelerations(d, v, zeta, lam, axis, arm, S[0:3], S[6:9])


@njit(cache=True)
def rhs_all(t, Y, G, B, PF, QG, KT, CC, MI, zw, phw, bw, thb, rows, AM, X, lo, nm, M, LAM, ZETA, AX, PXE, ARM, CORR,
            gravity, PZ, HA, grades):
    """``wagon_with_liquid`` of every implicit wagon (row rows[j] of the wagons' Y, G, B and
    stacked kernel arguments; its liquid X[lo[j]:lo[j] + 2 nm[j]] = (d, d')): the wagons' dy/dt
    (implicit wagons, 2 N) and the liquids' rates (flat, as X)."""
    nl = rows.size
    W = np.empty((nl, Y.shape[1]))
    R = np.empty(X.size)
    for j in range(nl):
        i, k, o = rows[j], nm[j], lo[j]
        W[j], R[o:o + k], R[o + k:o + 2 * k] = wagon_with_liquid(
            t, Y[i], G[i], B[i], PF[i], QG[i], KT[i], CC[i], MI[i], zw, phw, bw, thb, AM[j], X[o:o + k],
            X[o + k:o + 2 * k], M[j, :k], LAM[j, :k], ZETA[j, :k], AX[j, :k], PXE[j, :k], ARM[j, :k], CORR[j],
            gravity, PZ[j], HA[j], grades[j])
    return W, R


@njit(cache=True)
def jac_all(Y, MI, rows, nm, M, LAM, ZETA, AX, PXE, ARM, gravity, PZ, HA, grades):
    """The liquid columns of the Jacobian of every implicit wagon, flat in the order of
    ``ImplicitLiquids.jac_pattern``: per wagon d q''/d(d, d') (N x 2k), then d d''/d(d, d')
    (k x 2k). Linearised at the wagon's state with g_eff = g (0, 0, cos(grade)) and the fixed
    point's feedback left out: the force -m_n d_n'' e and moment m_n (d_n e x g - (p_n x e) d_n'')
    of ``oscillators.loads`` give d(F, M)/d d_n = m_n (omega_n^2 e, e x g + omega_n^2 p_n x e) and
    d(F, M)/d d_n' = 2 zeta_n omega_n m_n (e, p_n x e), turned to generalised forces at the car
    body's angles and by (M + A)^-1; d_n'' adds its forcing's dependence on q'' (the tank
    origin's acceleration along e_n and alpha . arm_n)."""
    n = Y.shape[1] // 2
    size = 0
    for j in range(rows.size):
        size += (n + nm[j]) * 2 * nm[j]
    out = np.empty(size)
    e = 0
    for j in range(rows.size):
        i, k = rows[j], nm[j]
        th, ph = Y[i, L.THC], Y[i, L.PHC]
        g = np.array([0.0, 0.0, gravity * math.cos(grades[j])])
        dq = np.empty((2 * k, n))  # column c of d q''/d(d, d') in row c
        for c in range(k):
            a = AX[j, c]
            w2 = LAM[j, c] * g[2]
            ev = np.zeros(3)
            ev[a] = 1.0
            exg = np.array([ev[1] * g[2] - ev[2] * g[1], ev[2] * g[0] - ev[0] * g[2], ev[0] * g[1] - ev[1] * g[0]])
            dq[c] = MI[i] @ frame.generalized_at(M[j, c] * w2 * ev, M[j, c] * (exg + w2 * PXE[j, c]), th, ph,
                                                    PZ[j], HA[j])
            cv = 2.0 * ZETA[j, c] * math.sqrt(max(w2, 0.0)) * M[j, c]
            dq[k + c] = MI[i] @ frame.generalized_at(cv * ev, cv * PXE[j, c], th, ph, PZ[j], HA[j])
        dl = np.zeros((k, 2 * k))
        for r in range(k):
            a = AX[j, r]
            fq = np.zeros(n)  # d f_r / d q'': -(a_O)_axis - alpha . arm_r
            if a == 0:
                fq[L.X], fq[L.THC] = -1.0, PZ[j]
                fq[_THB0], fq[_THB1] = 0.5 * HA[j], 0.5 * HA[j]
            elif a == 1:
                fq[L.PHC] = -PZ[j]
            fq[L.PHC] -= ARM[j, r, 0]
            fq[L.THC] -= ARM[j, r, 1]
            for c in range(2 * k):
                dl[r, c] = fq @ dq[c]
            w2 = LAM[j, r] * g[2]
            dl[r, r] -= w2
            dl[r, k + r] -= 2.0 * ZETA[j, r] * math.sqrt(max(w2, 0.0))
        out[e:e + n * 2 * k] = dq.T.copy().ravel()
        e += n * 2 * k
        out[e:e + k * 2 * k] = dl.ravel()
        e += k * 2 * k
    return out


class ImplicitLiquids:
    """The implicit wagons of a train (``rows``: their index among the train's wagons, ``sloshes``
    their analogues, ``added`` their A, ``start``: the first index of their states in y; the
    oscillator parameters stacked as ``train_exchange.MechanicalBatch`` does)."""

    def __init__(self, rows: list[int], sloshes: list, added: list[np.ndarray], pivot_z: np.ndarray,
                 arm: np.ndarray, start: int, gravity: float) -> None:
        from .train_exchange import MechanicalBatch

        self.rows = np.asarray(rows, np.int64)
        self.sloshes, self.start, self.gravity = list(sloshes), int(start), float(gravity)
        self.batch = b = MechanicalBatch(self.sloshes, pivot_z, arm, False)
        self.lo = np.concatenate(([0], np.cumsum(2 * b.nm)[:-1])).astype(np.int64)  # wagon j's states at lo[j]
        self.size = int(2 * b.nm.sum())
        self.AM = np.array(added, float).reshape(len(rows), N, N)
        self.pz, self.ha = np.asarray(pivot_z, float), np.asarray(arm, float)

    def state0(self) -> np.ndarray:
        """The oscillators' states now (from the slosh models), flat as they sit in y."""
        return np.concatenate([np.concatenate((s.d, s.v)) for s in self.sloshes])

    def rhs(self, t: float, Y: np.ndarray, G: np.ndarray, B: np.ndarray, kargs: list, grades: np.ndarray,
            y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The implicit wagons' dy/dt (their rows of Y) and their liquids' rates, flat."""
        b = self.batch
        X = np.ascontiguousarray(y[self.start:self.start + self.size])
        return rhs_all(t, Y, G, B, *kargs[:5], *kargs[7:], self.rows, self.AM, X, self.lo, b.nm, b.M, b.LAM,
                       b.ZETA, b.AX, b.PXE, b.ARM, b.CORR, self.gravity, self.pz, self.ha, grades)

    def push(self, y: np.ndarray, t: float) -> None:
        """The oscillators' states of y into the slosh models (checkpoints, outputs, diagnostics)."""
        X = y[self.start:self.start + self.size]
        for s, o in zip(self.sloshes, self.lo, strict=True):
            n = s.m.size
            s.d, s.v, s.t = X[o:o + n].copy(), X[o + n:o + 2 * n].copy(), t

    def loads(self, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The oscillators' force and moment (implicit wagons, 3) under their packed tank states S,
        and their linear-range record (``MechanicalModel.record_rise``)."""
        F, Mo = np.zeros((len(self.rows), 3)), np.zeros((len(self.rows), 3))
        for j, s in enumerate(self.sloshes):
            F[j], Mo[j], first = osc.loads(s.m, s.d, s.v, s.zeta, s.lam, s.axis, s.pxe, s.arm, s.static_corr,
                                           np.ascontiguousarray(S[j, 0:3]), np.ascontiguousarray(S[j, 6:9]))
            s.record_rise(first)
        return F, Mo

    def jac_pattern(self, offsets: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns of the implicit wagons' Jacobian entries (``offsets``: each implicit
        wagon's first index in y): the kinematic d_n rows (d_n' alone), then per wagon those of
        ``jac_all`` (its accelerations' rows and its d_n'' rows, its liquid's columns)."""
        q, v = self.kinematic()
        rows, cols = [q], [v]
        for j, o in enumerate(offsets):
            k, li = self.sloshes[j].m.size, self.indices(j)
            acc = o + N + np.arange(N)
            rows.append(np.repeat(acc, 2 * k))
            cols.append(np.tile(li, N))
            rows.append(np.repeat(li[k:], 2 * k))
            cols.append(np.tile(li, k))
        return np.concatenate(rows), np.concatenate(cols)

    def jac_values(self, Y: np.ndarray, MI: np.ndarray, grades: np.ndarray) -> np.ndarray:
        """Values on ``jac_pattern`` at the wagons' states Y (MI: their stacked (M + A)^-1)."""
        b = self.batch
        J = jac_all(Y, MI, self.rows, b.nm, b.M, b.LAM, b.ZETA, b.AX, b.PXE, b.ARM, self.gravity, self.pz, self.ha,
                    grades)
        return np.concatenate((np.ones(self.size // 2), J))

    def kinematic(self) -> tuple[np.ndarray, np.ndarray]:
        """(d_n, d_n') index pairs: the d_n rows are d_n' alone (``train.blocksolve``)."""
        q = [self.start + o + n for s, o in zip(self.sloshes, self.lo, strict=True) for n in range(s.m.size)]
        v = [self.start + o + s.m.size + n for s, o in zip(self.sloshes, self.lo, strict=True)
             for n in range(s.m.size)]
        return np.array(q, int), np.array(v, int)

    def indices(self, j: int) -> np.ndarray:
        """The y indices of implicit wagon j's oscillator states (its block)."""
        return self.start + self.lo[j] + np.arange(2 * self.sloshes[j].m.size)
