"""Body force per unit mass in the tank frame, the paper's eq. (20):

    F = g_eff - alpha x r - 2 omega x u - omega x (omega x r),   g_eff = g_tank - a_O

(tank-frame velocity u, position r from O). The uniform part g_eff and the centrifugal
part, a gradient of Phi = -|omega x r|^2 / 2, are evaluated as potential differences
between the two cell centres that a face separates -- the same points and weights as the
pressure gradient -- so that a liquid at rest in steady rotation or under any uniform
g_eff stays exactly in discrete equilibrium (well-balanced; the reduced-gravity idea of
OpenFOAM's p_rgh and Basilisk). The Euler (alpha x r) and Coriolis terms are evaluated at
the face.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .advection import velocity_at_face


@njit(cache=True, inline="always")
def _phi_c(om: np.ndarray, x: float, y: float, z: float) -> float:
    """Centrifugal potential -|omega x r|^2 / 2."""
    cx = om[1] * z - om[2] * y
    cy = om[2] * x - om[0] * z
    cz = om[0] * y - om[1] * x
    return -0.5 * (cx * cx + cy * cy + cz * cz)


@njit(cache=True, inline="always")
def body_term(
    d: int,
    vel: tuple[np.ndarray, np.ndarray, np.ndarray],
    i: int,
    j: int,
    k: int,
    lo: np.ndarray,
    h: np.ndarray,
    g: np.ndarray,
    om: np.ndarray,
    al: np.ndarray,
) -> float:
    """Component d of eq. (20) at the interior d-face (i, j, k)."""
    x = lo[0] + (i + (0.0 if d == 0 else 0.5)) * h[0]
    y = lo[1] + (j + (0.0 if d == 1 else 0.5)) * h[1]
    z = lo[2] + (k + (0.0 if d == 2 else 0.5)) * h[2]
    f = g[d]
    if om[0] != 0.0 or om[1] != 0.0 or om[2] != 0.0:
        hd = 0.5 * h[d]  # one call site per helper, not three (compile time): x + 0.0 is x
        ex, ey, ez = (hd if d == 0 else 0.0), (hd if d == 1 else 0.0), (hd if d == 2 else 0.0)
        f -= (_phi_c(om, x + ex, y + ey, z + ez) - _phi_c(om, x - ex, y - ey, z - ez)) / h[d]
        u0 = u1 = u2 = 0.0
        for e in range(3):
            ue = velocity_at_face(d, e, vel, i, j, k)
            if e == 0:
                u0 = ue
            elif e == 1:
                u1 = ue
            else:
                u2 = ue
        if d == 0:
            f -= 2.0 * (om[1] * u2 - om[2] * u1)
        elif d == 1:
            f -= 2.0 * (om[2] * u0 - om[0] * u2)
        else:
            f -= 2.0 * (om[0] * u1 - om[1] * u0)
    if al[0] != 0.0 or al[1] != 0.0 or al[2] != 0.0:
        if d == 0:
            f -= al[1] * z - al[2] * y
        elif d == 1:
            f -= al[2] * x - al[0] * z
        else:
            f -= al[0] * y - al[1] * x
    return f


def body_force_at(r: np.ndarray, u: np.ndarray, g: np.ndarray, om: np.ndarray, al: np.ndarray) -> np.ndarray:
    """Eq. (20) at points r (N, 3) with velocities u (N, 3) (Python reference, for loads)."""
    return (
        g[None, :]
        - np.cross(al[None, :], r)
        - 2.0 * np.cross(om[None, :], u)
        - np.cross(om[None, :], np.cross(om[None, :], r))
    )
