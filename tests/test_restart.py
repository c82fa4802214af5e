"""Checkpoint / restart: ``railslosh run SCENARIO --restart DIR`` continues a stopped run from
its checkpoint.npz, and its results are bitwise those of the run that was never stopped."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import assert_same_run, one_line

from railslosh.build import build
from railslosh.cli import main
from railslosh.io.checkpoint import FILENAME, load_checkpoint
from railslosh.io.results import write_run
from railslosh.scenario import scenario_from_dict, to_toml
from railslosh.simulation import Callback, StopRequest, simulate


@pytest.fixture(autouse=True)
def _no_stop_request(monkeypatch):
    monkeypatch.setattr(StopRequest, "requested", False)


def _scenario_file(tmp_path, data: dict) -> str:
    path = tmp_path / "sc.toml"
    path.write_text(to_toml(scenario_from_dict(data)))
    return str(path)


def _run(toml: str, out, *extra: str) -> int:
    return main(["run", toml, "--out", str(out), "--quiet", *extra])


def _stopped(data: dict, out, at: int, hard: bool = False):
    """The scenario run into ``out`` and stopped after exchange step ``at``: by a StopRequest
    (as SIGINT / SIGTERM do), or ``hard``: by a KeyboardInterrupt inside the step's callbacks."""

    def stop(sim):
        if sim.iteration == at:
            if hard:
                raise KeyboardInterrupt
            StopRequest.request()

    res = simulate(scenario_from_dict(data), callbacks=[Callback(lambda s: True, stop)], checkpoint_dir=out,
                   fields_dir=out / "fields")
    StopRequest.requested = False
    write_run(res, out, figures=False)
    assert res.summary["complete"] is False and res.summary["interrupted"] is True
    return res




MECH = {"slosh": {"model": "mechanical"}, "run": {"end_time": 2.0},
        "output": {"checkpoint_interval": 0.5, "figures": False}}


def test_restart_after_stop_is_bitwise(tmp_path):
    """Stopped between checkpoints (a final checkpoint is written on the stop), then continued."""
    toml = _scenario_file(tmp_path, MECH)
    assert _run(toml, tmp_path / "whole") == 0
    part = tmp_path / "part"
    _stopped(MECH, part, at=77)
    assert json.loads((part / "summary.json").read_text())["complete"] is False
    ck = load_checkpoint(part)
    assert ck.iteration == 77 and ck.version and ck.scenario["slosh"]["model"] == "mechanical"
    assert _run(toml, part, "--restart", str(part)) == 0
    assert_same_run(tmp_path / "whole", part)


def test_restart_after_hard_interrupt_uses_last_periodic_checkpoint(tmp_path):
    """Ctrl-C inside a step leaves no final checkpoint: the restart goes back to the last
    periodic one (t = 0.5 s) and still ends bitwise equal (rigid cargo: the wagon integrator
    runs on across exchange steps, its step size and state carried in the checkpoint)."""
    data = {**MECH, "slosh": {"model": "rigid"}}
    toml = _scenario_file(tmp_path, data)
    assert _run(toml, tmp_path / "whole") == 0
    part = tmp_path / "part"
    _stopped(data, part, at=77, hard=True)
    assert load_checkpoint(part).iteration == 50
    assert main(["run", toml, "--restart", str(part), "--quiet"]) == 0  # results into DIR itself
    assert_same_run(tmp_path / "whole", part)


def test_restart_cfd_prescribed_with_fields(tmp_path):
    """The CFD solver (every array and counter) and the VTK series continue; --out elsewhere
    gets the whole run, with the earlier field files copied beside the new ones."""
    data = {"run": {"mode": "prescribed", "end_time": 0.3},
            "slosh": {"model": "cfd", "cells": 2000},
            "output": {"checkpoint_interval": 0.1, "fields_interval": 0.1, "figures": False}}
    toml = _scenario_file(tmp_path, data)
    assert _run(toml, tmp_path / "whole") == 0
    part = tmp_path / "part"
    _stopped(data, part, at=13)
    assert load_checkpoint(part).iteration == 13
    again = tmp_path / "again"
    assert _run(toml, again, "--restart", str(part)) == 0
    assert_same_run(tmp_path / "whole", again)
    pvd = (again / "fields" / "liquid.pvd").read_text()
    assert pvd.count("<DataSet") == 4 and pvd == (tmp_path / "whole" / "fields" / "liquid.pvd").read_text()
    assert len(list((again / "fields").glob("liquid_*.vti"))) == 4


