"""Running a sweep: the worker function, each case's outcome, the tables and the progress output.

Cases run in worker processes through one ``concurrent.futures.Executor`` code path: local
process pools (``--workers``, :class:`~railslosh.sweep.pool.SlotPool`) or a Dask cluster
(``--scheduler``, via ``distributed.Client(address).get_executor()``).

Output: ``DIR/cases/<name>/`` (a normal run directory, see ``io/results.py``, plus
``case.json``), ``DIR/sweep.csv``, ``DIR/sweep.md`` and ``DIR/sweep.json``, rewritten after
every finished case. A re-run skips every case whose ``summary.json`` says complete and whose
recorded scenario equals the one resolved now. See docs/sweeps.md.
"""

from __future__ import annotations

import csv
import io
import json
import os
import sys
import traceback
from collections.abc import Iterable
from concurrent.futures import Executor, Future, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import cannot_write
from ..io.atomic import atomic_text
from ..scenario import Scenario, load_scenario, scenario_from_dict
from ..summary import SWEEP_KEYS, TRAIN_SWEEP_KEYS, header, shown, shown_header
from ..train_dask import connect
from .pool import SlotPool
from .study import Case, Study

#: summary.json keys shown per case in sweep.csv / sweep.md: (key, column header), from the summary schema
METRICS: tuple[tuple[str, str], ...] = tuple((k, header(k)) for k in SWEEP_KEYS)
#: the same for a study of trains (its cases have train.vehicles)
TRAIN_METRICS: tuple[tuple[str, str], ...] = tuple((k, header(k)) for k in TRAIN_SWEEP_KEYS)


def run_case(name: str, scenario: dict, announce: bool = False, threads: int | None = None) -> dict:
    """Worker: simulate one case (with ``threads`` numba threads, if given); return its summary
    and time series, or its error."""
    from ..simulation import simulate

    if threads:  # a SlotPool worker (a Dask worker's threads are its own)
        _numba_threads(threads)
    pid = os.getpid()
    if announce:
        print(f"railslosh sweep: start {name} (pid {pid})", file=sys.stderr, flush=True)
    try:
        res = simulate(scenario_from_dict(scenario))
    except Exception as exc:
        why = cannot_write(exc) if isinstance(exc, OSError) else f"{type(exc).__name__}: {exc}"
        return {"name": name, "pid": pid, "error": why, "traceback": traceback.format_exc()}
    return {"name": name, "pid": pid, "summary": res.summary, "timeseries": res.timeseries}


