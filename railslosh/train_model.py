"""A train: full tank wagons (each ``WagonModel`` with its own slosh model) and rigid vehicles,
joined by couplings at buffer height, as one ODE (docs/train.md).

State y = [wagon 1 (44) | ... | rigid vehicle (x, v) | ... | coupling states (n_state, N - 1)],
front (vehicle 0) to rear. The buffer point of a wagon's car body at ``buffer_z`` (tank frame,
below O) moves longitudinally by u = a . (q - q_eq), a = d r_x / d q (``_carbody_maps``:
a_x = 1, a_theta_c = buffer_z - pivot_z, a_theta_b = -bogie_arm / 2); a rigid vehicle by its x.
Coupling j joins vehicles j and j + 1: stroke s_j = u_j - u_{j+1}, rate sd_j (positive in
tension), force F_j positive in tension. The net coupler force on vehicle i,
G_i = F_{i-1} - F_i, enters a wagon as the generalised force a G_i (virtual work: a horizontal
force at buffer height, so it pitches the car body and moves the wheel loads), a rigid vehicle
as m dv/dt = G - B(t, v) - m g sin(gamma).

The Jacobian is sparse: each wagon's dense 44 x 44 block (``WagonModel.jac_fast``) on the
diagonal, the couplings' rank-one blocks b_i (dF_j/dy) off it (b_i = M_i^-1 a_i); the
integrator (``ros23`` with a sparse LU, or scipy's Radau) factorises it with a sparse LU, so
the stiff couplers are implicit and a step costs O(N). The liquid of each exchanging wagon
crosses at every exchange step as that wagon's external generalised force ramp (explicit,
as ``coupling.Coupler`` with one iteration).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import sparse
from scipy.sparse.linalg import splu

from . import coupling as cpl
from . import train_exchange as tx
from .errors import NumericalError, ScenarioError
from .integrators import Event, Stepper
from .model import RunSettings
from .slosh.base import Loads, SloshModel, TankMotion, TankState
from .train.blocksolve import BlockPattern
from .wagon import brake as brk
from .wagon import kernels
from .wagon import layout as L
from .wagon.model import Cargo, WagonModel

N = L.N_DOF


@dataclass(frozen=True)
class TankWagonUnit:
    """A tank wagon of the train: wagon and brake records (the brake with this wagon's own
    application time), its slosh model, its length over buffers (m) and tank length (m)."""

    wagon: object
    brake: object
    slosh: SloshModel
    length: float
    tank_length: float


@dataclass(frozen=True)
class RigidUnit:
    """A rigid vehicle: mass (kg), length over buffers (m), final brake force (N; None: the
    first tank wagon's holding force per kg times the mass; 0: unbraked), application time (s)."""

    mass: float
    length: float
    brake_force: float | None
    application_time: float


def _ros23_blocks(fun, model):
    """The ode23s step of ``integrators._ros23_numpy`` with the block-tridiagonal solve of
    I - h d J (``train.blocksolve``; the same linear algebra as a dense LU, to round-off)."""
    d = 1.0 / (2.0 + math.sqrt(2.0))
    e32 = 6.0 + math.sqrt(2.0)

    def step(t, y, f0, h):
        pattern, values = model.jac_blocks(t, y)
        dt = 1e-7 * max(1.0, abs(t))
        T = (fun(t + dt, y) - f0) / dt
        fac = pattern.factor(values, -h * d)
        k1 = pattern.solve(fac, f0 + h * d * T)
        f1 = fun(t + 0.5 * h, y + 0.5 * h * k1)
        k2 = pattern.solve(fac, f1 - k1) + k1
        y_new = y + h * k2
        f2 = fun(t + h, y_new)
        k3 = pattern.solve(fac, f2 - e32 * (k2 - f1) - 2.0 * (k1 - f0) + h * d * T)
        return y_new, f2, (h / 6.0) * (k1 - 2.0 * k2 + k3)

    return step


def _ros23_sparse(fun, jac):
    """The ode23s step of ``integrators._ros23_numpy`` with a sparse LU of I - h d J."""
    d = 1.0 / (2.0 + math.sqrt(2.0))
    e32 = 6.0 + math.sqrt(2.0)

    def step(t, y, f0, h):
        J = jac(t, y)
        dt = 1e-7 * max(1.0, abs(t))
        T = (fun(t + dt, y) - f0) / dt
        lu = splu(sparse.identity(len(y), format="csc") - (h * d) * J)
        k1 = lu.solve(f0 + h * d * T)
        f1 = fun(t + 0.5 * h, y + 0.5 * h * k1)
        k2 = lu.solve(f1 - k1) + k1
        y_new = y + h * k2
        f2 = fun(t + h, y_new)
        k3 = lu.solve(f2 - e32 * (k2 - f1) - 2.0 * (k1 - f0) + h * d * T)
        return y_new, f2, (h / 6.0) * (k1 - 2.0 * k2 + k3)

    return step


@njit(cache=True)
def _rhs_all(t, Y, PF, QG, KT, CC, MI, EXT, DEXT, zw, phw, bw, thb):
    """``kernels.rhs`` of every wagon (row i of Y: wagon i's state) in one call."""
    out = np.empty_like(Y)
    for i in range(Y.shape[0]):
        out[i] = kernels.rhs(t, Y[i], PF[i], QG[i], KT[i], CC[i], MI[i], EXT[i], DEXT[i], zw, phw, bw, thb)
    return out


@njit(cache=True)
def _jac_all(t, Y, PF, QG, KT, CC, MI, EXT, DEXT, zw, phw, bw, thb):
    """The acceleration rows of ``kernels.jac`` of every wagon, (wagons, 22, 44)."""
    n = Y.shape[1] // 2
    out = np.empty((Y.shape[0], n, 2 * n))
    for i in range(Y.shape[0]):
        out[i] = kernels.jac(t, Y[i], PF[i], QG[i], KT[i], CC[i], MI[i], EXT[i], DEXT[i], zw, phw, bw, thb)[n:]
    return out


class _Wagon:
    """One tank wagon inside the train: its equations, liquid and exchanged load."""

    def __init__(self, unit: TankWagonUnit, contact, run: RunSettings, track, buffer_z: float) -> None:
        self.unit, self.slosh, self.run = unit, unit.slosh, run
        self._lazy = None
        p, g = unit.wagon, run.gravity
        self.grade = 0.0 if track is None else track.angle
        fr = self.slosh.wagon_frozen
        self.exchanging = self.slosh.exchanges or run.scheme == "naive"
        w = WagonModel(p, contact, unit.brake, g, Cargo(fr.mass, fr.centroid, fr.inertia), track=track)
        if not (run.scheme == "remainder" or not self.exchanging):
            w = WagonModel(p, contact, unit.brake, g, None, creep_coefficient=w.f_creep, track=track)
        self.w = w
        rest = TankState(cpl.gravity_vector(g, self.grade), np.zeros(3), np.zeros(3))
        self.loads = self.slosh.initialize(rest, 0.0)
        self.ext = cpl.generalized_from_tank_loads(*self._exchanged(self.loads, rest), p.pivot_z, None, p.bogie_arm)
        w.ext = self.ext.copy()
        self.ext_prev = self.ext.copy()
        self.q_eq = w.equilibrium()
        a = np.zeros(N)
        a[L.X], a[L.THC], a[L.THETA_B] = 1.0, buffer_z - p.pivot_z, -0.5 * p.bogie_arm
        self.a, self.b = a, w.Minv @ a
        self.u0 = float(a @ self.q_eq)
        self.refresh()
        mass = w.total_mass * g
        self.coupler = cpl.Coupler("remainder", 1, 1.0, mass, 10.0 * mass, 10.0 * mass * unit.tank_length)
        self.guard = self.coupler.guard

    @property
    def loads(self) -> Loads:
        """The liquid's loads at the last exchange (built on demand from a batched exchange)."""
        if self._lazy is not None:
            self._loads, self._lazy = self._lazy[0].loads(*self._lazy[1:]), None
        return self._loads

    @loads.setter
    def loads(self, value: Loads) -> None:
        self._loads, self._lazy = value, None

    def load_vectors(self) -> tuple[np.ndarray, np.ndarray]:
        """Force and moment (3,) of ``loads``, without building it."""
        return (self._lazy[2], self._lazy[3]) if self._lazy is not None else (self._loads.force, self._loads.moment)

    def refresh(self) -> None:
        """Cache the kernels' arguments (after the load ramp changed)."""
        self.args = self.w.kernel_args()

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        return kernels.rhs(t, y, *self.args)

    def jac(self, t: float, y: np.ndarray) -> np.ndarray:
        return kernels.jac(t, y, *self.args)

    def _exchanged(self, loads: Loads, state: TankState) -> tuple[np.ndarray, np.ndarray]:
        ex = cpl.exchanged_load(self.slosh, loads, state, self.run.scheme)
        return ex.force, ex.moment

    def y0(self, speed: float) -> np.ndarray:
        y = np.zeros(2 * N)
        y[:N] = self.q_eq
        y[N + L.X] = speed
        y[N + L.BETA_W] = speed / self.unit.wagon.r_w
        return y

    def state(self, y: np.ndarray, ydot: np.ndarray) -> TankState:
        p = self.unit.wagon
        return cpl.tank_state_from_wagon(y, ydot, self.run.gravity, p.pivot_z, p.bogie_arm, self.grade)

    def exchange(self, t0: float, dt: float, start: TankState, end: TankState, y: np.ndarray) -> None:
        """Advance the liquid over the step and set the next step's load ramp."""
        loads = self.slosh.advance(TankMotion(t0, dt, start, end))
        self.guard(loads, t0 + dt)
        self.loads = loads
        R = cpl.rotation(y[L.THC], y[L.PHC])
        f, m = self._exchanged(loads, end)
        p = self.unit.wagon
        self.ext_prev, self.ext = self.ext, cpl.generalized_from_tank_loads(f, m, p.pivot_z, R, p.bogie_arm)

    def checkpoint(self) -> dict:
        r = self.w._ramp
        return {"ext": self.ext.copy(), "ext_prev": self.ext_prev.copy(), "wagon_ext": self.w.ext.copy(),
                "ramp": None if r is None else (r[0], r[1], r[2].copy()), "loads": self.loads.to_data(),
                "slosh": copy.deepcopy(self.slosh.checkpoint())}

    def restore(self, c: dict) -> None:
        self.ext, self.ext_prev = np.array(c["ext"], float), np.array(c["ext_prev"], float)
        self.w.ext = np.array(c["wagon_ext"], float)
        r = c["ramp"]
        self.w._ramp = None if r is None else (r[0], r[1], np.array(r[2], float))
        self.loads = Loads.from_data(c["loads"])
        self.slosh.restore(copy.deepcopy(c["slosh"]))
        self.refresh()


class TrainModel:
    """The train (module docstring); the model protocol of ``simulation.Model``.

    ``units``: front to rear, ``TankWagonUnit`` or ``RigidUnit``; ``law``: a coupling law of
    ``train.couplings``; ``buffer_z``: the buffer axis below the tank origin, m (z down);
    ``brake_tau``: build-up time constant of the rigid vehicles' brakes, s.
    """

    mode = "coupled"
    extra_outputs: dict[str, tuple[str, str]] = {}

    def __init__(self, units, law, contact, run: RunSettings, track, buffer_z: float, brake_tau: float,
                 v_reg: float = 0.01) -> None:
        if not units:
            raise ScenarioError("train.vehicles", [], "must list at least one vehicle")
        self.run, self.law, self.track, self.v_reg, self.brake_tau = run, law, track, v_reg, brake_tau
        self.n = len(units)
        self.grade = 0.0 if track is None else track.angle
        self.wagons: list[_Wagon | None] = []
        self.off, size = [], 0
        for u in units:
            wg = _Wagon(u, contact, run, track, buffer_z) if isinstance(u, TankWagonUnit) else None
            self.wagons.append(wg)
            self.off.append(size)
            size += 2 * N if wg is not None else 2
        self.units = list(units)
        self.iz, self.ns = size, law.n_state
        self.size = size + self.ns * (self.n - 1)
        self.f_rigid = self._rigid_brakes()
        self._stack()
        self._pattern = self._blocks = None
        grid = np.meshgrid(N + np.arange(N), np.arange(2 * N), indexing="ij")
        self._blk_rows, self._blk_cols = grid[0].ravel(), grid[1].ravel()
        self._gradients()
        self.y0 = self._initial_state(run.initial_speed)
        self.x0 = np.array([self.y0[o + (0 if w is None else L.X)] for o, w in zip(self.off, self.wagons, strict=True)])
        self._u0 = np.array([self.x0[i] if w is None else w.u0 for i, w in enumerate(self.wagons)])
        i_v = self.off[0] + (N + L.X if self.wagons[0] is not None else 1)
        stop = Event(lambda t, y: y[i_v] - run.stop_speed, direction=-1.0, count=1)
        atol = np.full(self.size, run.atol)
        atol[self.iz:] = 1.0  # coupling states: N
        scheme = run.integrator
        if scheme == "rk4":
            raise ScenarioError("run.integrator", scheme, "a train needs an implicit integrator: 'ros23' or 'radau'")
        kernel = _ros23_blocks(self.rhs, self) if scheme == "ros23" else None
        self.stepper = Stepper(scheme, self.rhs, self.jac, 0.0, self.y0, run.rtol, atol, step_kernel=kernel,
                               events=(stop,), max_steps=200000)
        self.i_v, self.stopped_at_start = i_v, run.initial_speed <= run.stop_speed
        self._setup_batch()
        self._states = self._tank_states(0.0, self.y0)

    # ------------------------------------------------------------------ set-up
    def _rigid_brakes(self) -> np.ndarray:
        """Final brake force of each rigid vehicle (0 for wagons), N."""
        first = next((w for w in self.wagons if w is not None), None)
        out = np.zeros(self.n)
        for i, u in enumerate(self.units):
            if isinstance(u, TankWagonUnit):
                continue
            if u.brake_force is not None:
                out[i] = u.brake_force
            elif first is None:
                raise ScenarioError(f"train.vehicles[{i}].brake_force", None,
                                    "needs a value (N) in a train without tank wagons")
            else:
                out[i] = brk.holding_force(first.w.brake_params, first.w.p.r_w) / first.w.total_mass * u.mass
        return out

    def _stack(self) -> None:
        """The wagons' kernel arguments stacked (one row per wagon) for ``_rhs_all`` / ``_jac_all``."""
        self.iw = [i for i, w in enumerate(self.wagons) if w is not None]
        ws = [self.wagons[i] for i in self.iw]
        self._widx = np.concatenate([self.off[i] + np.arange(2 * N) for i in self.iw]) if ws else np.zeros(0, int)
        self._B = np.array([w.b for w in ws]).reshape(len(ws), N)
        if not ws:
            return
        a = [w.args for w in ws]
        self._kargs = [np.ascontiguousarray(np.array([x[k] for x in a], float)) for k in range(7)] + list(a[0][7:])

    def _restack(self, k: int) -> None:
        """Wagon k's (index among the wagons) changed ramp into the stacked arguments."""
        args = self.wagons[self.iw[k]].args
        for j in (0, 5, 6):
            self._kargs[j][k] = args[j]

    def _gradients(self) -> None:
        """Indices and values of du_i/dy (positions; the same pattern on the speeds) and of each
        vehicle's acceleration response to a unit force."""
        self.gu, self.gv, self.resp = [], [], []
        for o, w, u in zip(self.off, self.wagons, self.units, strict=True):
            if w is None:
                self.gu.append((np.array([o]), np.array([1.0])))
                self.gv.append((np.array([o + 1]), np.array([1.0])))
                self.resp.append((np.array([o + 1]), np.array([1.0 / u.mass])))
                continue
            nz = np.flatnonzero(w.a)
            self.gu.append((o + nz, w.a[nz]))
            self.gv.append((o + N + nz, w.a[nz]))
            self.resp.append((o + N + np.arange(N), w.b.copy()))
        starts = np.cumsum([0] + [len(ix) for ix, _ in self.gu[:-1]])
        self._gather = (np.concatenate([ix for ix, _ in self.gu]), np.concatenate([ix for ix, _ in self.gv]),
                        np.concatenate([v for _, v in self.gu]), starts)

    def _initial_state(self, speed: float) -> np.ndarray:
        y = np.zeros(self.size)
        x = 0.0
        for i, (o, w, u) in enumerate(zip(self.off, self.wagons, self.units, strict=True)):
            if i:
                x -= 0.5 * (self.units[i - 1].length + u.length)
            if w is None:
                y[o:o + 2] = (x, speed)
            else:
                y[o:o + 2 * N] = w.y0(speed)
        y[self.iz:] = self.law.initial_state(self.n - 1).ravel()
        return y

    # ------------------------------------------------------------------ equations
    def _u(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Buffer-point displacement (m) and speed (m/s) of each vehicle."""
        iu, iv, val, starts = self._gather  # u_i = sum_k a_k y[idx_k] over vehicle i's entries
        return np.add.reduceat(y[iu] * val, starts) - self._u0, np.add.reduceat(y[iv] * val, starts)

    def couplings(self, y: np.ndarray):
        """Strokes s (m), rates (m/s) and the law's evaluation (force F, N, tension positive)."""
        u, ud = self._u(y)
        s, sd = u[:-1] - u[1:], ud[:-1] - ud[1:]
        z = y[self.iz:].reshape(self.ns, self.n - 1)
        return s, sd, self.law.evaluate(s, sd, z)

    def _rigid_forces(self, t: float, i: int, v: float) -> tuple[float, float]:
        """Brake + gravity force on rigid vehicle i (N, positive forward) and d/dv."""
        u = self.units[i]
        frac = brk.fill_fraction(t, u.application_time, self.brake_tau, 0.0) if self.brake_tau > 0 else \
            float(t >= u.application_time)
        th = math.tanh(v / self.v_reg)
        fb = self.f_rigid[i] * frac
        g = u.mass * self.run.gravity * math.sin(self.grade)
        return -fb * th - g, -fb * (1.0 - th * th) / self.v_reg

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt of the whole train."""
        _, _, ev = self.couplings(y)
        f = np.concatenate(([0.0], ev.force, [0.0]))
        G = f[:-1] - f[1:]
        out = np.empty_like(y)
        if self.iw:
            D = _rhs_all(t, y[self._widx].reshape(len(self.iw), 2 * N), *self._kargs)
            D[:, N:] += self._B * G[self.iw][:, None]
            out[self._widx] = D.ravel()
        for i, (o, w) in enumerate(zip(self.off, self.wagons, strict=True)):
            if w is None:
                out[o] = y[o + 1]
                out[o + 1] = (G[i] + self._rigid_forces(t, i, float(y[o + 1]))[0]) / self.units[i].mass
        out[self.iz:] = ev.rate.ravel()
        return out

    def jac(self, t: float, y: np.ndarray) -> sparse.csc_matrix:
        """The sparse Jacobian d(rhs)/dy (module docstring), on a pattern fixed at the first call."""
        rows, cols, vals = self._jac_entries(t, y)
        if self._pattern is None:
            key = np.concatenate(cols) * self.size + np.concatenate(rows)
            uniq, inv = np.unique(key, return_inverse=True)
            indptr = np.searchsorted(uniq // self.size, np.arange(self.size + 1))
            self._pattern = (inv, len(uniq), (uniq % self.size).astype(np.int32), indptr.astype(np.int32))
        inv, nnz, indices, indptr = self._pattern
        data = np.bincount(inv, weights=np.concatenate(vals), minlength=nnz)
        return sparse.csc_matrix((data, indices, indptr), shape=(self.size, self.size))

    def jac_blocks(self, t: float, y: np.ndarray) -> tuple[BlockPattern, np.ndarray]:
        """The Jacobian as its block-tridiagonal pattern (blocks: vehicle k with the states of
        coupling k; fixed at the first call) and the values on it."""
        rows, cols, vals = self._jac_entries(t, y)
        if self._blocks is None:
            nc = self.n - 1
            blocks = [np.concatenate((o + np.arange(2 if w is None else 2 * N),
                                      self.iz + np.arange(self.ns) * nc + k if k < nc else np.zeros(0, int)))
                      for k, (o, w) in enumerate(zip(self.off, self.wagons, strict=True))]
            self._blocks = BlockPattern(blocks, np.concatenate(rows), np.concatenate(cols))
        return self._blocks, np.concatenate(vals)

    def _jac_entries(self, t: float, y: np.ndarray) -> tuple[list, list, list]:
        """Rows, columns and values of the Jacobian's entries, always in the same order."""
        _, _, ev = self.couplings(y)
        rows, cols, vals = [], [], []
        if self.iw:
            Jw = _jac_all(t, y[self._widx].reshape(len(self.iw), 2 * N), *self._kargs)
            o = np.array([self.off[i] for i in self.iw])[:, None]
            rows += [(self._blk_rows[None] + o).ravel(), (np.arange(N)[None] + o).ravel()]
            cols += [(self._blk_cols[None] + o).ravel(), (N + np.arange(N)[None] + o).ravel()]
            vals += [Jw.ravel(), np.ones(N * len(self.iw))]
        for i, (o, w) in enumerate(zip(self.off, self.wagons, strict=True)):
            if w is None:
                d = self._rigid_forces(t, i, float(y[o + 1]))[1] / self.units[i].mass
                rows.append(np.array([o, o + 1]))
                cols.append(np.array([o + 1, o + 1]))
                vals.append(np.array([1.0, d]))
        if self.n > 1:
            r, c, j, k, bases = self._coupling_entries()
            b_ds, b_dsd, b_dz = bases
            # rows of accelerations (k = -1): dF_j/dy; rows of state k of coupling j: its rate's
            coef_ds = np.where(k < 0, ev.dF_ds[j], ev.dg_ds[np.maximum(k, 0), j] if self.ns else 0.0)
            coef_dsd = np.where(k < 0, ev.dF_dsd[j], ev.dg_dsd[np.maximum(k, 0), j] if self.ns else 0.0)
            v = coef_ds * b_ds + coef_dsd * b_dsd
            for kk in range(self.ns):  # dz bases: the acceleration rows' dF/dz_kk, the state rows' own dg/dz
                v += np.where(k < 0, ev.dF_dz[kk, j], ev.dg_dz[kk, j] * (k == kk)) * b_dz[kk]
            rows.append(r)
            cols.append(c)
            vals.append(v)
        return rows, cols, vals

    def _coupling_entries(self) -> tuple:
        """The couplings' entries (constant): rows, columns, coupling j and state k (-1: an
        acceleration row) of each, and their basis values in ds/dy, dsd/dy and dz/dy."""
        if getattr(self, "_cpl", None) is not None:
            return self._cpl
        nc, ns = self.n - 1, self.ns
        R, C, Jj, K, Bs, Bsd, Bz = [], [], [], [], [], [], []
        for j in range(nc):
            zi = self.iz + np.arange(ns) * nc + j
            (ga, va), (gb, vb) = self.gu[j], self.gu[j + 1]
            (ha, wa), (hb, wb) = self.gv[j], self.gv[j + 1]
            idx = np.concatenate((ga, gb, ha, hb, zi))
            ds = np.concatenate((va, -vb, np.zeros(len(ha) + len(hb) + ns)))
            dsd = np.concatenate((np.zeros(len(ga) + len(gb)), wa, -wb, np.zeros(ns)))
            dz = [np.concatenate((np.zeros(len(idx) - ns), np.eye(ns)[kk])) for kk in range(ns)]
            for veh, sign in ((j, -1.0), (j + 1, 1.0)):
                ri, rv = self.resp[veh]
                R.append(np.repeat(ri, len(idx)))
                C.append(np.tile(idx, len(ri)))
                Jj.append(np.full(len(ri) * len(idx), j))
                K.append(np.full(len(ri) * len(idx), -1))
                Bs.append(sign * np.outer(rv, ds).ravel())
                Bsd.append(sign * np.outer(rv, dsd).ravel())
                Bz.append([sign * np.outer(rv, d).ravel() for d in dz])
            for kk in range(ns):
                R.append(np.full(len(idx), zi[kk]))
                C.append(idx)
                Jj.append(np.full(len(idx), j))
                K.append(np.full(len(idx), kk))
                Bs.append(ds)
                Bsd.append(dsd)
                Bz.append([d if k2 == kk else np.zeros(len(idx)) for k2, d in enumerate(dz)])
        bz = [np.concatenate([b[kk] for b in Bz]) for kk in range(ns)]
        self._cpl = (np.concatenate(R), np.concatenate(C), np.concatenate(Jj), np.concatenate(K),
                     (np.concatenate(Bs), np.concatenate(Bsd), bz))
        return self._cpl

    # ------------------------------------------------------------------ exchange
    def _setup_batch(self) -> None:
        """Every wagon's pivot height, bogie arm and frozen liquid stacked; the batched exchange
        (``train_exchange.MechanicalBatch``) where the exchanging wagons' slosh models allow it."""
        ws = [self.wagons[i] for i in self.iw]
        self._pz = np.array([w.unit.wagon.pivot_z for w in ws], float)
        self._arm = np.array([w.unit.wagon.bogie_arm for w in ws], float)
        self._frozen = tx.MechanicalBatch._bodies([w.slosh.frozen for w in ws])
        self._xk = np.array([k for k, w in enumerate(ws) if w.exchanging], int)
        self._batch = None
        xs = [ws[k] for k in self._xk]
        if tx.batchable([w.slosh for w in xs], self.run.scheme):
            self._batch = tx.MechanicalBatch([w.slosh for w in xs], self._pz[self._xk], self._arm[self._xk],
                                             self.run.scheme == "naive")
            self._fbound = np.array([w.coupler.force_bound for w in xs])
            self._mbound = np.array([w.coupler.moment_bound for w in xs])

    def _packed_states(self, t: float, y: np.ndarray, ydot: np.ndarray | None = None) -> np.ndarray:
        """Every wagon's tank state packed (wagons, 9: g_eff, omega, alpha; ``train_exchange``)."""
        ydot = self.rhs(t, y) if ydot is None else ydot
        nw = len(self.iw)
        return tx.tank_states(y[self._widx].reshape(nw, 2 * N), ydot[self._widx].reshape(nw, 2 * N),
                              self.run.gravity, self.grade, self._pz, self._arm, L.THETA_B)

    def _tank_states(self, t: float, y: np.ndarray, everyone: bool = False,
                     ydot: np.ndarray | None = None) -> list[TankState | None] | np.ndarray:
        """The tank state of each exchanging wagon (``everyone``: of every wagon; None: a rigid
        vehicle); with the batched exchange the exchanging wagons' packed states."""
        if self._batch is not None and not everyone:
            return self._packed_states(t, y, ydot)[self._xk] if self.iw else np.zeros((0, 9))
        ydot = self.rhs(t, y) if ydot is None else ydot
        return [None if w is None or not (w.exchanging or everyone) else w.state(y[o:o + 2 * N], ydot[o:o + 2 * N])
                for o, w in zip(self.off, self.wagons, strict=True)]

    def _exchange_batch(self, t0: float, dt: float, start: np.ndarray, end: np.ndarray, y: np.ndarray) -> None:
        """``_Wagon.exchange`` of every exchanging wagon in one call (``train_exchange``)."""
        Y = y[self._widx].reshape(len(self.iw), 2 * N)[self._xk]
        F, Mo, C, Q = self._batch.advance(t0, dt, start, end, Y[:, [L.THC, L.PHC]])
        bad = ~(np.all(np.isfinite(F), axis=1) & np.all(np.isfinite(Mo), axis=1))
        bad |= (np.max(np.abs(F), axis=1) > self._fbound) | (np.max(np.abs(Mo), axis=1) > self._mbound)
        for j, k in enumerate(self._xk):
            w = self.wagons[self.iw[k]]
            if bad[j]:
                w.guard(self._batch.loads(j, F[j], Mo[j], C[j]), t0 + dt)
            w.ext_prev, w.ext = w.ext, Q[j]
            w._lazy = (self._batch, j, F[j], Mo[j], C[j])

    @property
    def t(self) -> float:
        return self.stepper.t

    @property
    def y(self) -> np.ndarray:
        return self.stepper.y

    def advance(self, dt: float) -> None:
        """Advance the train and every liquid from t to t + dt."""
        t0, t1 = self.t, self.t + dt
        for k, i in enumerate(self.iw):
            w = self.wagons[i]
            if w.exchanging:
                w.w.set_ext_ramp(t0, t1, w.ext_prev, w.ext)
                w.refresh()
                self._restack(k)
        y = self.stepper.advance_to(t1)
        if not np.all(np.isfinite(y)):
            raise NumericalError("train state became NaN", t1, "lower run.exchange_step")
        start, self._states = self._states, self._tank_states(t1, y)
        if self._batch is not None:
            self._exchange_batch(t0, dt, start, self._states, y)
            return
        for i, (o, w) in enumerate(zip(self.off, self.wagons, strict=True)):
            if w is not None and w.exchanging:
                w.exchange(t0, dt, start[i], self._states[i], y[o:o + 2 * N])

    # ------------------------------------------------------------------ the model protocol
    def events(self) -> dict[str, float | None]:
        """The front vehicle's stop: time (s) and distance (m) at which its speed first fell
        below run.stop_speed (None: not yet)."""
        if self.stopped_at_start:
            return {"stop_time": 0.0, "stop_distance": 0.0}
        st = self.stepper
        if not st.t_events[0]:
            return {"stop_time": None, "stop_distance": None}
        i_x = self.off[0] + (L.X if self.wagons[0] is not None else 0)
        return {"stop_time": st.t_events[0][0], "stop_distance": float(st.y_events[0][0][i_x]) - self.x0[0]}

    def masses(self) -> np.ndarray:
        """Total mass of each vehicle, kg."""
        return np.array([u.mass if w is None else w.w.total_mass for u, w in zip(self.units, self.wagons, strict=True)])

    def info(self) -> dict:
        """Static figures: masses (kg), degrees of freedom, integrator steps, and per vehicle
        the static wheel loads (N, (vehicles, 8); NaN for rigid vehicles)."""
        P0 = np.full((self.n, 8), np.nan)
        for i, w in enumerate(self.wagons):
            if w is not None:
                P0[i] = w.w.wheel_loads(w.q_eq)
        liquid = sum(float(w.slosh.mass) for w in self.wagons if w is not None)
        return {"dof_count": self.size, "liquid_mass_kg": liquid, "total_mass_kg": float(self.masses().sum()),
                "initial_speed_m_s": self.run.initial_speed, "initial_wheel_loads_N": None,
                "wagon_steps": self.stepper.steps, "stop_speed_m_s": self.run.stop_speed, "vehicles": self.n,
                "vehicle_initial_wheel_loads_N": P0}

    def diagnostics(self) -> dict[str, float]:
        """Nothing beyond the train's keys (the slosh models' own figures are per wagon)."""
        return {}

    def sample(self) -> dict:
        """Named outputs now (``outputs.OUTPUTS``): the front vehicle's x, v, a, and per vehicle
        and coupling the train's outputs."""
        t, y = self.t, self.y
        ydot = self.rhs(t, y)
        if self.iw:
            Fr, Mr = tx.rigid_loads_all(self._packed_states(t, y, ydot), *self._frozen)
        s, _, ev = self.couplings(y)
        n = self.n
        x, v, a = np.empty(n), np.empty(n), np.empty(n)
        P = np.full((n, 8), np.nan)
        F, M = np.full((n, 3), np.nan), np.full((n, 3), np.nan)
        kw = {i: k for k, i in enumerate(self.iw)}
        for i, (o, w) in enumerate(zip(self.off, self.wagons, strict=True)):
            k = 0 if w is None else L.X
            vi = 1 if w is None else N + L.X
            x[i], v[i], a[i] = y[o + k] - self.x0[i], y[o + vi], ydot[o + vi]
            if w is None:
                continue
            P[i] = w.w.wheel_loads(y[o:o + N])
            F[i], M[i] = w.load_vectors() if w.exchanging else (Fr[kw[i]], Mr[kw[i]])
        return {"x": float(x[0]), "v": float(v[0]), "a": float(a[0]), "vehicle_x": x, "vehicle_v": v,
                "vehicle_a": a, "vehicle_wheel_load": P, "vehicle_slosh_force": F, "vehicle_slosh_moment": M,
                "coupler_force": np.array(ev.force, float), "coupler_stroke": np.array(s, float)}

    def checkpoint(self) -> dict:
        """The whole state as plain data (numbers, arrays, lists, dicts); with ``radau`` the
        restart continues with a fresh solver (to the tolerance, not bit for bit)."""
        st = self.stepper.state()
        if self.run.integrator == "radau":  # its sparse LU factors are objects, not data: a fresh solver on restart
            st["solver"] = None
        return {"stepper": st, "wagons": [None if w is None else w.checkpoint() for w in self.wagons]}

    def restore(self, c: dict) -> None:
        """Back to a state from ``checkpoint``."""
        self.stepper.restore(c["stepper"])
        for w, cw in zip(self.wagons, c["wagons"], strict=True):
            if w is not None:
                w.restore(cw)
        for k in range(len(self.iw)):
            self._restack(k)
        if self._batch is not None:
            self._batch.pull()
        self._states = self._tank_states(self.t, self.y)
