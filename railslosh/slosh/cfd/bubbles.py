"""Adiabatic bubbles: the gas as connected regions, each at a uniform pressure (slosh.gas).

Every sub-step the gas cells of the pressure solve (not in the liquid mask, open) are
labelled into connected regions (6-connected through open faces). Each region is a bubble
of volume V (the gas of its cells, plus that of the liquid cells beside it: the partly
filled surface cells) at the uniform pressure of an adiabatic (or, with gamma = 1,
isothermal) ideal gas,

    p = K / V^gamma,    K = p0 V0^gamma,

the value the projection takes at the free surface of that bubble (its Dirichlet value,
gauge p - p0). This is the "void with trapped gas" model of Hirt & Nichols' VOF (the
adiabatic bubble model of FLOW-3D): the gas has no inertia and no flow of its own, but a
pocket the liquid closes is compressed and pushes back (the air cushion).

Identity over time: a bubble whose cells all come from one bubble of the last sub-step,
which went on into no other, keeps its K. A split gives each part the parent's pressure, a
merge the mean of the parents' pressures weighted by the gas volume each brings (its volume
shared among its children by the cell overlap): p = sum p_i V_i / sum V_i keeps the gas's
energy sum p_i V_i / (gamma - 1) (K from that pressure and the new volume).

The ullage's account: bubbles smaller than ``v_min`` (pockets of a few cells, numerical) and
the gas in partly filled cells that touch no gas cell (inside the liquid after a breaking
wave, counted in the largest bubble so that the bubbles hold the tank's gas volume) belong
to the largest bubble, the ullage, and are at its pressure: the identity rules above see
them as one bubble of their summed volume. A pocket that grows past ``v_min`` splits off
that account at its pressure; one that shrinks below it merges back (energy mean); a region
with no parent (liquid cells that turned gas away from any gas: stranded gas) comes out of
it. So the gas amount sum p_i^(1/gamma) V_i (the mass of an isentropic gas) is kept while gas
moves between the ullage and the small pockets. (Before, a small pocket held its own
pressure and took its volume from the ullage without its gas: each pocket that opened
compressed the ullage, which ratcheted up to +5 kPa by 6 s at 95 %, 6,000 cells, and fed
pockets ringing at +-20 kPa: 4.50 m_f a; now 3.31, the void's 3.34.) The time step is kept
below the gas springs' limit (``dt_max``).

A single ullage in a closed tank keeps its volume (the liquid's is conserved to 1e-10), so
its pressure stays p0 and the model is the void model there.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def label_gas(
    cc: np.ndarray, vol: np.ndarray, ax: np.ndarray, ay: np.ndarray, az: np.ndarray, lab: np.ndarray,
    stack: np.ndarray,
) -> int:
    """lab = 1..n on the gas cells (cc = 0, vol > 0), one label per region connected through
    open faces, 0 elsewhere; returns n. stack (nx ny nz,) int64 is scratch."""
    nx, ny, nz = cc.shape
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                lab[i, j, k] = 0
    n = 0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                if cc[i, j, k] or vol[i, j, k] <= 0.0 or lab[i, j, k] != 0:
                    continue
                n += 1
                lab[i, j, k] = n
                stack[0] = (i * ny + j) * nz + k
                top = 1
                while top > 0:
                    top -= 1
                    q = stack[top]
                    c = q % nz
                    b = (q // nz) % ny
                    a = q // (ny * nz)
                    for e in range(6):
                        a2, b2, c2 = a, b, c
                        if e == 0:
                            a2 -= 1
                            ok = a > 0 and ax[a, b, c] > 0.0
                        elif e == 1:
                            a2 += 1
                            ok = a < nx - 1 and ax[a + 1, b, c] > 0.0
                        elif e == 2:
                            b2 -= 1
                            ok = b > 0 and ay[a, b, c] > 0.0
                        elif e == 3:
                            b2 += 1
                            ok = b < ny - 1 and ay[a, b + 1, c] > 0.0
                        elif e == 4:
                            c2 -= 1
                            ok = c > 0 and az[a, b, c] > 0.0
                        else:
                            c2 += 1
                            ok = c < nz - 1 and az[a, b, c + 1] > 0.0
                        if not ok or cc[a2, b2, c2] or vol[a2, b2, c2] <= 0.0 or lab[a2, b2, c2] != 0:
                            continue
                        lab[a2, b2, c2] = n
                        stack[top] = (a2 * ny + b2) * nz + c2
                        top += 1
    return n


@njit(cache=True)
def gas_volumes(
    f: np.ndarray, vol: np.ndarray, cc: np.ndarray, lab: np.ndarray, ax: np.ndarray, ay: np.ndarray,
    az: np.ndarray, V: np.ndarray, S: np.ndarray,
) -> None:
    """V[b] = sum (1 - f) vol over bubble b's cells and the liquid cells beside it (each to
    the first bubble found across an open face), in cell volumes; S[b] = the open face
    fractions between b and the liquid cells (its free surface, in cell faces); V, S (n + 1,)."""
    nx, ny, nz = f.shape
    V[:] = 0.0
    S[:] = 0.0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                if cc[i, j, k]:
                    if i > 0 and lab[i - 1, j, k] > 0:
                        S[lab[i - 1, j, k]] += ax[i, j, k]
                    if i < nx - 1 and lab[i + 1, j, k] > 0:
                        S[lab[i + 1, j, k]] += ax[i + 1, j, k]
                    if j > 0 and lab[i, j - 1, k] > 0:
                        S[lab[i, j - 1, k]] += ay[i, j, k]
                    if j < ny - 1 and lab[i, j + 1, k] > 0:
                        S[lab[i, j + 1, k]] += ay[i, j + 1, k]
                    if k > 0 and lab[i, j, k - 1] > 0:
                        S[lab[i, j, k - 1]] += az[i, j, k]
                    if k < nz - 1 and lab[i, j, k + 1] > 0:
                        S[lab[i, j, k + 1]] += az[i, j, k + 1]
                g = (1.0 - f[i, j, k]) * vol[i, j, k]
                if g <= 0.0:
                    continue
                b = lab[i, j, k]
                if b == 0 and cc[i, j, k]:
                    if i > 0 and ax[i, j, k] > 0.0 and lab[i - 1, j, k] > 0:
                        b = lab[i - 1, j, k]
                    elif i < nx - 1 and ax[i + 1, j, k] > 0.0 and lab[i + 1, j, k] > 0:
                        b = lab[i + 1, j, k]
                    elif j > 0 and ay[i, j, k] > 0.0 and lab[i, j - 1, k] > 0:
                        b = lab[i, j - 1, k]
                    elif j < ny - 1 and ay[i, j + 1, k] > 0.0 and lab[i, j + 1, k] > 0:
                        b = lab[i, j + 1, k]
                    elif k > 0 and az[i, j, k] > 0.0 and lab[i, j, k - 1] > 0:
                        b = lab[i, j, k - 1]
                    elif k < nz - 1 and az[i, j, k + 1] > 0.0 and lab[i, j, k + 1] > 0:
                        b = lab[i, j, k + 1]
                if b > 0:
                    V[b] += g


@njit(cache=True)
def fill_gauge(lab: np.ndarray, pb: np.ndarray, pg: np.ndarray) -> None:
    """pg = pb[lab] on the gas cells (gauge bubble pressure, Pa), 0 elsewhere."""
    nx, ny, nz = lab.shape
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                b = lab[i, j, k]
                pg[i, j, k] = pb[b] if b > 0 else 0.0


class Bubbles:
    """Labels, volumes and pressures of the gas bubbles (module doc); ``pg`` is the gauge
    pressure on the gas cells for the projection."""

    def __init__(self, shape: tuple[int, int, int], p0: float, gamma: float, v_min: float,
                 total: float = 0.0) -> None:
        self.p0, self.gamma, self.v_min = float(p0), float(gamma), float(v_min)
        self.lab = np.zeros(shape, np.int64)
        self.prev = np.zeros(shape, np.int64)
        self.stack = np.zeros(int(np.prod(shape)), np.int64)
        self.pg = np.zeros(shape)
        self.K = np.zeros(1)  # per label (index 0 unused)
        self.V = np.zeros(1)  # m^3, whole tank
        self.started = False
        self.dt_max = np.inf  # the gas springs' time-step limit (see update)
        self.total = float(total)  # gas volume of the tank, m^3 (open volume - liquid volume)
        self.member = np.zeros(1, bool)  # per label: in the ullage's account (the ullage, passive pockets)
        self.ullage = 0  # label of the largest bubble

    def pressures(self) -> np.ndarray:
        """Absolute pressure of each bubble (index 0 unused), Pa."""
        p = np.full(self.K.shape, self.p0)
        p[1:] = self.K[1:] / np.maximum(self.V[1:], 1e-300) ** self.gamma
        return p

    @property
    def accounts(self) -> int:
        """Number of distinct bubble pressures: the ullage's account and each live pocket."""
        return int((~self.member[1:]).sum()) + (1 if self.ullage > 0 else 0)

    def update(self, f: np.ndarray, vol: np.ndarray, cc: np.ndarray, fr: tuple, scale: float, rho: float = 1000.0,
               h: float = 1.0) -> None:
        """Relabel after a new liquid mask cc and set the bubble pressures; ``scale`` turns cell
        volumes into m^3 of the whole tank.

        Also sets ``dt_max``, the explicit gas springs' limit: a bubble of volume V and free
        surface A (cell faces) on a liquid layer of one cell (mass rho A h) has
        omega^2 = gamma p A / (rho V h); dt_max = 1 / omega over the bubbles that can change
        their volume on their own (the live ones and the ullage, when there are two or more)."""
        self.prev, self.lab = self.lab, self.prev
        p_old = self.pressures()
        n = label_gas(cc, vol, *fr, self.lab, self.stack)
        V = np.zeros(n + 1)
        S = np.zeros(n + 1)
        gas_volumes(f, vol, cc, self.lab, *fr, V, S)
        V *= scale
        if n > 0 and self.total > 0.0:
            # gas the labelling misses (partly filled cells inside the liquid, e.g. after a
            # breaking wave) goes to the largest bubble, the ullage: the sum is the tank's gas
            V[1 + int(np.argmax(V[1:]))] += max(self.total - V[1:].sum(), 0.0)
        g = self.gamma
        u = 1 + int(np.argmax(V[1:])) if n > 0 else 0
        member = V < self.v_min  # passive: part of the ullage's account (module doc)
        member[u] = True
        member[0] = False
        if not self.started:
            p = np.full(n + 1, self.p0)
            self.started = True
        else:
            p = self._inherit(n, V, p_old, member, u)
        K = p * V**g
        self.K, self.V, self.member, self.ullage = K, V, member, u
        p_abs = self.pressures()
        live = ~member
        live[u] = n > 0
        live[0] = False
        self.dt_max = np.inf
        if live.sum() >= 2:
            area = S[live] * h * h * scale / h**3  # m^2 of the whole tank (scale: cell volume x halves)
            om2 = g * p_abs[live] * area / (rho * V[live] * h)
            self.dt_max = float(1.0 / np.sqrt(om2.max())) if om2.max() > 0 else np.inf
        pb = p_abs - self.p0
        pb[0] = 0.0
        fill_gauge(self.lab, pb, self.pg)

    def _inherit(self, n: int, V: np.ndarray, p_old: np.ndarray, member: np.ndarray, u: int) -> np.ndarray:
        """The new bubbles' pressures from their parents: the overlaps of the new and the last
        labels, the ullage and its passive members (``member``) taken as one account."""
        g = self.gamma
        m = len(p_old)
        u_old = self.ullage if 0 < self.ullage < m else 0
        map_old = np.arange(m)
        map_old[self.member[:m] if len(self.member) >= m else np.zeros(m, bool)] = u_old
        map_new = np.arange(n + 1)
        map_new[member] = u
        V_old = np.bincount(map_old, weights=self.V, minlength=m)  # the account's volume at u_old
        V_new = np.bincount(map_new, weights=V, minlength=n + 1)
        K_old = p_old * V_old**g
        both = (self.lab > 0) & (self.prev > 0)
        new, old = map_new[self.lab[both]], map_old[self.prev[both]]
        pairs, cnt = np.unique(new * m + old, return_counts=True)
        pn, po = pairs // m, pairs % m
        parents = np.bincount(pn, minlength=n + 1)
        children = np.bincount(po, minlength=m)
        # no parent: gas that was stranded in partly filled cells, which the volumes count in
        # the ullage's account; it comes out of that account at its pressure (a split of it)
        orphan = (parents == 0) & (map_new == np.arange(n + 1))
        orphan[0] = False
        if orphan.any() and u_old > 0:
            children[u_old] += int(orphan.sum())
        # a merge: the mean weighted by the gas volume each parent brings (its volume shared
        # among its children by the overlap), p = sum p_i V_i / sum V_i, the gas's energy
        share = cnt / np.bincount(po, weights=cnt, minlength=m)[po]
        vw = share * V_old[po]
        w = np.bincount(pn, weights=vw, minlength=n + 1)
        pw = np.bincount(pn, weights=vw * p_old[po], minlength=n + 1)
        p = np.where(w > 0, pw / np.maximum(w, 1e-300), self.p0)
        if u_old > 0:
            p[orphan] = p_old[u_old]
        # one parent that went on into this bubble only: the same gas, keep its K
        single = (parents[pn] == 1) & (children[po] == 1)
        p[pn[single]] = K_old[po[single]] / np.maximum(V_new[pn[single]], 1e-300) ** g
        p[0] = self.p0
        return p[map_new]

    def checkpoint(self) -> dict:
        """A copy of the state."""
        return {"lab": self.lab.copy(), "K": self.K.copy(), "V": self.V.copy(), "started": self.started,
                "member": self.member.copy(), "ullage": self.ullage}

    def restore(self, saved: dict) -> None:
        """Back to :meth:`checkpoint`."""
        self.lab[:] = saved["lab"]
        self.K, self.V, self.started = saved["K"].copy(), saved["V"].copy(), saved["started"]
        self.ullage = int(saved.get("ullage", 1 + int(np.argmax(self.V[1:])) if len(self.V) > 1 else 0))
        if "member" in saved:
            self.member = saved["member"].copy()
        else:  # a checkpoint from before the ullage's account
            self.member = self.V < self.v_min
            self.member[self.ullage] = self.ullage > 0
            self.member[0] = False
        pb = self.pressures() - self.p0
        pb[0] = 0.0
        fill_gauge(self.lab, pb, self.pg)
