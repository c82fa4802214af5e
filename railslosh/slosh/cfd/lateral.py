"""The loads a mirror half cannot carry: the lateral force and the roll and yaw moments.

On a mirror grid (``slosh.symmetry``) the solver holds only the mirror-symmetric part of the
flow, so its F_y, M_x and M_z are zero whatever the tank does. A coupled wagon still rolls a
little (round-off in straight braking, any perturbation), and a zero there is not the liquid's
response: with the remainder scheme it cancels the frozen liquid's lateral weight and inertia
one exchange step late, and that lagged inertia pumps the 5 Hz car-body roll mode (at 70 %
fill in the paper's wagon the roll grew about 18-fold per second until the load guard stopped the
run; the whole-tank CFD stays at its round-off, docs/cfd.md, "Mirror plane"; docs/cfd-journal.md).

The antisymmetric part is taken instead as the first-order response of the quasi-static liquid
(:mod:`..quasistatic`: the free surface normal to g_eff) about the symmetric state:

    (F_y, M_x, M_z) = rigid_loads(B_s, state)_(y; x, z) + S_(x, z) g_eff,y,

with B_s the wagon's frozen liquid made exactly mirror-symmetric (lateral centroid and the
products of inertia with y zero) and S = dM_rem/dg_eff of the quasi-static remainder, its
(x, y) and (z, y) entries: the free-surface moment M_x = rho I_wp g_y of the level surface's
second moment (zero about O in a cylinder, whose wall pressure passes through the axis).
The same S goes into the wagon's mass matrix (``CFDModel.instantaneous_moment``), as for the
quasi-static model, so the moment that follows g_eff at once is not lagged. The transverse
sloshing modes are not resolved this way: ``slosh.symmetry = "none"`` solves them.
"""

from __future__ import annotations

import numpy as np

from ..base import Loads, RigidBody, SloshModel, TankState, rigid_loads


def mirror_symmetric(body: RigidBody) -> RigidBody:
    """``body`` with its centroid on y = 0 and no products of inertia with y (its exact mirror-
    symmetric part)."""
    c = np.array(body.centroid, float)
    c[1] = 0.0
    J = np.array(body.inertia, float)
    J[0, 1] = J[1, 0] = J[1, 2] = J[2, 1] = 0.0
    return RigidBody(float(body.mass), c, J)


class MirrorLateral:
    """F_y, M_x, M_z for a mirror-grid CFD model (module docstring).

    ``quasi_static``: the quasi-static model of the same tank, fill and density (its
    ``instantaneous_moment`` gives S, once, at the first state asked for); ``body``: the
    frozen liquid the wagon carries.
    """

    def __init__(self, quasi_static: SloshModel, body: RigidBody) -> None:
        self.quasi_static = quasi_static
        self.body = mirror_symmetric(body)
        self.S: np.ndarray | None = None

    def response(self, state: TankState) -> np.ndarray:
        """S (3, 3), kg m: dM_x/dg_y and dM_z/dg_y of the quasi-static remainder, every other
        entry zero (the symmetric loads are the solver's), computed at the first ``state``."""
        if self.S is None:
            full = np.asarray(self.quasi_static.instantaneous_moment(state), float)
            S = np.zeros((3, 3))
            S[0, 1], S[2, 1] = full[0, 1], full[2, 1]
            self.S = S
        return self.S

    def apply(self, loads: Loads, state: TankState) -> Loads:
        """``loads`` with F_y, M_x, M_z replaced by the first-order quasi-static response."""
        S = self.response(state)
        rigid = rigid_loads(self.body, state)
        gy = float(state.g_eff[1])
        force, moment = np.array(loads.force, float), np.array(loads.moment, float)
        force[1] = rigid.force[1]
        moment[0] = rigid.moment[0] + S[0, 1] * gy
        moment[2] = rigid.moment[2] + S[2, 1] * gy
        return Loads(force, moment, loads.centroid, loads.extra)
