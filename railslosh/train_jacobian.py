"""The train's Jacobian (``train_model``, docs/train.md) and its Rosenbrock step.

The Jacobian is sparse: each wagon's dense 44 x 44 block (``kernels.jac``) on the diagonal, the
couplings' rank-one blocks b_i (dF_j/dy) off it (b_i = M_i^-1 a_i) and the rows of the
couplings' states; its entries come in a fixed order on a fixed pattern. ``ros23`` solves
I - h d J by block elimination (``train.blocksolve``; a block: vehicle k with the states of
coupling k), so a step costs O(N); scipy's Radau takes the sparse matrix (``jac``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy import sparse
from scipy.sparse.linalg import splu

from .train.blocksolve import BlockPattern
from .train_wagon import _jac_all
from .wagon import layout as L

N = L.N_DOF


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
def _coupling_values(j, k, b_ds, b_dsd, b_dz, dF_ds, dF_dsd, dF_dz, dg_ds, dg_dsd, dg_dz):
    """The couplings' Jacobian entries: on an acceleration row (k = -1) of coupling j
    dF_j/ds b_ds + dF_j/dsd b_dsd + sum_kk dF_j/dz_kk b_dz[kk]; on the row of its state k the
    same with the rate g_k (its own dg_k/dz_k alone: the laws' states are diagonal)."""
    out = np.empty(j.size)
    for e in range(j.size):
        c, kk = j[e], k[e]
        if kk < 0:
            v = dF_ds[c] * b_ds[e] + dF_dsd[c] * b_dsd[e]
            for q in range(b_dz.shape[0]):
                v += dF_dz[q, c] * b_dz[q, e]
        else:
            v = dg_ds[kk, c] * b_ds[e] + dg_dsd[kk, c] * b_dsd[e] + dg_dz[kk, c] * b_dz[kk, e]
        out[e] = v
    return out


class TrainJacobian:
    """The Jacobian of ``TrainModel`` (a mixin: it reads the offsets, gradient maps, stacked
    kernel arguments and coupling law that ``TrainModel.__init__`` sets up)."""

    def jac(self, t: float, y: np.ndarray) -> sparse.csc_matrix:
        """The sparse Jacobian d(rhs)/dy (module docstring), on a pattern fixed at the first call."""
        vals = self._jac_values(t, y)
        if self._pattern is None:
            rows, cols = self._jac_rows_cols()
            key = cols * self.size + rows
            uniq, inv = np.unique(key, return_inverse=True)
            indptr = np.searchsorted(uniq // self.size, np.arange(self.size + 1))
            self._pattern = (inv, len(uniq), (uniq % self.size).astype(np.int32), indptr.astype(np.int32))
        inv, nnz, indices, indptr = self._pattern
        data = np.bincount(inv, weights=vals, minlength=nnz)
        return sparse.csc_matrix((data, indices, indptr), shape=(self.size, self.size))

    def jac_blocks(self, t: float, y: np.ndarray) -> tuple[BlockPattern, np.ndarray]:
        """The Jacobian as its block-tridiagonal pattern (blocks: vehicle k with the states of
        coupling k; the position rows dq/dt = v kinematic; fixed at the first call) and the
        values on it."""
        vals = self._jac_values(t, y)
        if self._blocks is None:
            nc = self.n - 1
            blocks = [np.concatenate((o + np.arange(2 if w is None else 2 * N),
                                      self.iz + np.arange(self.ns) * nc + k if k < nc else np.zeros(0, int)))
                      for k, (o, w) in enumerate(zip(self.off, self.wagons, strict=True))]
            nq = [1 if w is None else N for w in self.wagons]
            q = np.concatenate([o + np.arange(k) for o, k in zip(self.off, nq, strict=True)])
            v = np.concatenate([o + k + np.arange(k) for o, k in zip(self.off, nq, strict=True)])
            lq = self.liquid
            if lq is not None:  # each implicit wagon's oscillators in its vehicle's block
                for j, k in enumerate(lq.rows):
                    i = self.iw[int(k)]
                    blocks[i] = np.concatenate((blocks[i], lq.indices(j)))
                lq_q, lq_v = lq.kinematic()
                q, v = np.concatenate((q, lq_q)), np.concatenate((v, lq_v))
            self._blocks = BlockPattern(blocks, *self._jac_rows_cols(), (q, v))
        return self._blocks, vals

    def _jac_rows_cols(self) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns of the Jacobian's entries, in the order of ``_jac_values`` (constant)."""
        if getattr(self, "_rc", None) is not None:
            return self._rc
        rows, cols = [], []
        if self.iw:
            o = np.array([self.off[i] for i in self.iw])[:, None]
            rows += [(self._blk_rows[None] + o).ravel(), (np.arange(N)[None] + o).ravel()]
            cols += [(self._blk_cols[None] + o).ravel(), (N + np.arange(N)[None] + o).ravel()]
        for o, w in zip(self.off, self.wagons, strict=True):
            if w is None:
                rows.append(np.array([o, o + 1]))
                cols.append(np.array([o + 1, o + 1]))
        if self.n > 1:
            r, c = self._coupling_entries()[:2]
            rows.append(r)
            cols.append(c)
        if self.liquid is not None:
            r, c = self.liquid.jac_pattern([self.off[self.iw[int(k)]] for k in self.liquid.rows])
            rows.append(r)
            cols.append(c)
        self._rc = (np.concatenate(rows), np.concatenate(cols))
        return self._rc

    def _jac_values(self, t: float, y: np.ndarray) -> np.ndarray:
        """Values of the Jacobian's entries (``_jac_rows_cols``)."""
        _, _, ev = self.couplings(y)
        vals = []
        if self.iw:
            Jw = _jac_all(t, y[self._wsel].reshape(len(self.iw), 2 * N), *self._kargs)
            vals += [Jw.ravel(), np.ones(N * len(self.iw))]
        for i, (o, w) in enumerate(zip(self.off, self.wagons, strict=True)):
            if w is None:
                d = self._rigid_forces(t, i, float(y[o + 1]))[1] / self.units[i].inertia
                vals.append(np.array([1.0, d]))
        if self.n > 1:
            _, _, j, k, bases = self._coupling_entries()
            nc = self.n - 1
            z = [np.ascontiguousarray(a, float).reshape(self.ns, nc) for a in (ev.dF_dz, ev.dg_ds, ev.dg_dsd, ev.dg_dz)]
            vals.append(_coupling_values(j, k, *bases, np.ascontiguousarray(ev.dF_ds, float),
                                         np.ascontiguousarray(ev.dF_dsd, float), *z))
        if self.liquid is not None:
            Y = y[self._wsel].reshape(len(self.iw), 2 * N)
            vals.append(self.liquid.jac_values(Y, self._kargs[4], self._liquid_grades(Y)))
        return np.concatenate(vals)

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
        bz = np.array(bz, float).reshape(ns, sum(len(r) for r in R))
        self._cpl = (np.concatenate(R), np.concatenate(C), np.concatenate(Jj), np.concatenate(K),
                     (np.concatenate(Bs), np.concatenate(Bsd), bz))
        return self._cpl
