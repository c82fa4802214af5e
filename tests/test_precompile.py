"""The first run's kernels compiled by several processes at once (railslosh/precompile.py): the
recorded list is what the main job calls, every process writes the one cache the run reads, and
a bad entry costs only its own compile."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from railslosh import precompile as pc

ROOT = Path(__file__).resolve().parents[1]
MAIN_JOB = "wagon-coupled-cfd-void"  # examples/paper.toml's profile


def _fresh(code: str, env: dict | None = None, timeout: float = 540) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=dict(os.environ, **(env or {})),
                          capture_output=True, text=True, timeout=timeout)


def test_types_are_plain_names_that_round_trip_and_nothing_else_is_read():
    from numba.core import types

    for name in ("float64", "int64", "boolean", "array float64 3", "array uint8 3", "array int64 2"):
        assert pc.encode_type(pc.decode_type(name)) == name
    assert pc.decode_type("array float64 2") == types.Array(types.float64, 2, "C")
    for bad in ("__import__('os').system('true')", "array float64", "array object 3", "array float64 x", "list"):
        with pytest.raises(ValueError, match="kernel_signatures.json: type"):
            pc.decode_type(bad)
    with pytest.raises(ValueError, match="C-contiguous writable"):
        pc.encode_type(types.Array(types.float64, 2, "A"))


def test_a_kernel_with_a_type_without_a_name_is_left_out_of_the_list(capsys):
    from numba.core import types

    assert pc.named_types("k", (types.float64, types.Array(types.int64, 1, "C"))) == ["float64", "array int64 1"]
    assert pc.named_types("railslosh.x.k", (types.float64, types.Array(types.float64, 3, "F"))) is None
    assert "railslosh.precompile: railslosh.x.k left out: argument type" in capsys.readouterr().err


def test_units_stay_whole_and_go_longest_first_to_the_least_loaded_process():
    entries = [["railslosh.wagon.kernels.rhs", [], 5.0], ["railslosh.wagon.rosenbrock.advance", [], 9.0],
               ["railslosh.frame.rotation", [], 1.0], ["railslosh.slosh.cfd.loads.wall_loads", [], 12.0],
               ["railslosh.slosh.cfd.loads.wall_cells", [], 1.0], ["railslosh.slosh.cfd.vof.reconstruct", [], 6.0],
               ["railslosh.slosh.cfd.krylov.dot", [], 2.0]]
    assert pc.unit_of("railslosh.frame.rotation") == "wagon"
    assert pc.unit_of("railslosh.slosh.cfd.loads.wall_loads") == "railslosh.slosh.cfd.loads"
    assert pc.unit_of("railslosh.slosh.cfd.loads.wall_loads.serial") == "railslosh.slosh.cfd.loads"  # its serial form
    shares = pc.plan_units(entries, 2)
    # units: wagon 15, loads 13, vof 6, krylov 2 -> [wagon 15 + krylov 2] and [loads 13 + vof 6]
    assert [sorted(e[0].rsplit(".", 1)[1] for e in s) for s in shares] == [
        ["advance", "dot", "rhs", "rotation"], ["reconstruct", "wall_cells", "wall_loads"]]
    assert len(pc.plan_units(entries, 9)) == 4  # never more processes than units
    assert pc.estimate(MAIN_JOB, 1) == (pytest.approx(sum(e[2] for e in pc.load_profiles()[MAIN_JOB])), 1)
    seconds, n = pc.estimate(MAIN_JOB, 2)
    assert n == 2 and seconds == max(sum(e[2] for e in s) for s in pc.plan_units(pc.load_profiles()[MAIN_JOB], 2))
    assert pc.estimate("wagon-coupled-rigid", 4)[1] == 1  # one unit: one process


def test_the_shipped_list_is_what_the_main_job_calls():
    """Every kernel examples/paper.toml calls from Python, with its argument types, and no other
    (a stale list would compile kernels the run does not use). On a cold cache this compiles them."""
    job = "'examples/paper.toml', ('slosh.cells=2000',)"
    warm = _fresh(f"from railslosh import precompile as p; p._run_briefly({job})")  # a cold cache filled first
    assert warm.returncode == 0, warm.stderr[-2000:]
    res = _fresh(f"import json; from railslosh import precompile as p; print(json.dumps(p.called_kernels({job})))")
    assert res.returncode == 0, res.stderr[-2000:]
    profile, called = json.loads(res.stdout.strip().splitlines()[-1])
    assert profile == MAIN_JOB
    shipped = {(k, tuple(sig)) for k, sig, _ in pc.load_profiles()[MAIN_JOB]}
    called = {(k, tuple(sig)) for k, sig in called}
    assert called == shipped, (sorted(called - shipped), sorted(shipped - called))


def test_another_process_writes_the_cache_this_one_loads(tmp_path):
    """Two kernels of two units in two processes (this one and one started for it) on an empty
    cache: the one compiled elsewhere is then a cache hit here; a kernel that does not exist is
    one line on stderr, not a failure."""
    profile = {"profiles": {"t": [["railslosh.slosh.cfd.krylov.dot.serial",
                                   ["array float64 3", "array float64 3", "array float64 1"], 1.0],
                                  ["railslosh.wagon.kernels.resistance", ["float64", "array float64 1"], 2.0],
                                  ["railslosh.wagon.kernels.no_such_kernel", ["float64"], 0.5]]}}
    (tmp_path / "sig.json").write_text(json.dumps(profile))
    code = f"""