def test_restart_cfd_coupled_is_bitwise(tmp_path):
    """A coupled CFD run on the mirror half (70 %: its lateral loads and their added mass in
    the wagon, ``slosh.cfd.lateral``) stopped and continued equals the run never stopped."""
    data = {"run": {"end_time": 0.3}, "liquid": {"fill": 0.7},
            "slosh": {"model": "cfd", "cells": 2000},
            "output": {"checkpoint_interval": 0.1, "figures": False}}
    toml = _scenario_file(tmp_path, data)
    assert _run(toml, tmp_path / "whole") == 0
    part = tmp_path / "part"
    _stopped(data, part, at=13)
    again = tmp_path / "again"
    assert _run(toml, again, "--restart", str(part)) == 0
    assert_same_run(tmp_path / "whole", again)


def test_end_time_extended(tmp_path):
    """A complete run continued to a later run.end_time equals the longer run (figures too)."""
    data = {**MECH, "run": {"end_time": 1.0}, "output": {"checkpoint_interval": 0.3}}
    toml = _scenario_file(tmp_path, data)
    first = tmp_path / "first"
    assert _run(toml, first) == 0
    assert load_checkpoint(first).iteration == 100  # the final checkpoint, at the end
    assert _run(toml, tmp_path / "long", "--set", "run.end_time=2.0") == 0
    assert _run(toml, first, "--restart", str(first), "--set", "run.end_time=2.0") == 0
    assert_same_run(tmp_path / "long", first)
    assert json.loads((first / "summary.json").read_text())["end_time_s"] == pytest.approx(2.0)
    assert (first / "figures" / "velocity.png").is_file()


def test_restart_may_change_figures_and_checkpoint_interval(tmp_path):
    """output.figures and output.checkpoint_interval touch neither the state nor the series."""
    toml = _scenario_file(tmp_path, MECH)
    assert _run(toml, tmp_path / "whole") == 0
    part = tmp_path / "part"
    _stopped(MECH, part, at=77)
    assert _run(toml, part, "--restart", str(part), "--set", "output.figures=true",
                "--set", "output.checkpoint_interval=0.25") == 0
    assert_same_run(tmp_path / "whole", part)
    assert (part / "figures" / "velocity.png").is_file()
    ck = load_checkpoint(part)  # the final checkpoint carries the new settings
    assert ck.iteration == 200 and ck.scenario["output"]["checkpoint_interval"] == 0.25


def test_model_checkpoint_restore_exact():
    """CoupledModel.checkpoint() / restore() into a freshly built model continues exactly."""
    sc = scenario_from_dict({"slosh": {"model": "mechanical"}})
    _, a = build(sc)
    _, b = build(sc)
    for _ in range(30):
        a.advance(0.01)
    b.restore(a.checkpoint())
    for _ in range(30):
        a.advance(0.01)
        b.advance(0.01)
    sa, sb = a.sample(), b.sample()
    assert np.array_equal(a.y, b.y) and all(np.array_equal(sa[k], sb[k]) for k in sa)
    assert a.info()["wagon_steps"] == b.info()["wagon_steps"]


@pytest.fixture
def stopped_run(tmp_path):
    toml = _scenario_file(tmp_path, MECH)
    part = tmp_path / "part"
    _stopped(MECH, part, at=77)
    return toml, part


