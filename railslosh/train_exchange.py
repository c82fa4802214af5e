"""The liquid exchange of a train's mechanical-slosh wagons, all wagons in one Numba call.

The same arithmetic, wagon by wagon, as the per-wagon path of ``tank_wagon.TankWagon.exchange``
(the single wagon's): ``frame.tank_kinematics`` (tank-frame kinematics), ``MechanicalModel.advance`` (the
exact damped-oscillator sub-steps with the forcing linear in time, omega frozen at each
sub-step's midpoint, docs/slosh-models.md), ``MechanicalModel._loads`` (frozen liquid plus
oscillators plus the static correction), ``SloshModel.remainder`` and
``frame.generalized_at``. A tank state is packed as 9 numbers
(g_eff, omega, alpha; tank frame). Used where every exchanging wagon carries a
``MechanicalModel`` with under-damped modes (zeta < 1; the over-damped ``expm`` branch stays
in the per-wagon path).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import frame
from .slosh import oscillators as osc
from .slosh.base import Loads, rigid_load_arrays
from .slosh.mechanical import MechanicalModel
from .wagon import layout as L

N = L.N_DOF


@njit(cache=True)
def tank_states(Y, D, gravity, grades, pivot_z, arm):
    """Packed tank states (wagons, 9) of wagon states Y and derivatives D (wagons, 44), wagon i
    on the gradient angle grades[i], rad (``frame.tank_kinematics``, the single wagon's)."""
    out = np.empty((Y.shape[0], 9))
    for i in range(Y.shape[0]):
        out[i] = frame.tank_kinematics(Y[i], D[i], gravity, pivot_z[i], arm[i], grades[i])
    return out


@njit(cache=True)
def rigid_loads(S, mass, c, J):
    """Force and moment (3,) of a rigid body (mass, centroid c, inertia J about c) under the
    packed state S (``slosh.base.rigid_load_arrays``)."""
    return rigid_load_arrays(mass, c, J, S[0:3], S[3:6], S[6:9])


@njit(cache=True)
def rigid_loads_all(S, mass, C, J):
    """``rigid_loads`` of every wagon: force and moment (wagons, 3)."""
    F, M = np.empty((S.shape[0], 3)), np.empty((S.shape[0], 3))
    for i in range(S.shape[0]):
        F[i], M[i] = rigid_loads(S[i], mass[i], C[i], J[i])
    return F, M


@njit(cache=True)
def _one_wagon(t0, dt, S0, S1, d, v, m, lam, zeta, axis, pxe, arm, corr, mass, c, J):
    """``MechanicalModel.advance`` and ``_loads`` of one wagon: its oscillators' (d, v) at the
    end (in place), and the liquid's force, moment, centroid (3,) and first moment there."""
    if dt > 0 and d.size:
        nsub = osc.n_substeps(dt, np.max(lam), S0[2], S1[2])
        d[:], v[:] = osc.substeps(d, v, zeta, lam, axis, arm, S0[0:3], S1[0:3], S0[6:9], S1[6:9], dt, nsub)
    force, moment = rigid_loads(S1, mass, c, J)
    dF, dM, first = osc.loads(m, d, v, zeta, lam, axis, pxe, arm, corr, S1[0:3], S1[6:9])
    centroid = c + first / mass if mass > 0 else c.copy()
    return force + dF, moment + dM, centroid, first


@njit(cache=True)
def advance_all(t0, dt, S0, S1, th, ph, Dm, Vm, nm, M, LAM, ZETA, AX, PXE, ARM, CORR, FM, FC, FJ, WM, WC, WJ,
                pivot_z, arm, naive):
    """Every wagon's oscillators over [t0, t0 + dt] (Dm, Vm (wagons, modes) in place) and its
    loads at the end: force, moment, centroid (wagons, 3) and the exchanged generalised force
    (wagons, 22) at the car-body angles th, ph (the remainder, or ``naive``: the total)."""
    nw = S0.shape[0]
    F, Mo, C, FIRST = np.empty((nw, 3)), np.empty((nw, 3)), np.empty((nw, 3)), np.empty((nw, 3))
    Q = np.zeros((nw, N))
    for i in range(nw):
        k = nm[i]
        d, v = Dm[i, :k], Vm[i, :k]
        F[i], Mo[i], C[i], FIRST[i] = _one_wagon(t0, dt, S0[i], S1[i], d, v, M[i, :k], LAM[i, :k], ZETA[i, :k],
                                                 AX[i, :k], PXE[i, :k], ARM[i, :k], CORR[i], FM[i], FC[i], FJ[i])
        f, mo = F[i].copy(), Mo[i].copy()
        if not naive:
            rf, rm = rigid_loads(S1[i], WM[i], WC[i], WJ[i])
            f, mo = f - rf, mo - rm
        Q[i] = frame.generalized_at(f, mo, th[i], ph[i], pivot_z[i], arm[i])
    return F, Mo, C, Q, FIRST


def batchable(sloshes: list, scheme: str) -> bool:
    """Whether ``MechanicalBatch`` covers these wagons' slosh models (all mechanical, under-damped)."""
    return bool(sloshes) and scheme in ("remainder", "naive") and all(
        type(s) is MechanicalModel and bool(np.all(s.zeta < 1.0)) for s in sloshes)


class MechanicalBatch:
    """The oscillator parameters and states of a train's exchanging wagons, stacked (one row a
    wagon, padded to the most modes); ``pull`` / ``push`` copy the states from / to the slosh
    models (which stay the record for checkpoints and diagnostics)."""

    def __init__(self, sloshes: list, pivot_z: np.ndarray, arm: np.ndarray, naive: bool) -> None:
        self.sloshes, self.naive = list(sloshes), naive
        nw, k = len(sloshes), max(s.m.size for s in sloshes)
        self.nm = np.array([s.m.size for s in sloshes])
        self.M, self.LAM, self.ZETA = np.zeros((nw, k)), np.ones((nw, k)), np.zeros((nw, k))
        self.AX, self.PXE, self.ARM = np.zeros((nw, k), np.int64), np.zeros((nw, k, 3)), np.zeros((nw, k, 3))
        for i, s in enumerate(sloshes):
            n = s.m.size
            self.M[i, :n], self.LAM[i, :n], self.ZETA[i, :n] = s.m, s.lam, s.zeta
            self.AX[i, :n], self.PXE[i, :n], self.ARM[i, :n] = s.axis, s.pxe, s.arm
        self.CORR = np.array([s.static_corr for s in sloshes], float).reshape(nw, 3)
        self.frozen = self._bodies([s.frozen for s in sloshes])
        self.wagon_frozen = self._bodies([s.wagon_frozen for s in sloshes])
        self.pivot_z, self.arm = np.asarray(pivot_z, float), np.asarray(arm, float)
        self.D, self.V = np.zeros((nw, k)), np.zeros((nw, k))
        self.rise = [0.0] * nw
        self.pull()

    @staticmethod
    def _bodies(bodies) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (np.array([b.mass for b in bodies], float), np.array([b.centroid for b in bodies], float),
                np.array([b.inertia for b in bodies], float))

    def pull(self) -> None:
        """The oscillator states from the slosh models (after a restore)."""
        for i, s in enumerate(self.sloshes):
            self.D[i, :s.m.size], self.V[i, :s.m.size] = s.d, s.v

    def push(self, t: float) -> None:
        """The oscillator states (at time t) into the slosh models."""
        for i, s in enumerate(self.sloshes):
            n = s.m.size
            s.d, s.v, s.t = self.D[i, :n].copy(), self.V[i, :n].copy(), t

    def advance(self, t0: float, dt: float, S0: np.ndarray, S1: np.ndarray, angles: np.ndarray) -> tuple:
        """Every oscillator over [t0, t0 + dt]; force, moment, centroid (wagons, 3) of the liquid
        and the exchanged generalised force (wagons, 22) at the end (``angles``: (wagons, 2),
        the car bodies' pitch and roll there)."""
        out = advance_all(t0, dt, S0, S1, np.ascontiguousarray(angles[:, 0]), np.ascontiguousarray(angles[:, 1]),
                          self.D, self.V, self.nm, self.M, self.LAM, self.ZETA, self.AX, self.PXE, self.ARM, self.CORR,
                          *self.frozen, *self.wagon_frozen, self.pivot_z, self.arm, self.naive)
        self.push(t0 + dt)
        # the models' linear-range record
        self.rise = [s.record_rise(first) for s, first in zip(self.sloshes, out[4], strict=True)]
        return out[:4]

    def loads(self, i: int, force: np.ndarray, moment: np.ndarray, centroid: np.ndarray) -> Loads:
        """Wagon i's ``Loads`` (with the model's d_* diagnostics) from the batch's arrays."""
        s = self.sloshes[i]
        extra = dict(zip(s._extra_names, s.d.tolist(), strict=True))
        extra["surface_rise_ratio"] = self.rise[i]
        return Loads(np.array(force, float), np.array(moment, float), np.array(centroid, float), extra)
