"""The frame kinematics between a wagon's coordinates and its tank, written once.

Pointwise Numba functions on plain arrays and scalars (conventions in ``docs/conventions.md``,
derivation in ``coupling``'s docstring), called by the single wagon and by every wagon of a
train, one at a time or in the train's batched exchange (``train_exchange``), so that all of
them compute the same numbers:

- ``rotation``: the car body's orientation R = R_y(theta_c) R_x(phi_c), body -> track axes.
- ``tank_kinematics``: the tank state packed as 9 numbers (g_eff, omega, alpha; tank axes) from
  the wagon state y = [q, q'] and its derivative: g_eff = R^T (g_track - a_O),
  a_O = (x'' - z_P theta_c'' - h_a (theta_b1'' + theta_b2'')/2, z_P phi_c'', z_c''),
  omega = (phi_c', theta_c' cos phi_c, -theta_c' sin phi_c) and alpha its derivative.
- ``generalized``: the generalised forces (N_DOF,) of a tank load by virtual work,
  Q_x = F_x, Q_z = F_z, Q_theta = M_y - z_P F_x, Q_phi = M_x + z_P F_y, Q_theta_b = -h_a F_x / 2
  (F in track axes: R F of the tank-frame force).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .slosh.base import mat_vec3
from .wagon import layout as L

N = L.N_DOF
_X, _ZC, _THC, _PHC = L.X, L.ZC, L.THC, L.PHC
_THB0, _THB1 = int(L.THETA_B[0]), int(L.THETA_B[1])


@njit(cache=True)
def rotation(th, ph):
    """R = R_y(th) R_x(ph) (3, 3), the car body's orientation (body -> track axes)."""
    ct, st, cp, sp = math.cos(th), math.sin(th), math.cos(ph), math.sin(ph)
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = ct, st * sp, st * cp
    R[1, 0], R[1, 1], R[1, 2] = 0.0, cp, -sp
    R[2, 0], R[2, 1], R[2, 2] = -st, ct * sp, ct * cp
    return R


@njit(cache=True)
def to_track(th, ph, f):
    """R f (3,): a tank-frame vector in track axes at the car-body pitch th and roll ph, rad."""
    return mat_vec3(rotation(th, ph), f)


@njit(cache=True)
def tank_kinematics(y, ydot, gravity, pivot_z, arm, grade):
    """The tank state packed (9,): g_eff (m/s^2), omega (rad/s), alpha (rad/s^2), tank axes, of
    the wagon state y (2 N_DOF) and its derivative on the gradient angle ``grade`` (rad,
    positive uphill); ``pivot_z`` (m, below O) and ``arm`` (the pivot above the axles, m)."""
    n = y.size // 2
    th, ph = y[_THC], y[_PHC]
    thd, phd = y[n + _THC], y[n + _PHC]
    ax, ath, aph, azc = ydot[n + _X], ydot[n + _THC], ydot[n + _PHC], ydot[n + _ZC]
    thb_dd = ydot[n + _THB0] + ydot[n + _THB1]
    u0 = -gravity * math.sin(grade) - (ax - pivot_z * ath - 0.5 * arm * thb_dd)
    u1 = -pivot_z * aph
    u2 = gravity * math.cos(grade) - azc
    ct, st, c, s = math.cos(th), math.sin(th), math.cos(ph), math.sin(ph)
    out = np.empty(9)
    out[0] = ct * u0 - st * u2
    out[1] = st * s * u0 + c * u1 + ct * s * u2
    out[2] = st * c * u0 - s * u1 + ct * c * u2
    out[3], out[4], out[5] = phd, thd * c, -thd * s
    out[6], out[7], out[8] = aph, ath * c - thd * phd * s, -ath * s - thd * phd * c
    return out


@njit(cache=True)
def generalized(fw, moment, pivot_z, arm):
    """Generalised forces (N_DOF,) of a load on the tank: force ``fw`` in track axes (N),
    moment about O (N m, tank axes), by the virtual work of the module docstring."""
    Q = np.zeros(N)
    Q[_X], Q[_ZC] = fw[0], fw[2]
    Q[_THC] = moment[1] - pivot_z * fw[0]
    Q[_PHC] = moment[0] + pivot_z * fw[1]
    Q[_THB0] = -0.5 * arm * fw[0]
    Q[_THB1] = -0.5 * arm * fw[0]
    return Q


@njit(cache=True)
def generalized_at(force, moment, th, ph, pivot_z, arm):
    """``generalized`` of a tank-frame force at the car-body pitch th and roll ph (rad)."""
    return generalized(to_track(th, ph, force), moment, pivot_z, arm)