def test_restart_bad_input(stopped_run, tmp_path, capsys):
    toml, part = stopped_run
    before = (part / FILENAME).read_bytes()
    one_line(capsys, main(["run", toml, "--restart", str(tmp_path / "nope")]), "--restart", "no such")
    one_line(capsys, main(["run", toml, "--restart", str(tmp_path)]), "--restart", FILENAME)
    one_line(capsys, main(["run", toml, "--restart", str(part), "--set", "liquid.fill=0.4"]),
                    "liquid.fill", "0.5", "run.end_time")
    one_line(capsys, main(["run", toml, "--restart", str(part), "--set", "coupling.scheme=naive"]),
                    "coupling.scheme")
    one_line(capsys, main(["run", toml, "--restart", str(part), "--set", "run.end_time=0.5"]),
                    "run.end_time", "0.77")
    assert (part / FILENAME).read_bytes() == before  # nothing touched
    (part / FILENAME).write_bytes(before[: len(before) // 2])
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "damaged")
    (part / FILENAME).write_bytes(b"not an archive at all\n")
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "damaged")
    _rewrite(part / FILENAME, before, lambda doc: doc.update(version="0.0.1"))  # another version's
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "0.0.1", "version")
    _rewrite(part / FILENAME, before, lambda doc: doc.update(format="railslosh-checkpoint/1"))  # an older format
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "checkpoint/1", "format")
    _rewrite(part / FILENAME, before, lambda doc: doc.update(time=1.0), rehash=False)  # edited, checksum stale
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "checksum")
    _rewrite(part / FILENAME, before, lambda doc: doc.update(format="something/3"))  # foreign
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "not a railslosh checkpoint")
    # edited with the checksum recomputed: what it says of itself must hold together
    _rewrite(part / FILENAME, before, lambda doc: doc.update(iteration=-5, time=-0.05))
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "iteration -5")
    _rewrite(part / FILENAME, before, lambda doc: doc.update(time=doc["time"] + 0.3))
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "not its iteration")
    _rewrite(part / FILENAME, before, lambda doc: doc.update(iteration=doc["iteration"] - 50,
                                                             time=doc["time"] - 50 * 0.01))
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "recorded series of lengths")


