"""Direct solve of a block-tridiagonal system, the train's I - h d J (docs/train.md).

Kinematic rows first: where row q of J is dq/dt = v (its one entry, J[q, v] = 1), the row
q of A = I + s J reads x_q + s x_v = r_q, so x_q = r_q - s x_v is put into every other row
(A[r, q] x_q -> A[r, q] r_q on the right, -s A[r, q] on column v): the reduced system in the
velocities (and the other unknowns) has half the size, exactly (the usual reduction of the
linear algebra of an implicit step for a second-order system; Hairer & Wanner, Solving
Ordinary Differential Equations II).

The reduced unknowns are grouped into blocks (a train: vehicle k and the states of coupling k,
which joins vehicles k and k + 1), so that every entry lies in a diagonal block D_k or in a
neighbour's L_k (block row k, column k - 1) or U_k (row k, column k + 1). Block elimination
(the block Thomas algorithm; Golub & Van Loan, Matrix Computations, block tridiagonal systems):

    D'_0 = D_0,   D'_k = D_k - L_k X_{k-1},   X_k = D'_k^-1 U_k,
    z_k = D'_k^-1 (r_k - L_k z_{k-1}),   x_k = z_k - X_k x_{k+1}   (k from the last back).

A coupling reaches its neighbour only through a few columns (the buffer-point speed, the
coupling's own states), so U_k and X_k have only a few non-zero columns (``ucols``): a step
costs one dense LU of each diagonal block (partial pivoting) plus a few block solves, O(N) in
the train length, on a pattern fixed once (``BlockPattern``). Blocks are padded to one size
with identity rows.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..wagon.kernels import lu_factor, lu_solve


class BlockPattern:
    """The fixed pattern of I + s J: ``blocks`` the global indices of each block's unknowns
    (in order), ``rows``, ``cols`` the entries of J (COO, duplicates summed), ``kinematic``
    the (position, velocity) index pairs whose position row is J[q, v] alone."""

    def __init__(self, blocks: list[np.ndarray], rows: np.ndarray, cols: np.ndarray,
                 kinematic: tuple[np.ndarray, np.ndarray] = (np.zeros(0, int), np.zeros(0, int))) -> None:
        q, v = (np.asarray(a, int) for a in kinematic)
        size = sum(len(b) for b in blocks)
        vel = np.full(size, -1)
        vel[q] = v
        kin = np.full(size, -1)  # the entry (q, v) of each position q
        for e in np.flatnonzero(vel[rows] >= 0):
            if cols[e] != vel[rows[e]] or kin[rows[e]] >= 0:
                raise ValueError("a kinematic row has an entry other than its velocity")
            kin[rows[e]] = e
        if np.any(kin[q] < 0):
            raise ValueError("a kinematic row has no entry")
        keep = [b[vel[b] < 0] for b in blocks]  # the reduced unknowns
        nb, m = len(blocks), max(len(b) for b in keep)
        blk, loc, perm = np.full(size, -1), np.full(size, -1), np.full(nb * m, -1)
        for k, b in enumerate(keep):
            blk[b], loc[b] = k, np.arange(len(b))
            perm[k * m:k * m + len(b)] = b
        if np.any(blk[vel < 0] < 0) or sum(len(b) for b in blocks) != len(np.unique(np.concatenate(blocks))):
            raise ValueError("the blocks must cover every unknown once")
        other = vel[rows] < 0
        qcol = vel[cols] >= 0
        c_red = np.where(qcol, vel[cols], cols)  # an entry in a position column moves to its velocity
        kr, kc = blk[rows], blk[c_red]
        if np.any(other & (np.abs(kc - kr) > 1)):
            raise ValueError("the pattern is not block tridiagonal")
        part = kc - kr + 1  # 0: L, 1: D, 2: U
        self.nb, self.m, self.size = nb, m, size
        self.index = np.where(other, ((part * nb + kr) * m + loc[rows]) * m + loc[c_red], -1)
        self.via = np.where(other & qcol, kin[np.where(qcol, cols, 0)], -1)  # the kinematic entry it goes through
        # A[:, q] in blocks too (3, nb, m, mq), for the right-hand side's r - A[:, q] r_q
        qs = [b[vel[b] >= 0] for b in blocks]
        mq = max(1, max(len(b) for b in qs))
        qblk, qloc, self.qperm = np.full(size, -1), np.full(size, -1), np.full(nb * mq, -1)
        for k, b in enumerate(qs):
            qblk[b], qloc[b] = k, np.arange(len(b))
            self.qperm[k * mq:k * mq + len(b)] = b
        pq = qblk[cols] - kr + 1
        self.qindex = np.where(other & qcol, ((pq * nb + kr) * m + loc[rows]) * mq + qloc[cols], -1)
        self.mq = mq
        plain, inq = np.flatnonzero(other & ~qcol), np.flatnonzero(other & qcol)
        self.plain = (plain, self.index[plain])  # entries in velocity (and state) columns: (entry, slot)
        self.inq = (inq, self.index[inq], self.via[inq], self.qindex[inq])  # in position columns
        self.q, self.v, self.kin_e = q, v, kin[q]
        pad = np.flatnonzero(perm < 0)
        self.diag = np.concatenate([(nb + k) * m * m + np.arange(len(b)) * (m + 1) for k, b in enumerate(keep)])
        self.pad_diag = (nb + pad // m) * m * m + (pad % m) * (m + 1)
        self.pos, self.glob = np.flatnonzero(perm >= 0), perm[perm >= 0]
        self.qpos, self.qglob = np.flatnonzero(self.qperm >= 0), self.qperm[self.qperm >= 0]
        self.ucols, self.nu = _columns(other & (part == 2), kr, loc[c_red], nb)
        self.lcols, self.nl = _columns(other & (part == 0), kr, loc[c_red], nb)
        qc = [_columns(other & qcol & (pq == p), kr, qloc[cols], nb) for p in range(3)]
        w = max(c.shape[1] for c, _ in qc)
        self.qcols = np.zeros((3, nb, w), np.int64)
        for p, (c, _) in enumerate(qc):
            self.qcols[p, :, :c.shape[1]] = c
        self.nq = np.array([n for _, n in qc])

    def factor(self, values: np.ndarray, s: float) -> tuple:
        """The factors of I + s J, J with ``values`` on the pattern."""
        nb, m = self.nb, self.m
        buf, bq = _assemble(*self.plain, *self.inq, values, s, self.diag, self.pad_diag,
                            3 * nb * m * m, 3 * nb * m * self.mq)
        A = buf.reshape(3, nb, m, m)
        piv, X = _factor(A, self.ucols, self.nu, self.lcols, self.nl)
        return A, piv, X, bq.reshape(3, nb, m, self.mq), s * values[self.kin_e]

    def solve(self, fac: tuple, r: np.ndarray) -> np.ndarray:
        """x of (I + s J) x = r with the factors of ``factor``."""
        A, piv, X, Aq, sj = fac
        b = np.zeros(self.nb * self.m)
        b[self.pos] = r[self.glob]
        rq = np.zeros(self.nb * self.mq)
        rq[self.qpos] = r[self.qglob]
        z = _solve(A, piv, X, self.ucols, self.nu, self.lcols, self.nl, b.reshape(self.nb, self.m), Aq,
                   rq.reshape(self.nb, self.mq), self.qcols, self.nq)
        x = np.empty(self.size)
        x[self.glob] = z.ravel()[self.pos]
        x[self.q] = r[self.q] - sj * x[self.v]
        return x


def _columns(mask: np.ndarray, block: np.ndarray, col: np.ndarray, nb: int) -> tuple[np.ndarray, np.ndarray]:
    """The distinct columns ``col`` of the entries in ``mask`` per block row: (nb, most) padded
    with 0, and their counts."""
    cs = [np.unique(col[mask & (block == k)]) for k in range(nb)]
    n = np.array([len(c) for c in cs], np.int64)
    out = np.zeros((nb, max(1, int(n.max(initial=0)))), np.int64)
    for k, c in enumerate(cs):
        out[k, :len(c)] = c
    return out, n


@njit(cache=True)
def _assemble(pe, pidx, qe, qidx, via, qslot, values, s, diag, pad_diag, n, nq):
    """The reduced blocks' buffer of I + s J (duplicates summed; module docstring) and that of
    its position columns s J[:, q]: ``pe`` / ``pidx`` the entries in other columns and their
    slots, ``qe`` the entries in position columns, their slots in the reduced matrix (``qidx``,
    through the kinematic entry ``via``) and in the position blocks (``qslot``)."""
    buf, bq = np.zeros(n), np.zeros(nq)
    for i in range(pe.size):
        buf[pidx[i]] += s * values[pe[i]]
    for i in range(qe.size):
        a = s * values[qe[i]]
        buf[qidx[i]] -= s * values[via[i]] * a
        bq[qslot[i]] += a
    for e in range(diag.size):
        buf[diag[e]] += 1.0
    for e in range(pad_diag.size):
        buf[pad_diag[e]] = 1.0
    return buf, bq


@njit(cache=True)
def _factor(A, ucols, nu, lcols, nl):
    """Block elimination in place: A[1, k] becomes the LU of D'_k; X_k = D'_k^-1 U_k on its
    non-zero columns (module docstring)."""
    nb, m = A.shape[1], A.shape[2]
    piv = np.empty((nb, m), np.int64)
    X = np.zeros((nb, m, m))
    for k in range(nb):
        D = A[1, k]
        if k > 0:
            Lk = A[0, k]
            for q in range(nu[k - 1]):
                c = ucols[k - 1, q]
                for i in range(m):
                    acc = 0.0
                    for t in range(nl[k]):
                        j = lcols[k, t]
                        acc += Lk[i, j] * X[k - 1, j, c]
                    D[i, c] -= acc
        piv[k] = lu_factor(D)
        for q in range(nu[k]):
            c = ucols[k, q]
            X[k, :, c] = lu_solve(D, piv[k], np.ascontiguousarray(A[2, k, :, c]))
    return piv, X


@njit(cache=True)
def _solve(A, piv, X, ucols, nu, lcols, nl, b, Aq, rq, qcols, nq):
    """The reduced right-hand side b - A[:, q] r_q, forward elimination and back substitution
    with the factors of ``_factor`` (only the non-zero columns of L_k and A[:, q])."""
    nb, m = b.shape
    z = np.empty((nb, m))
    for k in range(nb):
        r = b[k].copy()
        for p in range(3):
            kq = k + p - 1
            if 0 <= kq < nb:
                for t in range(nq[p, k]):
                    j = qcols[p, k, t]
                    x = rq[kq, j]
                    for i in range(m):
                        r[i] -= Aq[p, k, i, j] * x
        if k > 0:
            for t in range(nl[k]):
                j = lcols[k, t]
                x = z[k - 1, j]
                for i in range(m):
                    r[i] -= A[0, k, i, j] * x
        z[k] = lu_solve(A[1, k], piv[k], r)
    for k in range(nb - 2, -1, -1):
        for q in range(nu[k]):
            c = ucols[k, q]
            xc = z[k + 1, c]
            for i in range(m):
                z[k, i] -= X[k, i, c] * xc
    return z
