"""Prescribed-motion runs (``run.mode = "prescribed"``): the liquid alone under a given tank
motion, for validation and for users with measured accelerations.

Same interface as ``model.CoupledModel`` (``advance(dt)``, ``sample()``, ``t``), so the
Simulation, output writers and summary are shared. Wagon-only outputs (wheel loads, creep
and brake) are NaN.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from .errors import ScenarioError
from .model import Sample
from .slosh.base import SloshModel, TankMotion, TankState
from .wagon import layout as L

N = L.N_DOF
_COLUMNS = ["time", "ax", "ay", "az", "wx", "wy", "wz", "alphax", "alphay", "alphaz"]


class BrakingMotion:
    """a(t) = -d (1 - exp(-t/tau)) while v > 0, then 0 (issue: prescribed braking)."""

    def __init__(self, v0: float, d: float, tau: float) -> None:
        self.v0, self.d, self.tau = v0, d, tau
        if v0 <= 0:
            self.t_stop = 0.0
        elif d <= 0:
            self.t_stop = math.inf
        else:
            self.t_stop = brentq(self._v, 0.0, 10.0 * (tau + v0 / d) + 1.0)

    def _v(self, t: float) -> float:
        return self.v0 - self.d * (t - self.tau * (1.0 - math.exp(-t / self.tau)))

    def speed(self, t: float) -> float:
        return self._v(min(t, self.t_stop))

    def position(self, t: float) -> float:
        tt = min(t, self.t_stop)
        d, tau = self.d, self.tau
        return self.v0 * tt - d * (tt * tt / 2 - tau * tt + tau * tau * (1 - math.exp(-tt / tau)))

    def kinematics(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a = -self.d * (1.0 - math.exp(-t / self.tau)) if t < self.t_stop else 0.0
        return np.array([a, 0.0, 0.0]), np.zeros(3), np.zeros(3)


class TableMotion:
    """Tank-frame accelerations and angular rates from a CSV file, linearly interpolated."""

    def __init__(self, path: str) -> None:
        p = Path(path)
        if not p.is_file():
            raise ScenarioError("motion.file", path, "no such file")
        with p.open() as fh:
            rows = list(csv.reader(fh))
        header = [h.strip() for h in rows[0]]
        if header != _COLUMNS:
            raise ScenarioError("motion.file", path, f"header must be: {', '.join(_COLUMNS)}")
        try:
            data = np.array([[float(x) for x in r] for r in rows[1:] if r], float)
        except ValueError as exc:
            raise ScenarioError("motion.file", path, f"non-numeric entry ({exc})") from None
        if data.ndim != 2 or len(data) < 2 or np.any(np.diff(data[:, 0]) <= 0):
            raise ScenarioError("motion.file", path, "needs at least two rows with increasing time")
        self.data = data
        t, a = data[:, 0], data[:, 1]
        self._v = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
        self.t_stop = math.inf

    def _interp(self, t: float, cols: slice) -> np.ndarray:
        d = self.data
        return np.array([np.interp(t, d[:, 0], d[:, c]) for c in range(cols.start, cols.stop)])

    def kinematics(self, t: float):
        return self._interp(t, slice(1, 4)), self._interp(t, slice(4, 7)), self._interp(t, slice(7, 10))

    def speed(self, t: float) -> float:
        return float(np.interp(t, self.data[:, 0], self._v))

    def position(self, t: float) -> float:
        ts = np.linspace(0.0, t, 201)
        return float(np.trapezoid([self.speed(s) for s in ts], ts)) if t > 0 else 0.0


class PrescribedModel:
    """The liquid advanced under a prescribed tank motion (see module docstring)."""

    def __init__(self, scenario, slosh: SloshModel) -> None:
        self.sc, self.slosh = scenario, slosh
        m = scenario.motion
        self.motion = (BrakingMotion(m.initial_speed, m.deceleration, m.ramp_time) if m.kind == "braking"
                       else TableMotion(m.file or ""))
        self.g = scenario.run.gravity
        self.t = 0.0
        self.q_eq = np.zeros(N)
        self.total_mass = slosh.mass
        self.wagon_steps = 0
        self.loads = slosh.initialize(self.state(0.0), 0.0)
        ts = self.motion.t_stop
        self.stop_time = ts if math.isfinite(ts) else None
        self.stop_x = self.motion.position(ts) if self.stop_time is not None else None

    def state(self, t: float) -> TankState:
        a, w, al = self.motion.kinematics(t)
        return TankState(np.array([0.0, 0.0, self.g]) - a, w, al)

    def advance(self, dt: float) -> None:
        motion = TankMotion(self.t, dt, self.state(self.t), self.state(self.t + dt))
        self.loads = self.slosh.advance(motion)
        self.t += dt

    def initial_wheel_loads(self) -> np.ndarray:
        return np.full(8, np.nan)

    def sample(self) -> Sample:
        t = self.t
        y = np.zeros(2 * N)
        ydot = np.zeros(2 * N)
        y[L.X] = self.motion.position(t)
        y[N + L.X] = self.motion.speed(t)
        ydot[N + L.X] = self.motion.kinematics(t)[0][0]
        nan8, nan4 = np.full(8, np.nan), np.full(4, np.nan)
        return Sample(t, y, ydot, self.loads, nan8, nan4, nan4)

    def checkpoint(self) -> dict:
        return {"t": self.t, "loads": self.loads, "slosh": self.slosh.checkpoint()}

    def restore(self, c: dict) -> None:
        self.t, self.loads = c["t"], c["loads"]
        self.slosh.restore(c["slosh"])
