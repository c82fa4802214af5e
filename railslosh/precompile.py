"""The first run's kernel compilation spread over the machine's cores.

Numba compiles a kernel in the process that first calls it, one kernel after the other; a cold
first CFD run spends over a minute there on one core. The kernels a kind of run calls, with
their argument types, are the same every time, so they are recorded once
(``python -m railslosh.precompile --record``, into ``kernel_signatures.json``, shipped with the
package) and, on a cold cache, compiled by several processes at once before the model is built:
each writes numba's on-disk cache (``cache=True``), from which the run then loads them. What the
list lacks the run compiles itself as before, so a stale list costs time, never correctness
(``tests/test_precompile.py`` holds the list to what the main job compiles).

A profile names a kind of run (``profile_of``); its entries are (kernel, argument types, the
recorded compile time in s). Kernels of one source group go to one process (``unit_of``: a
kernel's callees are compiled and cached with it, and no two processes write one kernel's
cache with different signatures); the groups are dealt to the processes longest first (LPT).
Argument types are stored as plain names (``float64``, ``array float64 3``: a C-contiguous,
writable array), rebuilt from numba's type objects; nothing in the file is evaluated.
"""

from __future__ import annotations

import importlib
import json
import os
import sys
import time
from pathlib import Path

SIGNATURES = Path(__file__).with_name("kernel_signatures.json")
#: the runs recorded: (example file relative to the repository, settings on top)
RECORDED = (
    ("examples/paper.toml", ()),  # the main job: the coupled wagon with the CFD liquid (void)
    ("examples/paper.toml", ("liquid.fill=0.95", "slosh.gas=air")),  # the CFD liquid with the air
    ("examples/paper.toml", ("slosh.cells=70000",)),  # a grid on several threads (on a recording machine with them)
    ("examples/paper.toml", ("slosh.cells=70000", "liquid.fill=0.95", "slosh.gas=air")),
    ("examples/paper.toml", ("slosh.model=mechanical",)),
    ("examples/paper.toml", ("slosh.model=rigid",)),
    ("examples/train.toml", ()),  # a locomotive and tank wagons with the mechanical liquid
)
#: the most compiling processes (each holds numba and LLVM, about 200 MB; the longest unit bounds the gain)
MAX_PROCESSES = 4
_recording = False  # set while recording the compile times: nothing is precompiled
_SCALARS = ("float64", "int64", "boolean", "uint8", "int32")
#: modules whose kernels call each other's: one compile unit
_UNITS = {"wagon": ("railslosh.wagon", "railslosh.frame", "railslosh.slosh.base", "railslosh.train_wagon")}


def profile_of(sc, threads: int | None = None) -> str:
    """The profile a scenario's run uses: model, mode, slosh model and (CFD) gas, and "-parallel"
    where the CFD grid runs on several of the run's ``threads`` (default numba's) and so calls
    the kernels' parallel forms (``SolverSettings.parallel_cells``, :mod:`.slosh.cfd.kernel`)."""
    kind = "train" if sc.train.vehicles else "wagon"
    name = f"{kind}-{sc.run.mode}-{sc.slosh.model}"
    if sc.slosh.model != "cfd":
        return name
    return f"{name}-{sc.slosh.gas}" + ("-parallel" if _parallel_grid(sc, threads) else "")


def _parallel_grid(sc, threads: int | None) -> bool:
    """Whether a scenario's CFD grid runs on more than one thread (the solver's rule,
    ``SolverSettings.grid_threads``)."""
    import numba

    from .memory import cfd_grid
    from .slosh.cfd.settings import SolverSettings

    ceiling = numba.config.NUMBA_NUM_THREADS
    try:
        return SolverSettings().grid_threads(cfd_grid(sc).cells, threads or ceiling, ceiling) > 1
    except Exception:  # noqa: BLE001  (bad input is the build's to report; the guess only costs time)
        return False


def module_of(kernel: str) -> str:
    """The module of a kernel's dotted name (a CFD kernel's serial form ends in ``.serial``,
    :mod:`.slosh.cfd.kernel`)."""
    return kernel.removesuffix(".serial").rpartition(".")[0]


def unit_of(kernel: str) -> str:
    """The compile unit of a kernel (its module, or the group of ``_UNITS`` it belongs to)."""
    for unit, prefixes in _UNITS.items():
        if any(kernel == p or kernel.startswith(p + ".") for p in prefixes):
            return unit
    return module_of(kernel)


def encode_type(t) -> str:
    """A numba argument type as a plain name (``float64``; ``array float64 3`` for a C-contiguous
    writable array); ValueError for any other type."""
    from numba.core import types

    if isinstance(t, types.Array):
        if t.layout != "C" or not t.mutable or str(t.dtype) not in _SCALARS:
            raise ValueError(f"argument type {t} is not recorded (only C-contiguous writable arrays)")
        return f"array {t.dtype} {t.ndim}"
    name = "boolean" if str(t) == "bool" else str(t)
    if name in _SCALARS:
        return name
    raise ValueError(f"argument type {t} is not recorded")


