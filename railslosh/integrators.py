"""Steppable integrators with scipy's ``solve_ivp`` contract (``OdeSolver``: fun(t, y), step()),
and ``Stepper``: one solver kept across successive intervals, with ``solve_ivp``-style events.

Schemes are data in ``SCHEMES``; the tests run over all of them.

- ``radau``: scipy's Radau IIA (order 5, implicit, L-stable); the wagon is stiff (creep time
  constants ~1e-4 s, falling towards 1e-6 s at standstill; ~300 Hz wheelset modes).
(scipy's BDF is not offered: its higher orders are not A-stable, and on the lightly damped
~300 Hz wheelset modes it took ~400,000 steps for the 80 s run that Radau does in ~500.)
- ``ros23`` (the default, ``run.integrator``): Shampine & Reichelt's Rosenbrock 2(3) (MATLAB
  ode23s): L-stable, one LU and no Newton iteration per step, which makes it the fast choice
  for coupled runs whose exchange step bounds every step. The wagon supplies a fused Numba
  step (``step_kernel``) and a fused loop of steps (``advance_kernel``, ``ROS23.advance``):
  ``Stepper.advance_to`` then crosses a whole exchange step in one call, watching an event
  of the form y[i] - c (``Event.component``) inside the loop.
- ``rk4``: the paper's classical fourth-order Runge-Kutta, with automatic sub-stepping: the
  step is 90 % of RK4's stability limit (2.78 / spectral radius of the Jacobian, re-estimated
  every ``jac_interval`` steps), capped by ``max_step``. Explicit, so at standstill it needs
  ~1e6 steps per second: use it for checks, not for production runs.
"""

from __future__ import annotations

import types
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import DenseOutput, OdeSolver, Radau
from scipy.integrate._ivp.radau import RadauDenseOutput
from scipy.optimize import brentq

from .errors import NumericalError


class _HermiteDense(DenseOutput):
    """Cubic Hermite interpolant between two states with their derivatives."""

    def __init__(self, t0, t1, y0, y1, f0, f1):
        super().__init__(t0, t1)
        self.y0, self.y1, self.f0, self.f1 = y0, y1, f0, f1

    def _call_impl(self, t):
        h = self.t - self.t_old
        s = (np.asarray(t) - self.t_old) / h
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = s**3 - 2 * s**2 + s
        h01 = -2 * s**3 + 3 * s**2
        h11 = s**3 - s**2
        if np.ndim(s) == 0:
            return h00 * self.y0 + h10 * h * self.f0 + h01 * self.y1 + h11 * h * self.f1
        return (np.outer(self.y0, h00) + np.outer(self.f0, h10 * h)
                + np.outer(self.y1, h01) + np.outer(self.f1, h11 * h))


class RK4(OdeSolver):
    """Classical RK4 with its step set from the Jacobian's spectral radius (see module doc)."""

    def __init__(self, fun, t0, y0, t_bound, jac=None, max_step=np.inf, jac_interval=200,
                 safety=0.9, vectorized=False, **_):
        super().__init__(fun, t0, y0, t_bound, vectorized)
        self.jac_fun = jac
        self.max_step = max_step
        self.jac_interval = jac_interval
        self.safety = safety
        self.f = self.fun(self.t, self.y)
        self._count = 0
        self.h = self._stable_step()
        self.h_prev = None

    def _stable_step(self) -> float:
        if self.jac_fun is None:
            return min(self.max_step, 1e-4)
        rho = np.max(np.abs(np.linalg.eigvals(np.asarray(self.jac_fun(self.t, self.y)))))
        return min(self.max_step, self.safety * 2.78 / max(rho, 1e-12))

    def _step_impl(self):
        if self._count and self._count % self.jac_interval == 0:
            self.h = self._stable_step()
        self._count += 1
        t, y, f = self.t, self.y, self.f
        h = min(self.h, self.t_bound - t) if self.direction > 0 else self.h
        k1 = f
        k2 = self.fun(t + h / 2, y + h / 2 * k1)
        k3 = self.fun(t + h / 2, y + h / 2 * k2)
        k4 = self.fun(t + h, y + h * k3)
        y_new = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if not np.all(np.isfinite(y_new)):
            return False, "RK4 produced a non-finite state"
        self._old = (t, y, f)
        self.t = t + h
        self.y = y_new
        self.f = self.fun(self.t, self.y)
        self.h_prev = h
        return True, None

    def _dense_output_impl(self):
        t0, y0, f0 = self._old
        return _HermiteDense(t0, self.t, y0, self.y, f0, self.f)