from pathlib import Path
from railslosh import precompile as p
from railslosh.slosh.cfd import krylov
from railslosh.wagon import kernels
print(p.precompile("t", 2, Path({str(tmp_path / "sig.json")!r})))
dot = krylov.dot.serial  # the serial form (slosh/cfd/kernel.py)
here = [len(kernels.resistance.signatures), len(dot.signatures), len(krylov.dot.parallel.signatures)]
dot.compile(tuple(p.decode_type(s) for s in ["array float64 3", "array float64 3", "array float64 1"]))
print(here, sum(dot.stats.cache_hits.values()), sum(dot.stats.cache_misses.values()))
"""
    res = _fresh(code, {"NUMBA_CACHE_DIR": str(tmp_path / "cache")}, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    done, state = res.stdout.strip().splitlines()[-2:]
    assert done == "(3, 2)"
    # the wagon unit (2.5 s) here, krylov's elsewhere: loaded from the cache the other process wrote
    assert state == "[1, 0, 0] 1 0"
    assert "kernel not precompiled (the run compiles it): railslosh.wagon.kernels.no_such_kernel" in res.stderr


def test_one_core_or_an_unknown_profile_compiles_as_it_goes():
    assert pc.precompile(MAIN_JOB, 1) is None
    assert pc.precompile("wagon-coupled-no-such-model") is None
    assert pc.estimate("wagon-coupled-no-such-model") is None


def test_a_process_that_cannot_start_leaves_its_share_to_this_one(monkeypatch, capsys):
    """No process to be had (e.g. a process limit): the share is compiled here, the run goes on."""
    import multiprocessing

    class NoStart:
        def __init__(self, *a, **k):
            pass

        def start(self):
            raise OSError(11, "Resource temporarily unavailable")

    done = []
    ctx = multiprocessing.get_context("spawn")
    monkeypatch.setattr(type(ctx), "Process", NoStart, raising=False)
    monkeypatch.setattr(pc, "compile_unit", lambda entries: done.extend(entries) or [])
    entries = pc.load_profiles()[MAIN_JOB]
    assert pc.precompile(MAIN_JOB, 2) == (len(entries), 1)
    assert sorted(e[0] for e in done) == sorted(e[0] for e in entries)
    assert "no compiling process" in capsys.readouterr().err


def test_the_cold_cache_check_looks_at_the_run_s_own_kernel_files():
    """The main job's kernels live in the wagon's, the frame's and the CFD's files; the
    two-phase gas's file is not among them (a void run does not wait for it)."""
    names = {p.relative_to(ROOT / "railslosh").as_posix() for p in pc.kernel_sources(MAIN_JOB)}
    assert {"wagon/kernels.py", "wagon/rosenbrock.py", "frame.py", "slosh/cfd/loads.py"} <= names
    assert "slosh/cfd/two_phase.py" not in names
    assert "slosh/cfd/two_phase.py" in {p.name and p.relative_to(ROOT / "railslosh").as_posix()
                                        for p in pc.kernel_sources("wagon-coupled-cfd-air")}
    assert pc.kernel_sources("wagon-coupled-no-such-model") == []



def test_a_grid_on_several_threads_has_the_parallel_forms_profile():
    """The solver runs a grid of parallel_cells (30,000) solved cells or more on every thread it
    has and so calls the kernels' parallel forms; the main job's (about 5,000, the mirror half)
    runs on one: the serial forms."""
    from railslosh.scenario import load_scenario

    main = load_scenario(ROOT / "examples" / "paper.toml")
    big = load_scenario(ROOT / "examples" / "paper.toml", ["slosh.cells=70000", "slosh.gas=air"])
    assert pc.profile_of(main, 2) == MAIN_JOB
    assert pc.profile_of(big, 2) == "wagon-coupled-cfd-air-parallel"
    assert pc.profile_of(big, 1) == "wagon-coupled-cfd-air"
    assert pc.profile_of(load_scenario(ROOT / "examples" / "paper.toml", ["slosh.model=rigid"]), 2) == \
        "wagon-coupled-rigid"
    shipped = pc.load_profiles()
    # three kernels of two forms: one form per profile, the one it uses
    forms = {p: {k.endswith(".serial") for k, _, _ in shipped[p]
                 if k.removesuffix(".serial").endswith((".krylov.dot", ".vof.sweep_fluxes", ".loads.wall_loads"))}
             for p in shipped if "cfd" in p}
    assert forms == {"wagon-coupled-cfd-void": {True}, "wagon-coupled-cfd-air": {True},
                     "wagon-coupled-cfd-void-parallel": {False}, "wagon-coupled-cfd-air-parallel": {False}}