def decode_type(name: str):
    """The numba type of an ``encode_type`` name."""
    from numba.core import types

    parts = name.split()
    if len(parts) == 1 and parts[0] in _SCALARS:
        return getattr(types, parts[0])
    if len(parts) == 3 and parts[0] == "array" and parts[1] in _SCALARS and parts[2].isdigit():
        return types.Array(getattr(types, parts[1]), int(parts[2]), "C")
    raise ValueError(f"kernel_signatures.json: type {name!r} is none of {_SCALARS} or 'array DTYPE NDIM'")


def named_types(kernel: str, args) -> list[str] | None:
    """``encode_type`` of each argument type of a kernel's signature; None (and one line on
    stderr) where one has no name: the kernel is left out of the list, and a run compiles it
    itself."""
    try:
        return [encode_type(a) for a in args]
    except ValueError as e:
        print(f"railslosh.precompile: {kernel} left out: {e}", file=sys.stderr)
        return None


def _dispatcher(kernel: str):
    """The numba dispatcher of a kernel's dotted name (module + qualified name)."""
    module = module_of(kernel)
    obj = importlib.import_module(module)
    for name in kernel[len(module) + 1:].split("."):
        obj = getattr(obj, name)
    from .slosh.cfd.kernel import ParallelKernel

    return obj.parallel if isinstance(obj, ParallelKernel) else obj  # its own name: the parallel form


def compile_unit(entries: list) -> list[str]:
    """Compile (or load from the cache) each (kernel, types, cost) entry; returns the problems,
    each also one line on stderr (the run then compiles that kernel itself)."""
    import railslosh  # noqa: F401  (sets the package's cache folder)

    problems = []
    for kernel, sig, _ in entries:
        try:
            _dispatcher(kernel).compile(tuple(decode_type(s) for s in sig))
        except Exception as e:  # noqa: BLE001  (the run compiles what fails here, and says why)
            problems.append(f"{kernel}: {type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}")
            print(f"railslosh: kernel not precompiled (the run compiles it): {problems[-1]}", file=sys.stderr,
                  flush=True)
    return problems


def plan_units(entries: list, workers: int) -> list[list]:
    """The entries dealt to ``workers`` processes: whole units, longest first, each to the least
    loaded process (LPT); empty processes dropped."""
    units: dict[str, list] = {}
    for e in entries:
        units.setdefault(unit_of(e[0]), []).append(e)
    loads, out = [0.0] * workers, [[] for _ in range(workers)]
    for unit in sorted(units.values(), key=lambda u: -sum(e[2] for e in u)):
        i = loads.index(min(loads))
        out[i] += unit
        loads[i] += sum(e[2] for e in unit)
    return [o for o in out if o]


def load_profiles(path: Path = SIGNATURES) -> dict:
    """The recorded profiles: {profile: [[kernel, [type, ...], cost s], ...]} ({} without a file)."""
    if not path.is_file():
        return {}
    data = json.loads(path.read_text(encoding="utf-8"))
    return data.get("profiles", {})


def kernel_sources(profile: str, path: Path = SIGNATURES) -> list[Path]:
    """The source files of a profile's kernels ([] where the profile is not recorded)."""
    import importlib.util

    modules = {module_of(e[0]) for e in load_profiles(path).get(profile) or ()}
    return sorted({Path(importlib.util.find_spec(m).origin) for m in modules})


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _worker(share: list, parent: int) -> None:
    """A compiling process: its share; it dies with the run (``parent``)."""
    from .sweep.pool import _die_with_parent

    _die_with_parent(parent)
    compile_unit(share)


def _processes(entries: list, workers: int | None) -> int:
    """How many processes share ``entries``: ``workers``, by default the cores up to
    ``MAX_PROCESSES``, at most one per unit."""
    return min(workers or min(cores(), MAX_PROCESSES), len({unit_of(e[0]) for e in entries}))


def precompile(profile: str, workers: int | None = None, path: Path = SIGNATURES) -> tuple[int, int] | None:
    """Compile a profile's kernels in ``workers`` processes (default: the cores, at most
    ``MAX_PROCESSES`` and the units): this one and ``workers - 1`` started for it (killed if this one is interrupted);
    returns (kernels, processes), or None where the profile is not recorded or one process would
    do it all (the run then compiles as it goes)."""
    import multiprocessing

    entries = [] if _recording else load_profiles(path).get(profile) or []
    n = _processes(entries, workers)
    if n < 2:
        return None
    shares = plan_units(entries, n)
    ctx = multiprocessing.get_context("spawn")  # a fresh interpreter: no threads or numba state inherited
    procs, mine = [], list(shares[0])
    try:
        for share in shares[1:]:
            p = ctx.Process(target=_worker, args=(share, os.getpid()), daemon=True)
            try:
                p.start()
            except OSError as e:  # no process to be had (a limit): this one compiles that share too
                print(f"railslosh: no compiling process ({e}); compiling in this one", file=sys.stderr)
                mine += share
                continue
            procs.append(p)
        compile_unit(mine)  # this process's share, while the others compile theirs
        for p in procs:
            p.join()
    finally:
        for p in procs:
            if p.is_alive():
                p.kill()
    return len(entries), len(procs) + 1