def _ros23_numpy(fun, jac):
    """The ode23s step (see ``wagon.kernels.ros23_step``) for any fun(t, y), jac(t, y)."""
    from scipy.linalg import lu_factor, lu_solve

    d = 1.0 / (2.0 + np.sqrt(2.0))
    e32 = 6.0 + np.sqrt(2.0)

    def step(t, y, f0, h):
        J = np.asarray(jac(t, y))
        dt = 1e-7 * max(1.0, abs(t))
        T = (fun(t + dt, y) - f0) / dt
        lu = lu_factor(np.eye(len(y)) - h * d * J)
        k1 = lu_solve(lu, f0 + h * d * T)
        f1 = fun(t + 0.5 * h, y + 0.5 * h * k1)
        k2 = lu_solve(lu, f1 - k1) + k1
        y_new = y + h * k2
        f2 = fun(t + h, y_new)
        k3 = lu_solve(lu, f2 - e32 * (k2 - f1) - 2.0 * (k1 - f0) + h * d * T)
        return y_new, f2, (h / 6.0) * (k1 - 2.0 * k2 + k3)

    return step


class ROS23(OdeSolver):
    """Shampine & Reichelt's L-stable Rosenbrock 2(3) pair (MATLAB's ode23s), adaptive.

    One LU per step, no Newton iterations. ``step_kernel(t, y, f0, h) -> (y_new, f_new, err)``
    may supply a fused (Numba) step; otherwise fun and jac are used.
    """

    def __init__(self, fun, t0, y0, t_bound, jac=None, rtol=1e-6, atol=1e-9, first_step=None,
                 max_step=np.inf, step_kernel=None, advance_kernel=None, vectorized=False, **_):
        super().__init__(fun, t0, y0, t_bound, vectorized)
        if jac is None:
            raise ValueError("ROS23 needs the Jacobian")
        self.rtol, self.atol, self.max_step = rtol, atol, max_step
        self._step = step_kernel or _ros23_numpy(self.fun, jac)
        self._advance = advance_kernel
        self.f = self.fun(self.t, self.y)
        self.h_abs = first_step or 1e-4
        self.h_prev = None

    def _step_impl(self):
        t, y, f = self.t, self.y, self.f
        h_try = min(self.h_abs, self.max_step)
        h = h_cut = min(h_try, abs(self.t_bound - t))
        for _ in range(60):
            y_new, f_new, err = self._step(t, y, f, h)
            scale = self.atol + self.rtol * np.maximum(np.abs(y), np.abs(y_new))
            en = float(np.sqrt(np.mean((err / scale) ** 2)))
            if np.isfinite(en) and en <= 1.0:
                break
            h *= 0.2 if not np.isfinite(en) else max(0.2, 0.9 * en ** (-1.0 / 3.0))
            if h < 1e-14 * max(1.0, abs(t)):
                return False, "step size too small"
        else:
            return False, "too many rejected steps"
        self._old = (t, y, f)
        self.t = t + h if abs(self.t_bound - (t + h)) > 1e-14 * max(1.0, abs(t)) else self.t_bound
        self.y, self.f, self.h_prev = y_new, f_new, h
        h_next = h * min(5.0, 0.9 * max(en, 1e-10) ** (-1.0 / 3.0))
        if h == h_cut < h_try:  # only cut short to land on t_bound: keep the step size it had earned
            h_next = max(h_next, h_try)
        self.h_abs = h_next
        return True, None

    def advance(self, t_bound: float, max_steps: int,
                watch: tuple[int, float, float]) -> tuple[int, int, str, np.ndarray]:
        """Many steps towards t_bound in one call of the fused ``advance_kernel`` (the control
        law of ``_step_impl``), returning early after a step in which y[i] - c crossed zero in
        direction d, ``watch`` = (i, c, d) (i < 0: nothing watched). Returns (steps, status,
        message, y at the last step's start); status is one of ``FUSED``."""
        self.t_bound = t_bound
        i, c, d = watch
        (t, y, f, self.h_abs, h_prev, t_old, y_old, f_old, n, status, msg) = self._advance(
            self.t, self.y, self.f, self.h_abs, t_bound, self.rtol, self.atol, self.max_step, max_steps, i, c, d)
        if n:
            self._old, self.t_old, self.h_prev = (t_old, y_old, f_old), t_old, h_prev
        self.t, self.y, self.f = t, y, f
        self.status = "finished" if self.direction * (t - t_bound) >= 0 else "running"
        return n, status, msg, y_old

    @property
    def step_size(self):
        return self.h_prev

    def _dense_output_impl(self):
        t0, y0, f0 = self._old
        return _HermiteDense(t0, self.t, y0, self.y, f0, self.f)


