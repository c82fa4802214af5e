"""The vehicles of a train (``train_model``, docs/train.md): the units a train is built from
and a tank wagon inside the train (its equations, liquid and exchanged load); the wagons'
Numba kernels ``wagon.kernels.rhs`` / ``jac`` over all wagons in one call."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .model import RunSettings
from .slosh.base import SloshModel
from .tank_wagon import TankWagon
from .wagon import kernels
from .wagon import layout as L
from .wagon.track import Track

N = L.N_DOF


@dataclass(frozen=True)
class TankWagonUnit:
    """A tank wagon of the train: wagon and brake records (the brake with this wagon's own
    application time), its slosh model, its length over buffers (m), tank length (m) and the
    name messages give it (``vehicle 3 (train.vehicles[1])``)."""

    wagon: object
    brake: object
    slosh: SloshModel
    length: float
    tank_length: float
    label: str = "tank wagon"


@dataclass(frozen=True)
class RigidUnit:
    """A rigid vehicle: mass (kg), length over buffers (m), final brake force (N; None: from its
    braked weight, ``train_model.TrainModel._rigid_brakes``; 0: unbraked), application time (s),
    braked weight (kg; None: the first tank wagon's braked-weight percentage times the mass) and
    rotating-mass fraction (its inertia m (1 + fraction); gravity and adhesion act on m)."""

    mass: float
    length: float
    brake_force: float | None
    application_time: float
    braked_weight: float | None = None
    rotating_mass_fraction: float = 0.0

    @property
    def inertia(self) -> float:
        """m (1 + rotating_mass_fraction), kg: the mass its longitudinal acceleration sees."""
        return self.mass * (1.0 + self.rotating_mass_fraction)


@njit(cache=True)
def _rhs_all(t, Y, G, B, PF, QG, KT, CC, MI, EXT, DEXT, zw, phw, bw, thb):
    """``kernels.rhs`` of every wagon (row i of Y: wagon i's state) in one call, with the net
    coupler force G[i] on wagon i's accelerations as B[i] G[i] (B = M^-1 a)."""
    out = np.empty_like(Y)
    n = Y.shape[1] // 2
    for i in range(Y.shape[0]):
        out[i] = kernels.rhs(t, Y[i], PF[i], QG[i], KT[i], CC[i], MI[i], EXT[i], DEXT[i], zw, phw, bw, thb)
        for k in range(n):
            out[i, n + k] += B[i, k] * G[i]
    return out


@njit(cache=True)
def _jac_all(t, Y, PF, QG, KT, CC, MI, EXT, DEXT, zw, phw, bw, thb):
    """The acceleration rows of ``kernels.jac`` of every wagon, (wagons, 22, 44)."""
    n = Y.shape[1] // 2
    out = np.empty((Y.shape[0], n, 2 * n))
    for i in range(Y.shape[0]):
        out[i] = kernels.jac(t, Y[i], PF[i], QG[i], KT[i], CC[i], MI[i], EXT[i], DEXT[i], zw, phw, bw, thb)[n:]
    return out


class _Wagon(TankWagon):
    """One tank wagon inside the train: the vehicle participant (``tank_wagon.TankWagon``, the
    single wagon's too) on the track seen from its start (``offset`` m behind the front
    vehicle's), with the map of its coordinates to its buffer point at ``buffer_z`` below the
    tank origin: u = a . (q - q_eq) (module docstring of ``train_model``), b = M^-1 a."""

    def __init__(self, unit: TankWagonUnit, contact, run: RunSettings, track, buffer_z: float,
                 offset: float = 0.0) -> None:
        super().__init__(unit.wagon, contact, unit.brake, unit.slosh, run, unit.tank_length,
                         Track.of(track).shifted(offset), unit.label)
        self.unit, p = unit, unit.wagon
        a = np.zeros(N)
        a[L.X], a[L.THC], a[L.THETA_B] = 1.0, buffer_z - p.pivot_z, -0.5 * p.bogie_arm
        self.a, self.b = a, self.w.Minv @ a
        self.u0 = float(a @ self.q_eq)

    @property
    def args(self) -> tuple:
        """The kernels' arguments for the current load ramp (``WagonModel.kernel_args``, cached there)."""
        return self.w.kernel_args()

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        return kernels.rhs(t, y, *self.args)

    def jac(self, t: float, y: np.ndarray) -> np.ndarray:
        return kernels.jac(t, y, *self.args)
