"""Numba kernels of the mechanical analogue (``mechanical.py``): arrays and scalars only.

``substeps`` advances every under-damped oscillator

    d'' + 2 zeta w d' + w^2 d = f(t),   f = e . (g_eff - alpha x p) = g_eff[axis] - alpha . (p x e),
    w^2 = lam g_eff,z

exactly over ``nsub`` sub-steps of one exchange step (f: the effective gravity less the tank's
angular acceleration at the mass's point p, linear in time between the step's ends; w frozen at
each sub-step's midpoint): with the particular solution
d_p = A + B tau (B = f'/w^2, A = (f0 - 2 zeta w B)/w^2) the homogeneous rest u = d - d_p is
the damped free oscillation, u(h) = e^(-zeta w h) [(cos w_d h + zeta w/w_d sin w_d h) u0 +
sin w_d h / w_d u0'] (w_d = w sqrt(1 - zeta^2)). ``mechanical.MechanicalModel`` falls back to
its general (over-damped, w^2 <= 0) step where these conditions do not hold.

``loads`` is the oscillators' share of the force and moment on the tank (module doc of
``mechanical.py``): dF = -sum m d'' e, dM = sum m [d e x g_eff - (p x e) d''].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def n_substeps(dt, lam_max, gz0, gz1):
    """Sub-steps per exchange step: 16 per period of the fastest mode, at least 1."""
    w2max = lam_max * max(gz0, gz1, 1e-12)
    return max(1, math.ceil(dt * math.sqrt(w2max) / (2 * math.pi) * 16))


@njit(cache=True)
def forcing(g, alpha, axis, arm, n):
    """f_n = g_eff[axis_n] - alpha . arm_n, m/s^2 (module doc): the tank's acceleration at the
    sloshing mass's point along its axis, arm_n = p_n x e_n, as the moment -m_n d_n'' (p_n x e_n)
    it returns to the tank requires (without it the analogue does work on the car body's pitch
    that it never takes back: docs/slosh-models.md); arm_n's roll entry is zero for the
    transverse masses of a tank of revolution about x, whose liquid the roll does not move."""
    return g[axis[n]] - (alpha[0] * arm[n, 0] + alpha[1] * arm[n, 1] + alpha[2] * arm[n, 2])


@njit(cache=True)
def substeps(d, v, zeta, lam, axis, arm, g_start, g_end, a_start, a_end, dt, nsub):
    """(d, v) after dt in nsub exact sub-steps (module doc; zeta < 1; a mode with no restoring
    force, w^2 = 0, drifts freely under the forcing); g_* and a_* the effective gravity and
    angular acceleration at the step's ends; inputs are not changed."""
    d, v = d.copy(), v.copy()
    h = dt / nsub
    for k in range(nsub):
        a0, a1, am = k / nsub, (k + 1) / nsub, (k + 0.5) / nsub
        gz = (1.0 - am) * g_start[2] + am * g_end[2]
        for n in range(d.shape[0]):
            fs, fe = forcing(g_start, a_start, axis, arm, n), forcing(g_end, a_end, axis, arm, n)
            f0 = (1.0 - a0) * fs + a0 * fe
            f1 = (1.0 - a1) * fs + a1 * fe
            w2 = lam[n] * max(gz, 0.0)
            if w2 <= 0.0:  # d'' = f0 + (f1 - f0) tau / h
                slope = (f1 - f0) / h
                d[n], v[n] = d[n] + v[n] * h + (0.5 * f0 + slope * h / 6) * h * h, v[n] + (f0 + 0.5 * slope * h) * h
                continue
            w, z = math.sqrt(w2), zeta[n]
            B = (f1 - f0) / h / w2
            A = (f0 - 2.0 * z * w * B) / w2
            u0, up0 = d[n] - A, v[n] - B
            wd = w * math.sqrt(1.0 - z * z)
            ex = math.exp(-z * w * h)
            c, s = math.cos(wd * h), math.sin(wd * h)
            u1 = ex * ((c + z * w / wd * s) * u0 + s / wd * up0)
            up1 = ex * (-w * w / wd * s * u0 + (c - z * w / wd * s) * up0)
            d[n], v[n] = u1 + A + B * h, up1 + B
    return d, v


@njit(cache=True)
def accelerations(d, v, zeta, lam, axis, arm, g, alpha):
    """d_n'' = f_n - 2 zeta_n w_n d_n' - w_n^2 d_n, w_n^2 = lam_n max(g_z, 0), f_n = ``forcing``."""
    out = np.empty(d.shape[0])
    for n in range(d.shape[0]):
        w2 = lam[n] * max(g[2], 0.0)
        out[n] = forcing(g, alpha, axis, arm, n) - 2.0 * zeta[n] * math.sqrt(w2) * v[n] - w2 * d[n]
    return out


@njit(cache=True)
def loads(m, d, v, zeta, lam, axis, pxe, arm, corr, g, alpha):
    """(dF, dM, first) of the oscillators under g_eff = g and angular acceleration alpha (module
    doc), with the static correction corr (kg m per unit tilt, x and y): its first moment
    corr g_h / g_z and moment (corr g_h / g_z) x g added; first: the liquid's first moment about
    its rest (kg m)."""
    acc = accelerations(d, v, zeta, lam, axis, arm, g, alpha)
    dF, dM, first = np.zeros(3), np.zeros(3), np.zeros(3)
    for n in range(d.shape[0]):
        i = axis[n]
        e = np.zeros(3)
        e[i] = 1.0
        exg = np.array([e[1] * g[2] - e[2] * g[1], e[2] * g[0] - e[0] * g[2], e[0] * g[1] - e[1] * g[0]])
        dF[i] -= m[n] * acc[n]
        dM += m[n] * d[n] * exg - m[n] * acc[n] * pxe[n]
        first[i] += m[n] * d[n]
    if g[2] > 0.0 and (corr[0] != 0.0 or corr[1] != 0.0):
        res = np.array([corr[0] * g[0] / g[2], corr[1] * g[1] / g[2], 0.0])
        dM += np.array([res[1] * g[2] - res[2] * g[1], res[2] * g[0] - res[0] * g[2], res[0] * g[1] - res[1] * g[0]])
        first += res
    return dF, dM, first
