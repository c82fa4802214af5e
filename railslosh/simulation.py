"""Simulation: stop time, wall clock, callbacks (schedule + action) around a model.

Oceananigans-style: the model advances by ``dt``; every periodic action (output, progress,
checkpoint) is a ``Callback(schedule, action)``. ``simulate(scenario)`` plans and builds the
whole run (``build.py``), runs it, and returns its summary and time series.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from .errors import NumericalError
from .outputs import Record

if TYPE_CHECKING:
    from .build import Plan
    from .io.checkpoint import Checkpoint


class Model(Protocol):
    """What a Simulation runs: a model that owns its state and advances by ``dt``.

    ``sample()``: named outputs now (``outputs.OUTPUTS``); ``events()``: stop time (s) and
    distance (m) or None; ``info()``: static figures for the summary; ``diagnostics()``: the
    slosh model's summary figures; ``checkpoint()`` / ``restore(state)``: the whole state as
    plain data (numbers, strings, arrays, in dicts, lists and tuples).
    """

    t: float

    def advance(self, dt: float) -> None: ...
    def sample(self) -> dict: ...
    def events(self) -> dict: ...
    def info(self) -> dict: ...
    def diagnostics(self) -> dict: ...
    def checkpoint(self) -> dict: ...
    def restore(self, state: dict) -> None: ...


@dataclass(frozen=True)
class IterationInterval:
    """Fires every ``n`` iterations (and at iteration 0)."""

    n: int

    def __call__(self, sim: Simulation) -> bool:
        return sim.iteration % self.n == 0


@dataclass
class Callback:
    """An action run whenever its schedule fires."""

    schedule: Callable[[Simulation], bool]
    action: Callable[[Simulation], None]
    name: str = ""


class StopRequest:
    """A stop asked for from outside the time loop (a signal handler): the loop ends after
    the current exchange step, as after Ctrl-C. Setting a flag rather than raising keeps the
    interrupt out of library code (numba's cache loader turns a KeyboardInterrupt raised
    inside it into a SystemError)."""

    requested = False

    @classmethod
    def request(cls) -> None:
        cls.requested = True


@dataclass
class Simulation:
    """Runs ``model.advance(dt)`` to ``stop_time``, calling the callbacks on their schedules.

    Ctrl-C (KeyboardInterrupt) or a NumericalError ends the run early: ``interrupted`` /
    ``error`` say so, and what was computed so far stays available. ``consistent`` is False
    when the run ended inside a step or its callbacks (the state is then not a restart point).
    A restarted run sets ``iteration`` and ``wall_time`` from its checkpoint.
    On a model already advanced, ``iteration`` starts at the model's step (t / dt), so that
    ``run()`` goes on to ``stop_time``.
    """

    model: Model
    stop_time: float
    dt: float
    callbacks: list[Callback] = field(default_factory=list)
    wall_time_limit: float | None = None
    iteration: int = 0
    interrupted: bool = False
    error: Exception | None = None
    wall_time: float = 0.0
    consistent: bool = True
    _t0: float | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        # a model already advanced (a second Simulation on the same model): go on from its time
        # to stop_time, not n_steps more (``iteration`` counts exchange steps from t = 0)
        if self.iteration == 0 and self.model.t > 0.5 * self.dt:
            self.iteration = int(round(self.model.t / self.dt))

    @property
    def time(self) -> float:
        return self.model.t

    @property
    def n_steps(self) -> int:
        return int(round(self.stop_time / self.dt))

    @property
    def elapsed(self) -> float:
        """Wall time of the run so far, s (earlier sessions of a restarted run included)."""
        return self.wall_time + (time.perf_counter() - self._t0 if self._t0 is not None else 0.0)

    def _fire(self) -> None:
        for cb in self.callbacks:
            if cb.schedule(self):
                cb.action(self)

    def run(self) -> Simulation:
        t0 = self._t0 = time.perf_counter()
        try:
            if self.iteration == 0:
                self.consistent = False
                self._fire()
                self.consistent = True
            while self.iteration < self.n_steps:
                self.consistent = False
                self.model.advance(self.dt)
                self.iteration += 1
                self._fire()
                self.consistent = True
                if StopRequest.requested or (self.wall_time_limit and time.perf_counter() - t0 > self.wall_time_limit):
                    self.interrupted = True
                    break
        except KeyboardInterrupt:
            self.interrupted = True
        except NumericalError as exc:
            self.error = exc
        self.wall_time += time.perf_counter() - t0
        self._t0 = None
        return self

    @property
    def complete(self) -> bool:
        return self.iteration >= self.n_steps and not self.interrupted and self.error is None


class Recorder:
    """Collects the model's samples into a ``Record``; the output writer's action."""

    def __init__(self, record: Record | None = None) -> None:
        self.record = record if record is not None else Record()

    def __call__(self, sim: Simulation) -> None:
        self.record.append(sim.iteration, sim.model.sample())


@dataclass
class Result:
    """A finished (or interrupted) run: ``summary`` (dict) and ``timeseries`` (xarray.Dataset)."""

    scenario: object
    summary: dict
    timeseries: object
    simulation: Simulation | None = None


def simulate(scenario, callbacks: list[Callback] | None = None, wall_time_limit: float | None = None,
             fields_dir: Path | None = None, checkpoint_dir: Path | None = None,
             restart: Checkpoint | None = None, model: Model | None = None, plan: Plan | None = None,
             workers: int = 1, scheduler: str | None = None, setup_time: float | None = None) -> Result:
    """Run a scenario in memory and return its Result (``.summary``, ``.timeseries``).

    ``fields_dir``: where the CFD fields go at ``output.fields_interval`` (VTK, ``io/fields.py``).
    ``checkpoint_dir``: where ``checkpoint.npz`` goes every ``output.checkpoint_interval`` and
    when the run ends or is stopped between two exchange steps (``io/checkpoint.py``).
    ``restart``: a ``Checkpoint`` (``io.checkpoint.load_checkpoint``) to continue from; the
    scenario must be the checkpointed one but for the settings a restart may change
    (ScenarioError otherwise). ``plan`` / ``model``: what ``build.build(scenario)`` made, when
    the caller built it already (the CLI does, to validate before anything is written).
    ``workers``: the processes a train's CFD wagons run in (``build.build_model``; the results
    do not depend on it), or ``scheduler`` the Dask cluster they run on; the model built here
    has its workers closed when the run ends, on error or interrupt too (a model passed in is
    the caller's to close).
    """
    from .build import build_model
    from .build import plan as make_plan
    from .io.checkpoint import check_restart

    plan = plan or make_plan(scenario)
    if restart is not None:
        check_restart(scenario, restart)
    own = model is None
    t0 = time.perf_counter()
    model = build_model(plan, workers, scheduler) if own else model
    setup_time = time.perf_counter() - t0 if own else setup_time
    try:
        return _simulate(scenario, plan, model, callbacks, wall_time_limit, fields_dir, checkpoint_dir, restart,
                         setup_time)
    finally:
        if own and callable(getattr(model, "close", None)):
            model.close()


def warm_up(model: Model, dt: float) -> None:
    """One exchange step taken and undone (checkpoint, ``advance(dt)``, restore): every kernel
    the time loop calls is compiled before the loop and its progress line start. ``restore``
    continues bit for bit (the restart's contract), so the run is the one it would have been."""
    import copy

    saved = copy.deepcopy(model.checkpoint())
    model.advance(dt)
    model.restore(saved)


def _simulate(scenario, plan: Plan, model: Model, callbacks, wall_time_limit, fields_dir, checkpoint_dir,
              restart, setup_time: float | None = None) -> Result:
    """``simulate``'s run of a built model."""
    from .io.checkpoint import CheckpointWriter

    rec = Recorder()
    if restart is not None:
        model.restore(restart.state)
        rec = Recorder(Record.from_arrays(restart.record))
    cbs = [Callback(IterationInterval(plan.output_every), rec, "output")]
    fields = None
    if plan.fields_every is not None and fields_dir is not None:
        from .io.fields import FieldWriter

        fields = FieldWriter(fields_dir, plan.tank)
        if restart is not None and restart.fields is not None:
            fields.restore(restart.fields)
        cbs.append(Callback(IterationInterval(plan.fields_every), fields, "fields"))
    cbs += callbacks or []
    writer = None
    if checkpoint_dir is not None:  # last: the checkpoint holds what the writers above did this step
        writer = CheckpointWriter(checkpoint_dir, scenario, rec.record, fields)
        cbs.append(Callback(IterationInterval(plan.checkpoint_every), writer, "checkpoint"))
    sim = Simulation(model, plan.end_time, plan.dt, cbs, wall_time_limit=wall_time_limit)
    if restart is not None:
        sim.iteration, sim.wall_time = restart.iteration, restart.wall_time
    sim.run()
    if writer is not None and sim.error is None and sim.consistent:
        writer.final(sim)
    if rec.record.last_iteration() is None or rec.record.last_iteration() < sim.iteration:
        rec(sim)
    return result_of(plan, model, rec.record, sim, setup_time)


def result_of(plan: Plan, model: Model, record: Record, sim: Simulation, setup_time: float | None = None) -> Result:
    """The summary and time series of a run from its record (names only, no state vectors)."""
    from .io.timeseries import run_attrs, to_dataset
    from .scenario import to_toml
    from .summary import summarize

    arrays = record.arrays()
    arrays["time"] = arrays["iteration"] * plan.dt
    status = {"complete": sim.complete, "wall_time_s": sim.wall_time, "error": sim.error,
              "interrupted": sim.interrupted, "setup_time_s": setup_time}
    summary = summarize(plan.case, arrays, model.info(), model.events(), model.diagnostics(), status)
    extra = getattr(model, "extra_outputs", None)
    attrs = run_attrs(to_toml(plan.scenario, comments=False), plan.scenario.slosh.model, summary)
    return Result(plan.scenario, summary, to_dataset(arrays, plan.dt, extra, attrs), sim)