def _rewrite(path, original: bytes, change, rehash: bool = True) -> None:
    """Write ``path`` as the checkpoint ``original`` with its JSON document changed."""
    import io

    from railslosh.io.checkpoint import _digest

    with np.load(io.BytesIO(original), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    doc = json.loads(arrays["__meta__"].tobytes())
    change(doc)
    meta = json.dumps(doc).encode()
    arrays["__meta__"] = np.frombuffer(meta, np.uint8)
    if rehash:
        rest = {k: v for k, v in arrays.items() if k not in ("__meta__", "__sha256__")}
        arrays["__sha256__"] = np.frombuffer(_digest(meta, rest).encode(), np.uint8)
    with path.open("wb") as fh:
        np.savez(fh, **arrays)


class _Hostile:
    """Unpickling this creates the marker file: the proof that a load ran code."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return (open, (self.marker, "w"))


def test_crafted_checkpoint_runs_no_code(stopped_run, tmp_path, capsys):
    """A checkpoint whose arrays hold a pickle (an object array), or a legacy checkpoint.pkl
    with a hostile payload, is refused with one line, and the payload never runs."""
    toml, part = stopped_run
    marker = tmp_path / "pwned"
    good = (part / FILENAME).read_bytes()
    with np.load(__import__("io").BytesIO(good), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["a0"] = np.array([_Hostile(str(marker))], dtype=object)  # np.savez pickles object arrays
    with (part / FILENAME).open("wb") as fh:
        np.savez(fh, **arrays)
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", FILENAME)
    assert not marker.exists()
    (part / FILENAME).unlink()
    import pickle

    (part / "checkpoint.pkl").write_bytes(pickle.dumps({"format": "railslosh-checkpoint/2",
                                                        "payload": _Hostile(str(marker))}))
    one_line(capsys, main(["run", toml, "--restart", str(part)]), "--restart", "checkpoint.pkl", "pickle")
    assert not marker.exists()


def test_checkpoint_holds_data_only():
    """The state tree of every model kind survives the file format exactly (arrays, numpy
    scalars, tuples, dicts with non-string keys, None, NaN)."""
    from railslosh.io.checkpoint import _decode, _encode

    tree = {"a": np.arange(3.0), "s": np.float64(0.1), "t": (1, 2.5, "x", None), 3: [np.nan, True],
            "nested": {"l": [np.zeros((2, 2), np.uint8)]}}
    arrays: dict = {}
    doc = json.loads(json.dumps(_encode(tree, arrays)))
    back = _decode(doc, arrays)
    assert back.keys() == tree.keys() and isinstance(back["t"], tuple) and back["t"] == tree["t"]
    assert np.array_equal(back["a"], tree["a"]) and type(back["s"]) is np.float64 and back["s"] == 0.1
    assert np.isnan(back[3][0]) and back[3][1] is True and back["nested"]["l"][0].dtype == np.uint8
    with pytest.raises(TypeError, match="cannot hold"):
        _encode({"f": object()}, {})


def test_checkpoint_interval_validated(tmp_path, capsys):
    out = tmp_path / "never"
    rc = main(["run", "examples/paper.toml", "--out", str(out), "--set", "output.checkpoint_interval=0.015"])
    one_line(capsys, rc, "output.checkpoint_interval", "0.015", "run.exchange_step")
    assert not out.exists()
    sc = scenario_from_dict({"run": {"exchange_step": 0.03}})  # the default 10 s: rounded, no error
    from railslosh.build import checkpoint_every

    assert checkpoint_every(sc) == 333


def test_sigint_then_restart(tmp_path):
    """A real SIGINT to `railslosh run` writes a final checkpoint; --restart with a later
    run.end_time matches the run of that length never interrupted."""
    data = {"slosh": {"model": "rigid"}, "run": {"end_time": 36000.0}, "output": {"figures": False}}
    toml = _scenario_file(tmp_path, data)
    part = tmp_path / "part"
    p = subprocess.Popen([sys.executable, "-m", "railslosh.cli", "run", toml, "--out", str(part)],
                         stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    first = p.stderr.readline()
    first = p.stderr.readline() if "compiling kernels" in first else first  # a cold numba cache says so first
    assert "t =" in first  # the time loop has started
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert "--restart" in err
    t_stop = load_checkpoint(part).time
    end = f"run.end_time={round(t_stop) + 1.0}"
    assert _run(toml, tmp_path / "whole", "--set", end) == 0
    assert _run(toml, part, "--restart", str(part), "--set", end) == 0
    assert_same_run(tmp_path / "whole", part)


def test_a_second_simulation_goes_on_to_its_stop_time():
    """``Simulation(model, 2.0).run()`` on a model already run to 1 s ends at 2 s (before, it ran
    another 2 s: ``n_steps`` counted from the new Simulation's iteration 0), bitwise as one
    Simulation to 2 s on a fresh model."""
    from railslosh.simulation import Simulation

    sc = scenario_from_dict({"slosh": {"model": "mechanical"}, "run": {"end_time": 2.0, "exchange_step": 0.01}})
    _, a = build(sc)
    Simulation(a, 1.0, 0.01).run()
    sim = Simulation(a, 2.0, 0.01)
    assert sim.iteration == 100
    sim.run()
    assert sim.complete and abs(a.t - 2.0) < 1e-9
    _, b = build(sc)
    Simulation(b, 2.0, 0.01).run()
    assert np.array_equal(a.y, b.y)


@pytest.mark.parametrize("data", [
    {"slosh": {"model": "rigid"}, "run": {"end_time": 3.0}},
    {"slosh": {"model": "mechanical"}, "run": {"end_time": 3.0}},
    {"wagon": {"preset": "paper"}, "slosh": {"model": "cfd", "cells": 1500}, "run": {"end_time": 0.5}},
    {"slosh": {"model": "mechanical"}, "run": {"end_time": 2.0},
     "train": {"vehicles": [{"kind": "vehicle", "preset": "db151"}, {"kind": "tank_wagon", "count": 2}]}},
], ids=["rigid", "mechanical", "cfd", "train"])
def test_the_warm_up_step_leaves_the_run_as_it_was(data):
    """Issue #28 item 1: a cold first run compiles the time loop's kernels too before its
    progress line (``simulation.warm_up``: one exchange step taken and undone). The run after
    it is the run without it, bit for bit: every output and summary figure but wall times."""
    from conftest import TIMING

    from railslosh.simulation import warm_up

    sc = scenario_from_dict(data)
    plan, model = build(sc)
    warm_up(model, plan.dt)
    warm = simulate(sc, plan=plan, model=model)
    cold = simulate(sc)
    assert warm.summary["complete"] and cold.summary["complete"]
    assert ({k: v for k, v in warm.summary.items() if k not in TIMING}
            == {k: v for k, v in cold.summary.items() if k not in TIMING})
    for v in cold.timeseries.data_vars:
        assert np.array_equal(warm.timeseries[v].values, cold.timeseries[v].values, equal_nan=True), v