def threads_per_case(workers: int) -> int:
    """Numba threads of each case when ``workers`` local worker processes share the cores."""
    return max(1, (os.cpu_count() or 1) // workers)


def _numba_threads(threads: int) -> None:
    """Numba's thread count in a local worker process. The first call starts numba's threads,
    and numba guards that with a multiprocessing RLock of the default context, which in a
    forkserver worker is a named semaphore registered with the resource tracker: terminated
    with a sweep, the worker leaves it "leaked" (a warning at shutdown). The worker starts
    no processes of its own, so its default context is made 'fork' first, whose locks are
    anonymous."""
    import multiprocessing

    import numba

    method = multiprocessing.get_start_method(allow_none=True)
    if method != "fork" and "fork" in multiprocessing.get_all_start_methods():
        multiprocessing.set_start_method("fork", force=True)
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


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


def _resolved(sc: Scenario, key: str) -> Any:
    node: Any = sc
    for p in key.split("."):
        node = getattr(node, p, None)
    if isinstance(node, list):
        return json.dumps([x.model_dump() if hasattr(x, "model_dump") else x for x in node])
    return node


def _metrics(keys: list[str], train: bool = False) -> list[tuple[str, str]]:
    """METRICS (a train study's TRAIN_METRICS) without the slosh model where it is an override
    column already."""
    return [m for m in (TRAIN_METRICS if train else METRICS) if not (m[0] == "slosh_model" and "slosh.model" in keys)]


def _is_train(study: Study) -> bool:
    """Whether the study's cases are trains (a [train] table with vehicles)."""
    return any(c.scenario.train.vehicles for c in study.cases)


def _rows(study: Study, outcomes: Iterable[Outcome]) -> tuple[list[str], list[list[Any]]]:
    keys = study.override_keys()
    metrics = _metrics(keys, _is_train(study))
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
    atomic_text(out / "sweep.csv", buf.getvalue())
    keys = study.override_keys()
    metrics = _metrics(keys, _is_train(study))
    pretty = header[: 2 + len(keys)] + [shown_header(m) for m, _ in metrics] + ["error"]
    first = 2 + len(keys)  # sweep.md: the metrics in the units people read (sweep.csv keeps SI)
    shown_rows = [r[:first] + [shown(m, v) if v is not None else None for (m, _), v in
                               zip(metrics, r[first:first + len(metrics)], strict=True)] + r[first + len(metrics):]
                  for r in rows]
    counts: dict[str, int] = {}
    for o in outcomes:
        counts[o.status] = counts.get(o.status, 0) + 1
    md = [f"# Sweep: {study.name}", "", f"Study file: `{study.path}`. "
          + ", ".join(f"{n} {k}" for k, n in sorted(counts.items())) + ".", "",
          "| " + " | ".join(pretty) + " |", "|" + "---|" * len(pretty)]
    md += ["| " + " | ".join(_md_cell(v) for v in r) + " |" for r in shown_rows]
    atomic_text(out / "sweep.md", "\n".join(md) + "\n")
    doc = {
        "study": str(study.path), "name": study.name, "description": study.description,
        "grid": study.grid, "override_keys": study.override_keys(),
        "cases": [{"name": o.case.name, "kind": o.case.kind, "overrides": o.case.overrides,
                   "dir": f"cases/{o.case.name}", "status": o.status, "error": o.error}
                  for o in outcomes],
    }
    atomic_text(out / "sweep.json", json.dumps(doc, indent=2, default=str) + "\n")


def _finish(case: Case, payload: dict, out: Path) -> Outcome:
    """Write a worker's result into the case directory; the Outcome."""
    from ..io.results import write_run
    from ..simulation import Result

    folder = case_dir(out, case.name)
    folder.mkdir(parents=True, exist_ok=True)
    if "summary" not in payload:
        (folder / "summary.json").unlink(missing_ok=True)
        atomic_text(folder / "error.txt", payload.get("traceback") or payload["error"])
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


def _collect(case: Case, fut: Future, out: Path) -> Outcome:
    """The outcome of a finished future: its results written, or why there are none."""
    try:
        return _finish(case, fut.result(), out)
    except Exception as exc:  # the worker died, or writing failed
        status = "lost" if _lost(exc) else "failed"
        msg = ("worker process died" if status == "lost" else cannot_write(exc) if isinstance(exc, OSError)
               else f"{type(exc).__name__}: {exc}")
        return Outcome(case, status, None, f"{msg}; re-run the sweep to redo this case")


def _prepare_dirs(out: Path, outcomes: list[Outcome]) -> None:
    """Every case directory with its case.json. A case about to run loses the summary.json of an
    earlier run first (summary.json marks a folder's results complete and is written last), so
    that a case lost, interrupted or cut off with the sweep never shows another run's results
    as its own (``--force``, or a changed scenario)."""
    (out / "cases").mkdir(parents=True, exist_ok=True)
    for o in outcomes:
        case = o.case
        folder = case_dir(out, case.name)
        folder.mkdir(exist_ok=True)
        atomic_text(folder / "case.json", json.dumps(
            {"name": case.name, "kind": case.kind, "overrides": case.overrides}, indent=2) + "\n")
        if o.status == "pending":
            (folder / "summary.json").unlink(missing_ok=True)


def run_sweep(study: Study, out: str | Path, workers: int | None = None,
              scheduler: str | None = None, executor: Executor | None = None,
              progress: bool = True, force: bool = False, overwrite: bool = False) -> SweepResult:
    """Run every case of ``study`` not already complete in ``out``; write the tables.

    ``executor``: any ``concurrent.futures.Executor`` (kept open); else a Dask client's
    executor when ``scheduler`` is an address, else a :class:`SlotPool` of ``workers``
    processes (default ``os.cpu_count()``). A case whose worker process dies is 'lost' (on
    Dask: once the scheduler stops retrying it, ``KilledWorker``); the other cases go on.
    ``out`` is locked for the sweep (``io/outdir.py``): another sweep or run into it, or a
    folder holding another study's or run's results (unless ``overwrite``), is a ScenarioError.
    """
    from ..io.outdir import OutputDir

    with OutputDir(out, "sweep", overwrite=overwrite, study=study.name):
        return _run_sweep(study, Path(out), workers, scheduler, executor, progress, force)


def _run_sweep(study: Study, out: Path, workers: int | None, scheduler: str | None,
               executor: Executor | None, progress: bool, force: bool) -> SweepResult:
    """run_sweep in its claimed output folder."""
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
        client = connect(scheduler)
        executor = client.get_executor(pure=False)
    _prepare_dirs(out, outcomes)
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
    threads = threads_per_case(n) if isinstance(executor, SlotPool) else None
    try:
        futs = {executor.submit(run_case, o.case.name, o.case.scenario.model_dump(), announce,
                                threads): o for o in todo}
        for fut in as_completed(futs):
            o = futs[fut]
            new = _collect(o.case, fut, out)
            o.status, o.summary, o.error = new.status, new.summary, new.error
            write_tables(study, out, outcomes)
            prog.finished(o)
    except KeyboardInterrupt:
        result.interrupted = True
        for o in todo:
            if o.status == "pending":
                o.status, o.error = "interrupted", "sweep interrupted"
        write_tables(study, out, outcomes)
        if own and client is not None:  # a Dask executor's shutdown has no cancel_futures:
            executor.shutdown(wait=False)  # without waiting, it cancels every case
        elif own and isinstance(executor, SlotPool):
            executor.terminate()  # the workers may not have had the signal (SIGTERM to the sweep alone)
        elif own:
            executor.shutdown(wait=False, cancel_futures=True)
        own = False
    finally:
        prog.close()
        if own:
            executor.shutdown(wait=True)
        if client is not None:
            client.close()
    return result
