"""Numba kernel of the wagon's right-hand side (arrays and scalars only).

The same pointwise laws as ``contact.py`` / ``brake.py`` (Hertz, regularised creepage,
linear or Shen-Hedrick-Elkins creep, tanh friction brake), fused into one loop-free pass so
that the implicit integrator's many right-hand-side calls cost microseconds, not the ~100 us
of the numpy version. ``tests/test_wagon.py`` checks it against the numpy path.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def rhs_kernel(q, v, Qg, Ktot, C, Minv, ext, zw, phw, bw, l_p, C_H, r_w, f_creep, v_reg,
               saturating, mu, t_cmd, omega0, out):
    """out[:n] = v, out[n:] = Minv @ Q(q, v) (see ``WagonModel.forces``)."""
    n = q.shape[0]
    Q = Qg - Ktot @ q - C @ v + ext
    s = math.sqrt(v[0] * v[0] + v_reg * v_reg)
    total_creep = 0.0
    for j in range(zw.shape[0]):
        z = q[zw[j]]
        ph = q[phw[j]]
        dl = z - l_p * ph
        dr = z + l_p * ph
        Pl = C_H * dl * math.sqrt(dl) if dl > 0.0 else 0.0
        Pr = C_H * dr * math.sqrt(dr) if dr > 0.0 else 0.0
        Q[zw[j]] -= Pl + Pr
        Q[phw[j]] -= l_p * (Pr - Pl)
        xi = (v[0] - r_w * v[bw[j]]) / s
        lin = -f_creep * xi
        if saturating:
            Fs = 0.0
            for P in (Pl, Pr):
                mn = max(mu * P, 1e-9)
                u = min(abs(lin) / mn, 3.0)
                Fs += math.copysign(mn * (u - u * u / 3.0 + u * u * u / 27.0), lin)
        else:
            Fs = 2.0 * lin
        total_creep += Fs
        Q[bw[j]] -= r_w * Fs + t_cmd * math.tanh(v[bw[j]] / omega0)
    Q[0] += total_creep
    out[:n] = v
    out[n:] = Minv @ Q
    return out


def warm_up() -> None:
    """Compile (or load from cache) the kernel once."""
    n = 22
    z = np.zeros(n)
    eye = np.eye(n)
    idx = np.array([10, 13, 16, 19])
    rhs_kernel(z, z, z, eye, eye, eye, z, idx, idx + 1, idx + 2, 0.8, 1e9, 0.5, 1e7, 0.01,
               False, 0.3, 0.0, 1e-3, np.zeros(2 * n))