#: status codes of a fused ``advance_kernel`` (``ROS23.advance``): landed on t_bound, a watched
#: crossing in the last step, the step budget spent; any other code is a failure (its message)
FUSED = {"ok": 0, "event": 1, "stalled": 2}


@dataclass(frozen=True)
class Scheme:
    """A registered integrator: name, solver class, whether it is implicit."""

    name: str
    solver: type[OdeSolver]
    implicit: bool
    description: str


SCHEMES: dict[str, Scheme] = {
    "radau": Scheme("radau", Radau, True, "Radau IIA order 5 (scipy), adaptive, implicit"),
    "rk4": Scheme("rk4", RK4, False, "classical Runge-Kutta 4, step from the stability limit"),
    "ros23": Scheme("ros23", ROS23, True, "Rosenbrock 2(3) (ode23s), adaptive, L-stable, one LU per step"),
}


def make_solver(name: str, fun: Callable, t0: float, y0: np.ndarray, t_bound: float,
                jac: Callable | None, rtol: float, atol: float, first_step: float | None = None,
                max_step: float = np.inf, step_kernel: Callable | None = None,
                advance_kernel: Callable | None = None) -> OdeSolver:
    """Build the registered solver ``name`` over [t0, t_bound] (``step_kernel``: a fused
    step for ``ros23``; ``advance_kernel``: its fused multi-step loop, ``ROS23.advance``)."""
    s = SCHEMES[name]
    if name == "ros23":
        return ROS23(fun, t0, y0, t_bound, jac=jac, rtol=rtol, atol=atol, first_step=first_step,
                     max_step=max_step, step_kernel=step_kernel, advance_kernel=advance_kernel)
    if s.implicit:
        kw = {"rtol": rtol, "atol": atol, "jac": jac, "max_step": max_step}
        if first_step is not None:
            kw["first_step"] = min(first_step, t_bound - t0)
        return s.solver(fun, t0, y0, t_bound, **kw)
    return s.solver(fun, t0, y0, t_bound, jac=jac, max_step=max_step)


# --------------------------------------------------------------------------- solver state

#: dense-output classes a solver may hold between steps, by name (restored from data only)
_DENSE = {c.__name__: c for c in (RadauDenseOutput, _HermiteDense)}
_CALLABLE = (types.FunctionType, types.MethodType, types.BuiltinFunctionType, types.BuiltinMethodType)


