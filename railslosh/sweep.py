"""Parameter sweeps: ``railslosh sweep STUDY.toml``.

A study file names a base scenario (``base = "file.toml"``, relative to the study file, and/or
inline tables under ``[scenario]``), a ``[sweep]`` grid of overrides (lists; their cartesian
product is run) and optional ``[[case]]`` explicit cases (a ``name`` plus overrides). Every case
is validated before anything runs. Cases run in worker processes through one
``concurrent.futures.Executor`` code path: local process pools (``--workers``) or a Dask cluster
(``--scheduler``, via ``distributed.Client(address).get_executor()``).

Output: ``DIR/cases/<name>/`` (a normal run directory, see ``io/results.py``, plus
``case.json``), ``DIR/sweep.csv``, ``DIR/sweep.md`` and ``DIR/sweep.json``, rewritten after
every finished case. A re-run skips every case whose ``summary.json`` says complete and whose
recorded scenario equals the one resolved now. See docs/sweeps.md.
"""

from __future__ import annotations

import copy
import csv
import io
import itertools
import json
import multiprocessing
import os
import re
import sys
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

from .errors import ScenarioError
from .scenario import Scenario, apply_overrides, flatten, load_scenario, read_toml, scenario_from_dict

STUDY_KEYS = ("base", "name", "description", "scenario", "sweep", "case")
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._+-]*$")

#: summary.json keys shown per case in sweep.csv / sweep.md: (key, column header)
METRICS: tuple[tuple[str, str], ...] = (
    ("slosh_model", "slosh model"),
    ("liquid_mass_kg", "liquid mass [kg]"),
    ("stopping_distance_m", "stopping distance [m]"),
    ("stopping_time_s", "stopping time [s]"),
    ("max_deceleration_m_s2", "max deceleration [m/s²]"),
    ("mean_deceleration_m_s2", "mean deceleration [m/s²]"),
    ("max_abs_slosh_force_x_N", "peak slosh force F_x [N]"),
    ("max_abs_slosh_moment_y_Nm", "peak slosh moment M_y [N m]"),
    ("max_abs_carbody_pitch_rad", "peak car-body pitch [rad]"),
    ("wall_time_s", "wall time [s]"),
)


# --------------------------------------------------------------------------- study


@dataclass(frozen=True)
class Case:
    """One run of a study: its name, origin ('grid' or 'case'), overrides and scenario."""

    name: str
    kind: str
    overrides: dict[str, Any]
    scenario: Scenario


@dataclass
class Study:
    """A validated study: the resolved cases, the grid (key -> values) and where it came from."""

    path: Path
    name: str
    grid: dict[str, list]
    cases: list[Case]
    description: str = ""

    def override_keys(self) -> list[str]:
        """Every overridden key, grid keys first, in order of appearance."""
        keys = list(self.grid)
        for c in self.cases:
            keys += [k for k in c.overrides if k not in keys]
        return keys


def _deep_merge(a: dict, b: dict) -> dict:
    """``a`` updated recursively by ``b`` (new dict)."""
    out = copy.deepcopy(a)
    for k, v in b.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _set(data: dict, key: str, value: Any, where: str) -> None:
    node = data
    parts = key.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ScenarioError(f"{where}: {key}", value, f"'{p}' is not a section")
    node[parts[-1]] = copy.deepcopy(value)


def _fmt_value(v: Any, index: int) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return f"{v:g}"
    if isinstance(v, str):
        return v
    return f"v{index}"


def _grid_names(grid: dict[str, list]) -> list[tuple[str, dict[str, Any]]]:
    """(name, overrides) of every grid point; names like ``fill-0.3_viscosity-0.001``."""
    if not grid:
        return []
    short = [k.rsplit(".", 1)[-1] for k in grid]
    labels = [s if short.count(s) == 1 else k.replace(".", "-") for s, k in zip(short, grid, strict=True)]
    out = []
    for combo in itertools.product(*(list(enumerate(v)) for v in grid.values())):
        parts = [f"{lab}-{_fmt_value(v, i)}" for lab, (i, v) in zip(labels, combo, strict=True)]
        name = re.sub(r"[^A-Za-z0-9._+-]", "-", "_".join(parts))
        out.append((name, {k: v for k, (_, v) in zip(grid, combo, strict=True)}))
    return out


