"""The slosh-model interface that every cargo model implements.

A slosh model owns the liquid's state and advances it over one exchange step, given the
rigid motion of the tank frame (axes and signs: ``docs/conventions.md``). It returns the
total force of the liquid on the tank and its moment about the tank origin O, in tank-frame
components (the paper's eqs. 24-25, weight included).

The wagon carries the *frozen* liquid (mass, centroid, inertia of the liquid at rest) in its
own equations of motion; the coupling exchanges only the remainder
``loads - rigid_loads(frozen, motion)`` (docs/model.md, correction 13). That keeps the partitioned
coupling free of the added-mass instability.

The frozen body's inertia enters the rigid-body loads (Newton-Euler about O):

    F = m (g_eff - alpha x c - omega x (omega x c))
    M = c x F - (J alpha + omega x J omega)

with c the centroid, J the inertia tensor about the centroid, g_eff = g_tank - a_O.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np
from numba import njit


@dataclass(frozen=True)
class RigidBody:
    """Mass properties of a rigid (frozen) liquid body in the tank frame.

    mass: kg; centroid: m, tank frame (3,); inertia: kg m^2 about the centroid (3, 3).
    """

    mass: float
    centroid: np.ndarray
    inertia: np.ndarray

    @staticmethod
    def empty() -> RigidBody:
        return RigidBody(0.0, np.zeros(3), np.zeros((3, 3)))


@dataclass(frozen=True)
class TankState:
    """Instantaneous rigid motion of the tank frame, tank-frame components.

    g_eff: g_tank - a_O, m/s^2 (3,); omega: angular velocity, rad/s (3,);
    alpha: angular acceleration, rad/s^2 (3,).
    """

    g_eff: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray

    @staticmethod
    def at_rest(g: float = 9.81) -> TankState:
        return TankState(np.array([0.0, 0.0, g]), np.zeros(3), np.zeros(3))


@dataclass(frozen=True)
class TankMotion:
    """The tank's motion over one exchange step [t0, t0 + dt], linear in time between the
    states at its ends (what a partitioned co-simulation can know of it)."""

    t0: float
    dt: float
    start: TankState
    end: TankState

    def at(self, t: float) -> TankState:
        """Linear interpolation of the tank state at time t in [t0, t0 + dt]."""
        s = 0.0 if self.dt <= 0.0 else min(max((t - self.t0) / self.dt, 0.0), 1.0)
        a, b = self.start, self.end
        return TankState(
            (1 - s) * a.g_eff + s * b.g_eff,
            (1 - s) * a.omega + s * b.omega,
            (1 - s) * a.alpha + s * b.alpha,
        )


@dataclass
class Loads:
    """Liquid on tank: force (N, (3,)) and moment about O (N m, (3,)), tank frame;
    liquid centroid (m, (3,)); ``extra`` holds model-specific diagnostics (name -> float)."""

    force: np.ndarray
    moment: np.ndarray
    centroid: np.ndarray
    extra: dict[str, float] = field(default_factory=dict)

    def to_data(self) -> dict:
        """Plain data (arrays and floats), for checkpoints."""
        return {"force": self.force.copy(), "moment": self.moment.copy(), "centroid": self.centroid.copy(),
                "extra": dict(self.extra)}

    @classmethod
    def from_data(cls, d: dict) -> Loads:
        """The inverse of ``to_data``."""
        return cls(np.array(d["force"], float), np.array(d["moment"], float), np.array(d["centroid"], float),
                   dict(d["extra"]))


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross is slow for single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@njit(cache=True)
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@njit(cache=True)
def mat_vec3(J, a):
    out = np.empty(3)
    for i in range(3):
        out[i] = J[i, 0] * a[0] + J[i, 1] * a[1] + J[i, 2] * a[2]
    return out


@njit(cache=True)
def rigid_load_arrays(mass, c, J, g_eff, w, al):
    """F = m (g_eff - alpha x c - omega x (omega x c)), M = c x F - (J alpha + omega x J omega)."""
    acc_rel = _cross(al, c) + _cross(w, _cross(w, c))
    force = mass * (g_eff - acc_rel)
    moment = _cross(c, force) - (mat_vec3(J, al) + _cross(w, mat_vec3(J, w)))
    return force, moment


def _state_derivative(fn, state: TankState, name: str, eps: float) -> np.ndarray:
    """d fn / d state.<name> (k, 3) by central differences of step eps, the other fields held."""
    x = np.asarray(getattr(state, name), float)
    S = []
    for k in range(3):
        dx = np.zeros(3)
        dx[k] = eps
        up, dn = (np.asarray(fn(replace(state, **{name: x + s * dx})), float) for s in (1.0, -1.0))
        S.append((up - dn) / (2 * eps))
    return np.column_stack(S)


def g_eff_derivative(fn, state: TankState, rel_step: float = 1e-4) -> np.ndarray:
    """d fn / d g_eff (k, 3) by central differences at ``state`` (fn: TankState -> (k,) array;
    step rel_step |g_eff|, omega and alpha held)."""
    return _state_derivative(fn, state, "g_eff", rel_step * float(np.linalg.norm(np.asarray(state.g_eff, float))))


def alpha_derivative(fn, state: TankState, step: float = 1e-3) -> np.ndarray:
    """d fn / d alpha (k, 3) by central differences at ``state`` (fn: TankState -> (k,) array;
    step in rad/s^2, g_eff and omega held)."""
    return _state_derivative(fn, state, "alpha", step)


def rigid_loads(body: RigidBody, state: TankState) -> Loads:
    """Force and moment of a rigid body on the tank (Newton-Euler, see module docstring)."""
    c = body.centroid
    force, moment = rigid_load_arrays(float(body.mass), c, body.inertia, state.g_eff, state.omega, state.alpha)
    return Loads(force, moment, c.copy())


def without_roll_inertia(body: RigidBody) -> RigidBody:
    """The same mass and centroid with no rotational inertia about the tank's x axis through O.

    For a tank whose walls are all surfaces of revolution about x or planes normal to x (the
    horizontal cylinder with any heads and transverse baffles), wall pressure has no moment
    about that axis, so a liquid in it carries none of the tank's roll acceleration: its
    instantaneous roll inertia about O is zero, not the rigid body's. Freezing the rigid value
    into the wagon would leave -J_rigid * roll'' in the lagged remainder, which pumps energy into
    the 5 Hz car-body roll mode (negative damping J tau omega^2 > 4 c_s l_s^2).
    Returns J' = J_O' - m(|c|^2 I - c c^T) with row and column x of J_O set to zero.
    """
    c, m = body.centroid, body.mass
    shift = m * (float(c @ c) * np.eye(3) - np.outer(c, c))
    J_O = body.inertia + shift
    J_O[0, :] = 0.0
    J_O[:, 0] = 0.0
    return RigidBody(m, c.copy(), J_O - shift)


class SloshModel(ABC):
    """Base class of all cargo models.

    Subclasses set ``name`` (and ``extra_outputs`` for their diagnostics) and implement
    ``advance``; models whose remainder is always zero (``none``, ``rigid``) set
    ``exchanges = False`` so the wagon can integrate without stopping at exchange steps.
    """

    name: ClassVar[str] = ""
    exchanges: ClassVar[bool] = True
    #: the per-step diagnostics of ``Loads.extra``: name -> (UDUNITS unit, meaning)
    extra_outputs: ClassVar[dict[str, tuple[str, str]]] = {}

    def __init__(self, frozen: RigidBody) -> None:
        self.frozen = frozen
        self.wagon_frozen = frozen  # what the wagon carries (remainder scheme); see remainder()

    @property
    def mass(self) -> float:
        """Liquid mass, kg."""
        return self.frozen.mass

    def initialize(self, state: TankState, t0: float = 0.0) -> Loads:
        """Put the liquid at rest in equilibrium with ``state``; return its loads."""
        return rigid_loads(self.frozen, state)

    @abstractmethod
    def advance(self, motion: TankMotion) -> Loads:
        """Advance the liquid over ``motion`` and return its loads for the step: at its end, or
        (a model that sub-steps through pressure impulses, the CFD) the step's mean, which the
        wagon holds over the next step."""

    def remainder(self, loads: Loads, state: TankState) -> Loads:
        """The part of ``loads`` not already carried by the frozen liquid in the wagon
        (``wagon_frozen``: the liquid at rest, or less where the liquid is known to carry less
        of a rigid motion, see ``without_roll_inertia``)."""
        r = rigid_loads(self.wagon_frozen, state)
        return Loads(loads.force - r.force, loads.moment - r.moment, loads.centroid, loads.extra)

    def instantaneous_moment(self, state: TankState) -> np.ndarray | None:
        """S = dM_rem/dg_eff (3, 3), kg m, at ``state``: how the remainder's moment about O
        follows g_eff with no delay (None: it does not; the wagon then needs no added mass)."""
        return None

    def instantaneous_response(self, state: TankState) -> np.ndarray | None:
        """dR/dg_eff (6, 3) of the remainder's force (rows 0-2, kg) and moment about O (rows 3-5,
        kg m) at ``state``, the part that follows g_eff with no delay (None: none); by default
        the moment of ``instantaneous_moment``. A train puts it in each wagon's mass matrix
        (``coupling.instantaneous_added_mass``)."""
        S = self.instantaneous_moment(state)
        return None if S is None else np.vstack([np.zeros((3, 3)), S])

    def angular_response(self, state: TankState) -> np.ndarray | None:
        """dR/dalpha (6, 3) of the remainder's force (kg m) and moment about O (kg m^2) at
        ``state``: the part that follows the tank's angular acceleration with no delay (None:
        none), which goes into the mass matrix beside ``instantaneous_response``."""
        return None

    def checkpoint(self) -> Any:
        """An object from which ``restore`` can put the model back to this state."""
        return None

    def restore(self, saved: Any) -> None:  # noqa: B027 - stateless models need nothing
        """Return to a state saved by ``checkpoint``."""

    def diagnostics(self) -> dict[str, float]:
        """Model-specific summary figures for ``summary.json``."""
        return {}


_REGISTRY: dict[str, type[SloshModel]] = {}


def register(cls: type[SloshModel]) -> type[SloshModel]:
    """Class decorator: make a slosh model available as ``slosh.model = cls.name``."""
    _REGISTRY[cls.name] = cls
    return cls


def registry() -> dict[str, type[SloshModel]]:
    """Registered slosh models by name."""
    return dict(_REGISTRY)