def solver_state(solver: OdeSolver) -> dict:
    """The data of a steppable solver (step size, error history, Jacobian, LU factors, dense
    output, counters) as plain values and arrays; its functions are left out and remade by
    ``restore_solver`` around the same right-hand side."""
    out: dict = {}
    for k, v in vars(solver).items():
        if isinstance(v, _CALLABLE) or callable(v) and not isinstance(v, DenseOutput):
            continue
        if isinstance(v, DenseOutput):
            if type(v).__name__ not in _DENSE:
                raise TypeError(f"cannot save a dense output of type {type(v).__name__}")
            v = {"dense_output": type(v).__name__, "data": {dk: dv for dk, dv in vars(v).items()}}
        out[k] = v
    return out


def restore_solver(solver: OdeSolver, state: dict) -> OdeSolver:
    """Put the data of ``solver_state`` into ``solver`` (a new solver of the same class)."""
    for k, v in state.items():
        if isinstance(v, dict) and "dense_output" in v:
            cls = _DENSE[v["dense_output"]]
            d = cls.__new__(cls)
            vars(d).update(v["data"])
            v = d
        setattr(solver, k, v)
    return solver


# --------------------------------------------------------------------------- stepper


@dataclass(frozen=True)
class Event:
    """An event g(t, y) = 0 as in ``solve_ivp``: found where g changes sign over a step in
    ``direction`` (+1 rising, -1 falling, 0 either) and located by root finding (Brent) on the
    step's dense output (at the step's start where g was 0 there).
    ``count``: how many occurrences are recorded (then the event is no longer watched);
    ``terminal``: the stepper stops there (``Stepper.t`` is then the event's time)."""

    fun: Callable[[float, np.ndarray], float]
    direction: float = 0.0
    terminal: bool = False
    count: int = 1
    component: int | None = None  # fun is y[component] - level: a fused solver loop can watch it
    level: float = 0.0