def _check_runnable(sc: Scenario, where: str) -> None:
    """What ``railslosh run`` checks before running, without building the slosh model."""
    from .simulation import output_every
    from .slosh import registry
    from .tank import build_tank

    try:
        models = registry()
        if sc.slosh.model not in models:
            raise ScenarioError("slosh.model", sc.slosh.model, "not available in this installation; "
                                f"available: {', '.join(sorted(models))}")
        build_tank(sc.tank)
        output_every(sc)
    except ScenarioError as exc:
        raise ScenarioError(f"{where}: {exc.key}", exc.value, exc.allowed) from None


def study_from_dict(raw: dict, path: Path, overrides: list[str] | None = None) -> Study:
    """Resolve and validate a study (``raw``: the parsed study TOML, ``path``: its file)."""
    for k in raw:
        if k not in STUDY_KEYS:
            raise ScenarioError(k, raw[k], f"unknown study setting; allowed: {', '.join(STUDY_KEYS)}")
    data: dict = {}
    if "base" in raw:
        if not isinstance(raw["base"], str):
            raise ScenarioError("base", raw["base"], "expected a file name (relative to the study)")
        data = read_toml(path.parent / raw["base"], "base")
    inline = raw.get("scenario", {})
    if not isinstance(inline, dict):
        raise ScenarioError("scenario", inline, "expected scenario tables, e.g. [scenario.liquid]")
    data = _deep_merge(data, inline)
    apply_overrides(data, overrides)

    sweep = raw.get("sweep", {})
    if not isinstance(sweep, dict):
        raise ScenarioError("sweep", sweep, 'expected a table of lists, e.g. "liquid.fill" = [0.3, 0.5]')
    grid = flatten(sweep)
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            raise ScenarioError(f"sweep.{k}", v, "expected a non-empty list of values")
    specs: list[tuple[str, str, dict]] = [(n, "grid", o) for n, o in _grid_names(grid)]
    explicit = raw.get("case", [])
    if not isinstance(explicit, list) or not all(isinstance(c, dict) for c in explicit):
        raise ScenarioError("case", explicit, "expected [[case]] tables")
    for i, c in enumerate(explicit):
        name = c.get("name")
        if not isinstance(name, str) or not _NAME_RE.match(name):
            raise ScenarioError(f"case[{i}].name", name,
                                "required: letters, digits and . _ + - (it names a directory)")
        specs.append((name, "case", flatten({k: v for k, v in c.items() if k != "name"})))
    if not specs:
        specs.append(("base", "case", {}))
    seen: set[str] = set()
    cases = []
    for name, kind, ov in specs:
        if name in seen:
            raise ScenarioError(f"case '{name}'", name, "duplicate case name")
        seen.add(name)
        where = f"case '{name}'"
        d = copy.deepcopy(data)
        for k, v in ov.items():
            _set(d, k, v, where)
        try:
            sc = scenario_from_dict(d)
        except ScenarioError as exc:
            raise ScenarioError(f"{where}: {exc.key}", exc.value, exc.allowed) from None
        _check_runnable(sc, where)
        cases.append(Case(name, kind, ov, sc))
    name = raw.get("name", path.stem)
    return Study(path, str(name), grid, cases, str(raw.get("description", "")))


def load_study(path: str | Path, overrides: list[str] | None = None) -> Study:
    """Read and validate a study file; ``overrides`` (``--set``) change the base scenario."""
    p = Path(path)
    return study_from_dict(read_toml(p, "STUDY"), p, overrides)


# --------------------------------------------------------------------------- executors