def estimate(profile: str, workers: int | None = None, path: Path = SIGNATURES) -> tuple[float, int] | None:
    """The recorded compile time of a profile's kernels shared as ``precompile`` shares them
    (the longest share, s) and the processes it uses; None where the profile is not recorded."""
    entries = load_profiles(path).get(profile)
    if not entries:
        return None
    shares = plan_units(entries, max(1, _processes(entries, workers)))
    return max(sum(e[2] for e in share) for share in shares), len(shares)


# ---------------------------------------------------------------------------- recording
def _run_briefly(example: str, settings: tuple) -> str:
    """Run ``example`` with ``settings`` for two exchange steps (no figures, nothing kept);
    returns the run's profile."""
    import tempfile

    from .cli import main
    from .scenario import load_scenario

    sc = load_scenario(example, list(settings))
    with tempfile.TemporaryDirectory() as out:
        main(["run", example, *sum((["--set", s] for s in settings), []), "--set", "output.figures=false",
              "--set", f"run.end_time={2 * sc.run.exchange_step}", "--out", str(Path(out) / "r"), "--quiet"])
    return profile_of(sc)


def _record_costs(example: str, settings: tuple) -> list:
    """On a cold cache: every outermost compile of a railslosh kernel the run makes, as
    [kernel, types, seconds]."""
    from numba.core import event

    done, stack = [], []

    class _Listener(event.Listener):
        def on_start(self, ev):
            stack.append(time.perf_counter())

        def on_end(self, ev):
            t0, d = stack.pop(), ev.data or {}
            func = getattr(d.get("dispatcher"), "py_func", None)
            if not stack and func is not None and func.__module__.startswith("railslosh"):
                name = f"{func.__module__}.{func.__qualname__}"
                sig = named_types(name, d.get("args"))
                if sig is not None:
                    done.append([name, sig, round(time.perf_counter() - t0, 2)])

    global _recording
    _recording = True  # the run compiles every kernel itself, to be timed
    event.register("numba:compile", _Listener())
    _run_briefly(example, settings)
    return done


def called_kernels(example: str, settings: tuple) -> tuple[str, list]:
    """On a warm cache (the run made once before, in another process): the run's profile and
    the kernels it calls from Python, with their types (the dispatchers that hold an overload
    afterwards: loading a kernel from the cache loads none of its callees; on a cold cache the
    callees it compiles would be listed too)."""
    import gc

    from numba.core.dispatcher import Dispatcher

    profile = _run_briefly(example, settings)
    out = set()
    for d in gc.get_objects():
        if isinstance(d, Dispatcher) and d.py_func.__module__.startswith("railslosh"):
            name = f"{d.py_func.__module__}.{d.py_func.__qualname__}"
            named = (named_types(name, sig) for sig in d.signatures)
            out |= {(name, tuple(sig)) for sig in named if sig is not None}
    return profile, sorted(out)


def _in_fresh_process(root: Path, cache: str, call: str) -> object:
    """The JSON result of ``railslosh.precompile.<call>`` in a new interpreter with numba's cache in ``cache``."""
    import subprocess

    code = f"import json; from railslosh import precompile as p; print(json.dumps(p.{call}))"
    res = subprocess.run([sys.executable, "-c", code], cwd=root, env=dict(os.environ, NUMBA_CACHE_DIR=cache),
                         capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def record(root: Path, path: Path = SIGNATURES) -> None:
    """Record every run of ``RECORDED`` into ``path``: each on an empty cache in a fresh process
    (the compile times), then again on that cache in another (the kernels it calls)."""
    import tempfile

    profiles = {}
    for example, settings in RECORDED:
        with tempfile.TemporaryDirectory() as cache:
            costs = _in_fresh_process(root, cache, f"_record_costs({example!r}, {tuple(settings)!r})")
            name, called = _in_fresh_process(root, cache, f"called_kernels({example!r}, {tuple(settings)!r})")
        cost = {(k, tuple(sig)): dt for k, sig, dt in costs}
        profiles[name] = [[k, list(sig), cost.get((k, tuple(sig)), 0.0)] for k, sig in called]
        print(f"{name}: {len(called)} kernels, {sum(cost.values()):.1f} s of compile", file=sys.stderr)
    doc = {"about": "the kernels each kind of run calls, with their argument types and compile time (s) on a "
                    "cold cache; written by `python -m railslosh.precompile --record`, read by railslosh.precompile",
           "profiles": profiles}
    path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    if sys.argv[1:] != ["--record"]:
        sys.exit("usage: python -m railslosh.precompile --record   (from the repository's root)")
    record(Path.cwd())
