"""Viscous term of the laminar incompressible momentum equation.

For a Newtonian liquid of uniform viscosity and a divergence-free velocity,
div(mu (grad u + grad u^T)) = mu lap(u) (the paper's eq. 19). The 7-point Laplacian on
each staggered component is advanced explicitly (stable for dt <= h^2 / (6 nu); the
solver's sub-step respects that). No-slip walls: a wall lies half a spacing from the
tangential velocity nodes next to it, so the ghost value is -q (zero at the wall).
Towards the gas the neighbours are the extrapolated velocities (approximately
stress-free). With ``ymir`` the lower y boundary is a symmetry plane (free slip): the
ghost of u and w there is +q (no shear across the plane).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def laplacian_term(d: int, q: np.ndarray, i: int, j: int, k: int, h: np.ndarray, ymir: bool = False) -> float:
    """lap(q) at the interior q-point (i, j, k) of component d, no-slip side walls (free
    slip on the lower y boundary with ``ymir``)."""
    n = q.shape
    q0 = q[i, j, k]
    tot = 0.0
    for e in range(3):
        if e == 0:
            ie = i
        elif e == 1:
            ie = j
        else:
            ie = k
        ne = n[e]
        if ie + 1 < ne:
            if e == 0:
                qp = q[i + 1, j, k]
            elif e == 1:
                qp = q[i, j + 1, k]
            else:
                qp = q[i, j, k + 1]
        else:
            qp = -q0 if e != d else 0.0
        if ie - 1 >= 0:
            if e == 0:
                qm = q[i - 1, j, k]
            elif e == 1:
                qm = q[i, j - 1, k]
            else:
                qm = q[i, j, k - 1]
        elif e == 1 and ymir:
            qm = q0 if d != 1 else 0.0
        else:
            qm = -q0 if e != d else 0.0
        tot += (qp - 2.0 * q0 + qm) / (h[e] * h[e])
    return tot
