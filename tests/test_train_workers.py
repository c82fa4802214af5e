"""CFD wagons of a train in worker processes (``railslosh run TRAIN.toml --workers N``,
``railslosh/train_workers.py``, docs/train.md "Parallel CFD wagons"): the results do not
depend on N (bitwise), a checkpoint and ``--restart`` with workers stay bitwise, a worker that
dies stops the run with one line naming its wagon and leaves the last checkpoint usable, and
bad ``--workers`` values are one-line errors."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from conftest import assert_same_run, one_line

from railslosh.cli import main
from railslosh.io.checkpoint import load_checkpoint
from railslosh.scenario import scenario_from_dict, to_toml
from railslosh.simulation import Callback, StopRequest, simulate

#: a locomotive and two CFD tank wagons (the second entry with its own fill), 1,000 cells each
TRAIN = {"run": {"end_time": 0.3, "exchange_step": 0.01, "initial_speed": 10.0},
         "brake": {"kind": "torque", "ramp_time": 0.1},
         "slosh": {"model": "cfd", "cells": 1000},
         "output": {"checkpoint_interval": 0.1, "figures": False},
         "train": {"vehicles": [{"kind": "vehicle", "preset": "db151"}, {"kind": "tank_wagon"},
                                {"kind": "tank_wagon", "fill": 0.7}]}}


@pytest.fixture(autouse=True)
def _no_stop_request(monkeypatch):
    monkeypatch.setattr(StopRequest, "requested", False)


def _toml(tmp_path, data: dict = TRAIN) -> str:
    path = tmp_path / "train.toml"
    path.write_text(to_toml(scenario_from_dict(data)))
    return str(path)


def _run(toml: str, out, *extra: str) -> int:
    return main(["run", toml, "--out", str(out), "--quiet", *extra])


def test_two_workers_equal_the_run_in_process_bitwise(tmp_path):
    """--workers 2 (each wagon's liquid in its own process) gives the time series and summary of
    --workers 1 (both liquids in this process) bit for bit; the liquid did act on the wagons."""
    toml = _toml(tmp_path)
    assert _run(toml, tmp_path / "one", "--workers", "1") == 0
    assert _run(toml, tmp_path / "two", "--workers", "2") == 0
    assert_same_run(tmp_path / "one", tmp_path / "two")
    with xr.open_dataset(tmp_path / "two" / "timeseries.nc", engine="h5netcdf") as ds:
        fx = ds["vehicle_slosh_force"].values[-1, 1:, 0]
    assert np.all(np.isfinite(fx)) and np.all(np.abs(fx) > 1e3)  # braking: the liquid pushes forward
    assert fx[0] != fx[1]  # two different wagons (fills 0.5 and 0.7)


def test_restart_with_workers_is_bitwise(tmp_path):
    """A train with two CFD workers run to 0.3 s and restarted to 0.6 s (its CFD states from the
    checkpoint, through the workers) equals a straight 0.6 s run."""
    toml = _toml(tmp_path)
    assert _run(toml, tmp_path / "whole", "--workers", "2", "--set", "run.end_time=0.6") == 0
    part = tmp_path / "part"
    assert _run(toml, part, "--workers", "2") == 0
    assert load_checkpoint(part).iteration == 30
    assert _run(toml, part, "--workers", "2", "--restart", str(part), "--set", "run.end_time=0.6") == 0
    assert_same_run(tmp_path / "whole", part)


def test_a_dead_worker_stops_the_run_naming_its_wagon(tmp_path):
    """SIGKILL to the rear wagon's worker after exchange step 7: the next step stops the run with
    one line naming that wagon and the exit status; the checkpoint of step 5 stays on disk and a
    restart from it runs; no worker outlives the run."""
    data = {**TRAIN, "output": {"checkpoint_interval": 0.05, "figures": False}}
    sc = scenario_from_dict(data)
    seen = {}

    def kill(sim):
        if sim.iteration == 7:
            seen["pool"] = sim.model.pool
            os.kill(sim.model.pool.workers[1].proc.pid, signal.SIGKILL)

    out = tmp_path / "run"
    res = simulate(sc, callbacks=[Callback(lambda s: True, kill)], checkpoint_dir=out, workers=2)
    err = str(res.simulation.error)
    assert len(err.splitlines()) == 1
    assert "vehicle 3 (train.vehicles[2])'s CFD worker" in err and "died (exit -9)" in err, err
    assert "at t = 0.07 s" in err and "--restart" in err, err
    assert res.summary["complete"] is False
    assert not any(w.proc.is_alive() for w in seen["pool"].workers) and not seen["pool"].workers
    ck = load_checkpoint(out)
    assert ck.iteration == 5
    toml = _toml(tmp_path, data)
    assert _run(toml, tmp_path / "again", "--workers", "2", "--restart", str(out), "--set", "run.end_time=0.1") == 0
    assert json.loads((tmp_path / "again" / "summary.json").read_text())["complete"] is True


@pytest.mark.parametrize("n, words", [("0", ("--workers = 0", "at least 1")),
                                      ("3", ("--workers = 3", "at most the number of CFD tank wagons", "(2)"))])
def test_bad_workers_are_one_line(tmp_path, capsys, n, words):
    toml = _toml(tmp_path)
    one_line(capsys, _run(toml, tmp_path / "out", "--workers", n), *words)
    assert not (tmp_path / "out").exists()


def test_workers_need_cfd_wagons(tmp_path, capsys):
    """A train of mechanical-slosh wagons has no CFD wagon to run in a worker."""
    data = {**TRAIN, "slosh": {"model": "mechanical"}}
    one_line(capsys, _run(_toml(tmp_path, data), tmp_path / "out", "--workers", "2"), "--workers = 2", "(0)")


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def _gone(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] in ("Z", "X")  # exited (not yet reaped)
    except FileNotFoundError:
        return True


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads /proc")
def test_workers_do_not_outlive_a_killed_parent(tmp_path):
    """SIGKILL to `railslosh run --workers 2` (no clean-up runs): its worker processes see their
    pipes close and leave within seconds."""
    toml = _toml(tmp_path, {**TRAIN, "run": {**TRAIN["run"], "end_time": 60.0}})
    proc = subprocess.Popen([sys.executable, "-m", "railslosh.cli", "run", toml, "--out", str(tmp_path / "o"),
                             "--quiet", "--workers", "2"])
    try:
        deadline = time.monotonic() + 60
        while not (tmp_path / "o" / "checkpoint.npz").is_file() and time.monotonic() < deadline:
            time.sleep(0.2)  # the first checkpoint (t = 0): the workers are up
        kids = _children(proc.pid)
        assert len(kids) >= 2, kids
    finally:
        proc.kill()
        proc.wait()
    deadline = time.monotonic() + 20
    while not all(_gone(k) for k in kids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert all(_gone(k) for k in kids)


def test_a_dask_cluster_equals_the_run_in_process_bitwise(tmp_path):
    """--scheduler: each CFD wagon's liquid an actor on a Dask worker (two workers of a local
    cluster, one thread each): the time series and summary of the run in this process, bit for
    bit, and a checkpoint written through the actors."""
    distributed = pytest.importorskip("distributed")
    toml = _toml(tmp_path)
    assert _run(toml, tmp_path / "here") == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert _run(toml, tmp_path / "dask", "--scheduler", address) == 0
        assert load_checkpoint(tmp_path / "dask").time > 0.0
    assert_same_run(tmp_path / "here", tmp_path / "dask")


@pytest.mark.parametrize("extra, words", [
    (("--scheduler", "tcp://127.0.0.1:9"), ("--scheduler = 'tcp://127.0.0.1:9'", "cannot connect")),
    (("--scheduler", "tcp://127.0.0.1:9", "--workers", "2"), ("--workers = 2", "not both"))])
def test_bad_scheduler_is_one_line(tmp_path, capsys, extra, words):
    """A scheduler that does not answer, or --scheduler with --workers: exit 2, one line,
    nothing written."""
    pytest.importorskip("distributed")
    one_line(capsys, _run(_toml(tmp_path), tmp_path / "out", *extra), *words)
    assert not (tmp_path / "out").exists()


def test_scheduler_needs_cfd_wagons(tmp_path, capsys):
    data = {**TRAIN, "slosh": {"model": "mechanical"}}
    one_line(capsys, _run(_toml(tmp_path, data), tmp_path / "out", "--scheduler", "tcp://127.0.0.1:9"),
             "--scheduler = 'tcp://127.0.0.1:9'", "none")