class Stepper:
    """One solver of ``SCHEMES`` carried across successive intervals: ``advance_to(t1)`` steps
    it until it lands on t1 (its bound is moved on, so step size, Jacobian and LU carry over)
    and records the events met. ``t_events[i]`` / ``y_events[i]`` list the times and states of
    event i, as ``solve_ivp``'s do. ``reset(t, y)`` starts a new solver from a state (keeping
    the last step size as its first)."""

    def __init__(self, scheme: str, fun: Callable, jac: Callable | None, t0: float, y0: np.ndarray,
                 rtol: float, atol: float, step_kernel: Callable | None = None,
                 events: tuple[Event, ...] = (), max_steps: int = 20000,
                 advance_kernel: Callable | None = None) -> None:
        self.scheme, self.fun, self.jac, self.step_kernel = scheme, fun, jac, step_kernel
        self.advance_kernel = advance_kernel
        self.rtol, self.atol, self.max_steps = rtol, atol, max_steps
        self.events = tuple(events)
        self.t_events: list[list[float]] = [[] for _ in self.events]
        self.y_events: list[list[np.ndarray]] = [[] for _ in self.events]
        self.t, self.y = float(t0), np.array(y0, float)
        self.h: float | None = None
        self.steps = 0
        self.solver: OdeSolver | None = None

    def reset(self, t: float, y: np.ndarray) -> None:
        """Continue from (t, y) with a fresh solver (after a rejected coupling iterate)."""
        self.t, self.y, self.solver = t, np.array(y, float), None

    def _solver(self, t1: float) -> OdeSolver:
        s = self.solver
        if s is None or s.t != self.t:
            s = self.solver = make_solver(self.scheme, self.fun, self.t, self.y, t1, self.jac, self.rtol,
                                          self.atol, first_step=self.h, step_kernel=self.step_kernel,
                                          advance_kernel=self.advance_kernel)
        else:  # scipy's OdeSolver re-reads t_bound every step
            s.t_bound = t1
            s.status = "running"
        return s

    def advance_to(self, t1: float) -> np.ndarray:
        """Step to t1 and return the state there (through the solver's fused loop,
        ``ROS23.advance``, where it has one and every watched event is a component's level)."""
        s = self._solver(t1)
        n0 = self.steps
        while s.t < t1 - 1e-12 * max(1.0, t1):
            if self.steps - n0 > self.max_steps:
                self._stalled(t1, s.t)
            y_old = s.y
            watch = self._watch() if getattr(s, "_advance", None) is not None else None
            if watch is not None:
                n, status, msg, y_old = s.advance(t1, self.max_steps - (self.steps - n0), watch)
                self.steps += n
                if status not in (FUSED["ok"], FUSED["event"], FUSED["stalled"]):
                    self._failed(msg, s.t)
                if n and s.step_size > 0:
                    self.h = s.step_size
                if status != FUSED["event"]:
                    continue
            else:
                msg = s.step()
                self.steps += 1
                if s.status == "failed" or not np.all(np.isfinite(s.y)):
                    self._failed(msg, s.t)
                if s.step_size is not None and s.step_size > 0:
                    self.h = s.step_size
            te = self._find_events(s, y_old)
            if te is not None:  # a terminal event: stop there
                self.t, self.y, self.solver = te, s.dense_output()(te), None
                return self.y.copy()
        y = s.y.copy() if abs(s.t - t1) <= 1e-12 * max(1.0, t1) else s.dense_output()(t1)
        self.t, self.y = t1, y
        return y

    def _stalled(self, t1: float, t: float) -> None:
        raise NumericalError(
            f"wagon integrator stalled ({self.max_steps} steps without reaching t = {t1:.6g} s)", t,
            "the motion is diverging or extremely stiff: check the coupling scheme "
            "and the wagon parameters, or lower run.exchange_step")

    def _failed(self, msg: str | None, t: float) -> None:
        raise NumericalError(f"wagon integrator ({self.scheme}) failed: {msg or 'non-finite state'}",
                             t, "check the wagon parameters, or lower run.rtol / run.exchange_step")

    def _watch(self) -> tuple[int, float, float] | None:
        """(component, level, direction) of the one event still watched, (-1, 0, 0) for none;
        None where a fused loop cannot watch them (more than one, or a general function)."""
        live = [ev for i, ev in enumerate(self.events) if len(self.t_events[i]) < ev.count]
        if not live:
            return (-1, 0.0, 0.0)
        if len(live) > 1 or live[0].component is None:
            return None
        return (live[0].component, live[0].level, live[0].direction)

    def _find_events(self, s: OdeSolver, y_old: np.ndarray) -> float | None:
        """Record the events of the last step; the time of a terminal one, else None."""
        stop = None
        for i, ev in enumerate(self.events):
            if len(self.t_events[i]) >= ev.count:
                continue
            g0, g1 = ev.fun(s.t_old, y_old), ev.fun(s.t, s.y)
            falling, rising = g0 >= 0 > g1, g0 <= 0 < g1
            if not (falling if ev.direction < 0 else rising if ev.direction > 0 else falling or rising):
                continue
            dense = s.dense_output()
            te = brentq(lambda t, g=ev.fun, d=dense: g(t, d(t)), s.t_old, s.t) if g0 != 0 else s.t_old
            self.t_events[i].append(float(te))
            self.y_events[i].append(dense(te))
            if ev.terminal:
                stop = te if stop is None else min(stop, te)
        return stop

    def state(self) -> dict:
        """Plain data for a restart (``restore``)."""
        return {"t": self.t, "y": self.y.copy(), "h": self.h, "steps": self.steps,
                "t_events": [list(t) for t in self.t_events], "y_events": [list(y) for y in self.y_events],
                "solver": None if self.solver is None else solver_state(self.solver)}

    def restore(self, state: dict) -> None:
        """Back to a ``state()``; the solver is remade around this stepper's functions."""
        self.t, self.y, self.h, self.steps = state["t"], np.array(state["y"], float), state["h"], state["steps"]
        self.t_events = [list(t) for t in state["t_events"]]
        self.y_events = [[np.array(y, float) for y in ys] for ys in state["y_events"]]
        self.solver = None
        if state["solver"] is not None:
            self.solver = restore_solver(self._solver(self.t + 1.0), state["solver"])