#: BLAS / OpenMP thread-pool sizes, read once when the libraries load (numba's is set per case)
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _mp_context() -> multiprocessing.context.BaseContext:
    """forkserver where available (no fork of a threaded parent), else spawn.

    The forkserver is started with one BLAS / OpenMP thread (THREAD_VARS the user has not set):
    the wagon's matrices are small, and N workers each starting a thread per core would
    oversubscribe the cores. Numba's threads are set per case (cores // workers).
    """
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    if ctx.get_start_method() == "forkserver":
        from multiprocessing import forkserver

        ctx.set_forkserver_preload(["railslosh.sweep", "railslosh.simulation", "railslosh.slosh",
                                    "railslosh.tank", "railslosh.io.timeseries"])
        added = {k: "1" for k in THREAD_VARS if k not in os.environ}
        os.environ.update(added)
        try:
            forkserver.ensure_running()  # inherits the environment now; a running one is kept
        finally:
            for k in added:
                os.environ.pop(k, None)
    return ctx


class SlotPool(Executor):
    """``workers`` single-process ``ProcessPoolExecutor``s behind one Executor.

    A plain ``ProcessPoolExecutor`` whose worker dies breaks as a whole and fails every case in
    flight; here only the slot running that case breaks. Its future raises
    ``BrokenProcessPool``, the slot is replaced, and the other cases go on.
    """

    def __init__(self, workers: int) -> None:
        n = max(1, workers)
        self._ctx = _mp_context()
        self._pools: list[ProcessPoolExecutor | None] = [None] * n
        self._busy = [False] * len(self._pools)
        self._pending: deque[tuple[Future, Callable, tuple, dict]] = deque()
        self._cv = threading.Condition(threading.RLock())
        self._closed = False

    def submit(self, fn: Callable, /, *args: Any, **kwargs: Any) -> Future:
        fut: Future = Future()
        with self._cv:
            if self._closed:
                raise RuntimeError("cannot submit after shutdown")
            self._pending.append((fut, fn, args, kwargs))
            self._dispatch()
        return fut

    def _pool(self, i: int) -> ProcessPoolExecutor:
        if self._pools[i] is None:
            self._pools[i] = ProcessPoolExecutor(1, mp_context=self._ctx)
        return self._pools[i]  # type: ignore[return-value]

    def _drop(self, i: int) -> None:
        pool, self._pools[i] = self._pools[i], None
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)

    def _dispatch(self) -> None:
        with self._cv:
            while self._pending and not all(self._busy):
                i = self._busy.index(False)
                fut, fn, args, kwargs = self._pending.popleft()
                if not fut.set_running_or_notify_cancel():
                    continue
                self._busy[i] = True
                try:
                    try:
                        inner = self._pool(i).submit(fn, *args, **kwargs)
                    except BrokenProcessPool:  # the idle worker had died: a fresh one
                        self._drop(i)
                        inner = self._pool(i).submit(fn, *args, **kwargs)
                except BaseException as exc:
                    self._busy[i] = False
                    fut.set_exception(exc)
                    continue
                inner.add_done_callback(partial(self._done, i, fut))
            self._cv.notify_all()

    def _done(self, i: int, outer: Future, inner: Future) -> None:
        with self._cv:
            exc = None if inner.cancelled() else inner.exception()
            if isinstance(exc, BrokenProcessPool):
                self._drop(i)
            self._busy[i] = False
            if inner.cancelled():
                outer.set_exception(RuntimeError("cancelled"))
            elif exc is not None:
                outer.set_exception(exc)
            else:
                outer.set_result(inner.result())
            self._dispatch()

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        with self._cv:
            self._closed = True
            if cancel_futures:
                while self._pending:
                    self._pending.popleft()[0].cancel()
            if wait:
                self._cv.wait_for(lambda: not self._pending and not any(self._busy))
            pools = list(self._pools)
        for p in pools:
            if p is not None:
                p.shutdown(wait=wait, cancel_futures=cancel_futures)


