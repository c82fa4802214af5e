"""Prescribed-motion runs (``run.mode = "prescribed"``): the liquid alone under a given tank
motion, for validation and for users with measured accelerations.

It follows the model protocol (``simulation.Model``), so the Simulation, output writers and
summary are shared; it has no wagon, so wagon outputs (wheel loads, creep, brake) are absent
and their summary keys null. The motions themselves are in ``motion``.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from .errors import NumericalError
from .model import CarriesLiquid
from .outputs import loads_outputs, tank_state_outputs
from .slosh.base import Loads, SloshModel, TankMotion, TankState


class RunawayGuard:
    """Stops a prescribed run whose liquid model runs away, as the coupled model does, with a
    NumericalError saying what, when and what to change instead of grinding on:

    - loads: |F| > 10 m a_max or |M| > 10 m a_max D, where m is the liquid mass and a_max the
      largest effective acceleration any liquid particle has seen, |g_eff| + |alpha| D +
      |omega|^2 D (a body of mass m at rest in the tank frame feels at most m a_max);
    - liquid speeds (a model with a grid solver): max |u| > 10 sqrt(2 a_max D), ten times the
      speed of a fall across the whole tank under a_max;
    - sub-steps: the solver's stable step would need more than its ``max_substeps`` (5000) for
      one exchange step -- checked before the step, not after grinding through them.
    """

    FACTOR = 10.0

    def __init__(self, slosh: SloshModel, size: float, g: float) -> None:
        self.slosh, self.D, self.a_max = slosh, float(size), float(g)
        self.m = float(slosh.mass)
        self.solver = getattr(slosh, "solver", None)

    def note(self, st: TankState) -> float:
        """Take a tank state into a_max; a_max."""
        a = float(np.linalg.norm(st.g_eff)) + float(np.linalg.norm(st.alpha)) * self.D \
            + float(np.dot(st.omega, st.omega)) * self.D
        self.a_max = max(self.a_max, a)
        return self.a_max

    def before(self, motion: TankMotion) -> None:
        self.note(motion.start)
        self.note(motion.end)
        s = self.solver
        if s is None or not hasattr(s, "stable_dt"):
            return
        self._speed(motion.t0)
        dt = s.stable_dt(motion.start, motion.end)
        limit = getattr(getattr(s, "set", None), "max_substeps", 5000)
        if dt > 0 and motion.dt / dt > limit:
            raise NumericalError(
                f"the liquid would need {motion.dt / dt:.3g} sub-steps for one exchange step (stable step "
                f"{dt:.3g} s, over the limit {limit}; effective acceleration up to {self.a_max:.3g} m/s^2)",
                motion.t0, "the motion is too violent for this grid: check the motion table's units "
                "(m/s^2, rad/s, rad/s^2) and values, or lower run.exchange_step")

    def _speed(self, t: float) -> None:
        s = self.solver
        if hasattr(s, "velocity_limits"):  # the pass stable_dt and the first sub-step reuse
            sp = float(np.max(s.velocity_limits()[0]))
        else:
            sp = float(np.max(s.speeds())) if hasattr(s, "speeds") else 0.0
        bound = self.FACTOR * math.sqrt(2.0 * self.a_max * self.D)
        if not sp <= bound:
            raise NumericalError(
                f"the liquid speed is {sp:.3g} m/s, over 10x the speed of a fall across the tank "
                f"(sqrt(2 a D) = {bound / self.FACTOR:.3g} m/s at a = {self.a_max:.3g} m/s^2)", t,
                "the flow is blowing up: lower slosh.cfl or run.exchange_step; check the motion table")

    def after(self, loads, t: float) -> None:
        if self.m <= 0:
            return
        fb = self.FACTOR * self.m * self.a_max
        f = float(np.max(np.abs(loads.force))) if np.all(np.isfinite(loads.force)) else math.inf
        mo = float(np.max(np.abs(loads.moment))) if np.all(np.isfinite(loads.moment)) else math.inf
        if f > fb or mo > fb * self.D:
            what = "not finite" if not math.isfinite(max(f, mo)) else (
                f"{f:.3g} N" if f > fb else f"{mo:.3g} N m") + f", over 10x the liquid's mass times its " \
                f"largest effective acceleration ({fb:.3g} N, {fb * self.D:.3g} N m)"
            raise NumericalError(f"the liquid load on the tank is {what}", t,
                                 "the liquid model is unstable: lower run.exchange_step or slosh.cfl; "
                                 "check the motion table for spikes")


class PrescribedModel(CarriesLiquid):
    """The liquid advanced under a prescribed tank motion (see module docstring).

    ``motion``: a ``motion.BrakingMotion`` or ``motion.TableMotion`` (``kinematics(t)``, ``speed``,
    ``position``, ``t_stop``); ``gravity``: m/s^2; ``size``: the tank's largest dimension, m
    (for the :class:`RunawayGuard`).
    """

    mode = "prescribed"

    def __init__(self, motion, slosh: SloshModel, gravity: float, size: float) -> None:
        self.motion, self.slosh, self.g = motion, slosh, float(gravity)
        self.t = 0.0
        self.loads = slosh.initialize(self.state(0.0), 0.0)
        self.guard = RunawayGuard(slosh, size, self.g)

    def state(self, t: float) -> TankState:
        a, w, al = self.motion.kinematics(t)
        return TankState(np.array([0.0, 0.0, self.g]) - a, w, al)

    def advance(self, dt: float) -> None:
        motion = TankMotion(self.t, dt, self.state(self.t), self.state(self.t + dt))
        self.guard.before(motion)
        self.loads = self.slosh.advance(motion)
        self.t += dt
        self.guard.after(self.loads, self.t)

    def events(self) -> dict[str, float | None]:
        """The end of the braking motion (a table never stops)."""
        ts = self.motion.t_stop
        if not math.isfinite(ts):
            return {"stop_time": None, "stop_distance": None}
        return {"stop_time": ts, "stop_distance": self.motion.position(ts)}

    def info(self) -> dict:
        return {"dof_count": 0, "liquid_mass_kg": float(self.slosh.mass), "total_mass_kg": float(self.slosh.mass),
                "initial_speed_m_s": float(self.motion.v0), "initial_wheel_loads_N": None,
                "wagon_steps": 0}

    def sample(self) -> dict:
        """Named outputs at the current time: the motion and the liquid (no wagon outputs)."""
        t = self.t
        out: dict = {"x": self.motion.position(t), "v": self.motion.speed(t), "a": self.motion.kinematics(t)[0][0]}
        out.update(loads_outputs(self.loads))
        out.update(tank_state_outputs(self.state(t)))
        return out

    def checkpoint(self) -> dict:
        """The state as plain data (the motion is a fixed function of time)."""
        return {"t": self.t, "loads": self.loads.to_data(), "slosh": copy.deepcopy(self.slosh.checkpoint()),
                "a_max": self.guard.a_max}

    def restore(self, c: dict) -> None:
        """Back to a state from ``checkpoint``."""
        self.t = c["t"]
        self.loads = Loads.from_data(c["loads"])
        self.slosh.restore(copy.deepcopy(c["slosh"]))
        self.guard.a_max = float(c["a_max"])