def run_case(name: str, scenario: dict, announce: bool = False, threads: int | None = None) -> dict:
    """Worker: simulate one case (with ``threads`` numba threads, if given); return its summary
    and time series, or its error."""
    from .simulation import simulate

    if threads:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    pid = os.getpid()
    if announce:
        print(f"railslosh sweep: start {name} (pid {pid})", file=sys.stderr, flush=True)
    try:
        res = simulate(scenario_from_dict(scenario))
    except Exception as exc:
        return {"name": name, "pid": pid, "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc()}
    return {"name": name, "pid": pid, "summary": res.summary, "timeseries": res.timeseries}


# --------------------------------------------------------------------------- sweep


@dataclass
class Outcome:
    """What became of one case: status 'ok', 'reused', 'failed', 'lost', 'interrupted' or
    'pending'."""

    case: Case
    status: str = "pending"
    summary: dict | None = None
    error: str | None = None


@dataclass
class SweepResult:
    """All outcomes of a sweep and its output directory."""

    out: Path
    outcomes: list[Outcome] = field(default_factory=list)
    interrupted: bool = False

    @property
    def exit_code(self) -> int:
        if self.interrupted:
            return 130
        return 0 if all(o.status in ("ok", "reused") for o in self.outcomes) else 1


def case_dir(out: Path, name: str) -> Path:
    return out / "cases" / name


def completed_summary(folder: Path, scenario: Scenario) -> dict | None:
    """The summary of a complete earlier run of ``scenario`` in ``folder``, else None."""
    s = folder / "summary.json"
    if not (s.is_file() and (folder / "timeseries.nc").is_file()):
        return None
    try:
        summary = json.loads(s.read_text())
        prev = load_scenario(folder / "scenario.toml")
    except (OSError, ValueError):  # ScenarioError and JSONDecodeError are ValueErrors
        return None
    return summary if summary.get("complete") is True and prev == scenario else None


def _atomic_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


def _resolved(sc: Scenario, key: str) -> Any:
    node: Any = sc
    for p in key.split("."):
        node = getattr(node, p, None)
    if isinstance(node, list):
        return json.dumps([x.model_dump() if hasattr(x, "model_dump") else x for x in node])
    return node


def _metrics(keys: list[str]) -> list[tuple[str, str]]:
    """METRICS without the slosh model where it is an override column already."""
    return [m for m in METRICS if not (m[0] == "slosh_model" and "slosh.model" in keys)]


def _rows(study: Study, outcomes: Iterable[Outcome]) -> tuple[list[str], list[list[Any]]]:
    keys = study.override_keys()
    metrics = _metrics(keys)
    header = ["case", "status"] + keys + [m for m, _ in metrics] + ["error"]
    rows = []
    for o in outcomes:
        s = o.summary or {}
        rows.append([o.case.name, o.status] + [_resolved(o.case.scenario, k) for k in keys]
                    + [s.get(m) for m, _ in metrics] + [o.error or ""])
    return header, rows


def _md_cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v).replace("|", "\\|").replace("\n", " ")


def write_tables(study: Study, out: Path, outcomes: list[Outcome]) -> None:
    """Write sweep.csv, sweep.md and sweep.json (atomically)."""
    header, rows = _rows(study, outcomes)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows([["" if v is None else v for v in r] for r in rows])
    _atomic_text(out / "sweep.csv", buf.getvalue())
    keys = study.override_keys()
    pretty = header[: 2 + len(keys)] + [h for _, h in _metrics(keys)] + ["error"]
    counts: dict[str, int] = {}
    for o in outcomes:
        counts[o.status] = counts.get(o.status, 0) + 1
    md = [f"# Sweep: {study.name}", "", f"Study file: `{study.path}`. "
          + ", ".join(f"{n} {k}" for k, n in sorted(counts.items())) + ".", "",
          "| " + " | ".join(pretty) + " |", "|" + "---|" * len(pretty)]
    md += ["| " + " | ".join(_md_cell(v) for v in r) + " |" for r in rows]
    _atomic_text(out / "sweep.md", "\n".join(md) + "\n")
    doc = {
        "study": str(study.path), "name": study.name, "description": study.description,
        "grid": study.grid, "override_keys": study.override_keys(),
        "cases": [{"name": o.case.name, "kind": o.case.kind, "overrides": o.case.overrides,
                   "dir": f"cases/{o.case.name}", "status": o.status, "error": o.error}
                  for o in outcomes],
    }
    _atomic_text(out / "sweep.json", json.dumps(doc, indent=2, default=str) + "\n")


def _finish(case: Case, payload: dict, out: Path) -> Outcome:
    """Write a worker's result into the case directory; the Outcome."""
    from .io.results import write_run
    from .simulation import Result

    folder = case_dir(out, case.name)
    folder.mkdir(parents=True, exist_ok=True)
    if "summary" not in payload:
        (folder / "summary.json").unlink(missing_ok=True)
        _atomic_text(folder / "error.txt", payload.get("traceback") or payload["error"])
        return Outcome(case, "failed", None, payload["error"])
    (folder / "error.txt").unlink(missing_ok=True)
    summary = payload["summary"]
    write_run(Result(case.scenario, summary, payload["timeseries"]), folder,
              figures=case.scenario.output.figures)
    if summary.get("complete"):
        return Outcome(case, "ok", summary)
    why = summary.get("error") or ("interrupted" if summary.get("interrupted") else "incomplete")
    return Outcome(case, "failed", summary, why)


class _Progress:
    """Rich progress bar on a terminal, one log line per event otherwise (or nothing)."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.enabled, self.total, self.done = enabled, total, 0
        self.rich = None
        if enabled and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self.rich = Progress(TextColumn("[bold]railslosh sweep"), BarColumn(), MofNCompleteColumn(),
                                 TimeElapsedColumn(), TextColumn("{task.description}"),
                                 console=Console(stderr=True))
            self.task = self.rich.add_task("", total=total)
            self.rich.start()

    def log(self, text: str) -> None:
        if self.rich is not None:
            self.rich.console.print(text)
        elif self.enabled:
            print(f"railslosh sweep: {text}", file=sys.stderr, flush=True)

    def finished(self, o: Outcome) -> None:
        self.done += 1
        s = o.summary or {}
        d = s.get("stopping_distance_m")
        if isinstance(d, float):
            extra = f"stopping distance {d:.3f} m"
        elif o.summary is not None and not s.get("stopped") and not o.error:
            extra = f"not stopped by t = {s.get('end_time_s', float('nan')):g} s"
        else:
            extra = o.error or ""
        wall = s.get("wall_time_s")
        wall_txt = f" wall {wall:.1f} s" if isinstance(wall, float) and o.status == "ok" else ""
        self.log(f"[{self.done}/{self.total}] {o.case.name}: {o.status}{wall_txt}  {extra}")
        if self.rich is not None:
            self.rich.update(self.task, completed=self.done, description=o.case.name)

    def close(self) -> None:
        if self.rich is not None:
            self.rich.stop()


def _lost(exc: BaseException) -> bool:
    return isinstance(exc, BrokenProcessPool) or type(exc).__name__ == "KilledWorker"


def run_sweep(study: Study, out: str | Path, workers: int | None = None,
              scheduler: str | None = None, executor: Executor | None = None,
              progress: bool = True, force: bool = False) -> SweepResult:
    """Run every case of ``study`` not already complete in ``out``; write the tables.

    ``executor``: any ``concurrent.futures.Executor`` (kept open); else a Dask client's
    executor when ``scheduler`` is an address, else a :class:`SlotPool` of ``workers``
    processes (default ``os.cpu_count()``).
    """
    out = Path(out)
    outcomes = []
    for case in study.cases:
        prev = None if force else completed_summary(case_dir(out, case.name), case.scenario)
        outcomes.append(Outcome(case, "reused", prev) if prev else Outcome(case))
    result = SweepResult(out, outcomes)
    todo = [o for o in outcomes if o.status == "pending"]
    client = None
    own = executor is None
    n = 1
    if todo and executor is None and scheduler:  # connect before anything is written
        try:
            from distributed import Client
        except ImportError:
            raise ScenarioError("--scheduler", scheduler, "needs the optional Dask extra: "
                                "pip install 'railslosh[dask]'") from None
        try:
            client = Client(scheduler, timeout=10)
        except (OSError, TimeoutError) as exc:
            raise ScenarioError("--scheduler", scheduler, f"cannot connect: {exc}") from None
        executor = client.get_executor(pure=False)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    for case in study.cases:
        folder = case_dir(out, case.name)
        folder.mkdir(exist_ok=True)
        _atomic_text(folder / "case.json", json.dumps(
            {"name": case.name, "kind": case.kind, "overrides": case.overrides}, indent=2) + "\n")
    write_tables(study, out, outcomes)
    prog = _Progress(len(outcomes), progress)
    for o in outcomes:
        if o.status == "reused":
            prog.finished(o)
    if not todo:
        prog.close()
        return result
    if client is not None:
        prog.log(f"{len(todo)} case(s) on the Dask cluster at {scheduler}; output in {out}/")
    elif executor is None:
        n = min(workers or os.cpu_count() or 1, len(todo))
        executor = SlotPool(n)
        prog.log(f"{len(todo)} case(s) to run on {n} worker process(es); output in {out}/")
    announce = progress and prog.rich is None
    threads = max(1, (os.cpu_count() or 1) // n) if isinstance(executor, SlotPool) else None
    try:
        futs = {executor.submit(run_case, o.case.name, o.case.scenario.model_dump(), announce,
                                threads): o for o in todo}
        for fut in as_completed(futs):
            o = futs[fut]
            try:
                payload = fut.result()
                new = _finish(o.case, payload, out)
            except Exception as exc:  # the worker died, or writing failed
                status = "lost" if _lost(exc) else "failed"
                msg = "worker process died" if status == "lost" else f"{type(exc).__name__}: {exc}"
                new = Outcome(o.case, status, None, f"{msg}; re-run the sweep to redo this case")
            o.status, o.summary, o.error = new.status, new.summary, new.error
            write_tables(study, out, outcomes)
            prog.finished(o)
    except KeyboardInterrupt:
        result.interrupted = True
        for o in todo:
            if o.status == "pending":
                o.status, o.error = "interrupted", "sweep interrupted"
        write_tables(study, out, outcomes)
        if own:
            executor.shutdown(wait=False, cancel_futures=True)
            own = False
    finally:
        prog.close()
        if own:
            executor.shutdown(wait=True)
        if client is not None:
            client.close()
    return result


# --------------------------------------------------------------------------- CLI


def cmd_sweep(args: Any) -> int:
    """``railslosh sweep``: validate every case, run, write the tables; the exit code."""
    study = load_study(args.study, args.set)
    keys = set(study.override_keys())
    for item in args.set:
        k = item.split("=", 1)[0].strip()
        if k in keys:
            print(f"railslosh sweep: warning: --set {k} is overridden where the study sets it",
                  file=sys.stderr)
    if args.workers is not None and args.workers < 1:
        raise ScenarioError("--workers", args.workers, "must be >= 1")
    out = Path(args.out) if args.out else Path("runs") / study.name
    if args.dry_run:
        for c in study.cases:
            ov = ", ".join(f"{k}={v!r}" for k, v in c.overrides.items())
            print(f"{c.name}\t{c.kind}\t{ov}")
        return 0
    t0 = time.perf_counter()
    res = run_sweep(study, out, workers=args.workers, scheduler=args.scheduler,
                    progress=not args.quiet, force=args.force)
    if not args.quiet:
        bad = [o for o in res.outcomes if o.status not in ("ok", "reused")]
        print(f"railslosh sweep: {len(res.outcomes) - len(bad)}/{len(res.outcomes)} case(s) complete "
              f"in {time.perf_counter() - t0:.1f} s; tables in {out}/sweep.csv, sweep.md", file=sys.stderr)
        for o in bad:
            print(f"railslosh sweep: {o.case.name}: {o.status}: {o.error}", file=sys.stderr)
    return res.exit_code


def add_parser(sub: Any) -> None:
    """Add ``railslosh sweep`` to the CLI's subparsers."""
    p = sub.add_parser("sweep", help="run a study: a grid and list of cases, in parallel")
    p.add_argument("study", help="study TOML file (see docs/sweeps.md)")
    p.add_argument("--out", help="output directory (default: runs/<study name>)")
    p.add_argument("--workers", type=int, help="local worker processes (default: CPU count)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on a Dask cluster, e.g. tcp://host:8786 (needs railslosh[dask])")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a setting of the base scenario (the sweep's own keys win)")
    p.add_argument("--force", action="store_true", help="re-run cases that are already complete")
    p.add_argument("--dry-run", action="store_true", help="list the validated cases and exit")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=cmd_sweep)
