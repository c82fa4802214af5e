"""The command line for the engineer: SIGTERM exits 143 (run) and stops a sweep as Ctrl-C does
(tables not left 'pending', no .part file, no worker or semaphore left), the piped progress
log shows a sane ETA, and a cold numba cache is announced before the first kernel call."""

from __future__ import annotations

import csv
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import SWEEP_BASE

from railslosh.cli import _compile_notice, _eta
from railslosh.scenario import scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = str(ROOT / "examples" / "paper.toml")
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _first_progress_line(p: subprocess.Popen) -> str:
    line = p.stderr.readline()
    return p.stderr.readline() if "compiling kernels" in line else line


def test_eta_text():
    assert _eta(0.0, 0.0, 10.0).strip() == "-- s"  # no progress yet: no 'nan'
    assert _eta(5.0, 2.0, 0.0).strip() == "0 s"  # done: no '-0.0'
    assert _eta(1e-9, 1.0, -1e-12).strip() == "0 s"
    assert _eta(2.0, 1.0, 3.0).strip() == "6.0 s" and _eta(20.0, 1.0, 3.0).strip() == "60 s"
    assert _eta(1.0, float("nan"), 1.0).strip() == "-- s"


def test_piped_progress_log_is_sane(tmp_path):
    p = subprocess.run([sys.executable, "-m", "railslosh.cli", "run", EXAMPLE, "--out", str(tmp_path / "r"),
                        "--set", "slosh.model=rigid", "--set", "run.end_time=2", "--set", "output.figures=false"],
                       capture_output=True, text=True, cwd=ROOT, env=ENV, timeout=300)
    assert p.returncode == 0, p.stderr
    lines = [x for x in p.stderr.splitlines() if " t = " in x]
    assert len(lines) == 11, p.stderr
    for x in lines:
        eta = x.split("ETA")[1]
        assert "nan" not in eta and "-" not in eta.replace("--", ""), x
    assert lines[0].endswith("ETA    -- s") and lines[-1].endswith("ETA     0 s")


def test_compile_notice(tmp_path, monkeypatch, capsys):
    """A cold cache (an empty NUMBA_CACHE_DIR) is announced; a warm one (an index file newer
    than every kernel source) is not; --quiet says nothing."""
    sc = scenario_from_dict({"slosh": {"model": "cfd"}})
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    _compile_notice(sc, quiet=False)
    assert "compiling kernels (first run only" in capsys.readouterr().err
    _compile_notice(sc, quiet=True)
    assert capsys.readouterr().err == ""
    from railslosh.precompile import kernel_sources, profile_of

    def index_newer_than(srcs):
        for src in srcs:
            idx = tmp_path / "x" / f"{src.stem}.f-1.py311.nbi"
            idx.parent.mkdir(exist_ok=True)
            idx.write_text("")
            os.utime(idx, (src.stat().st_mtime + 1, src.stat().st_mtime + 1))

    sources = kernel_sources(profile_of(sc))  # the recorded kernels' files (railslosh/precompile.py)
    assert sources
    index_newer_than(sources[:-1])  # one source without a newer index: still cold
    assert _compile_notice(sc, quiet=True)
    index_newer_than(sources)
    _compile_notice(sc, quiet=False)
    assert capsys.readouterr().err == ""


def test_sigterm_run_exits_143(tmp_path):
    out = tmp_path / "sig"
    p = subprocess.Popen([sys.executable, "-m", "railslosh.cli", "run", EXAMPLE, "--out", str(out),
                          "--set", "run.end_time=36000", "--set", "output.figures=false",
                          "--set", "slosh.model=rigid"], stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                         text=True, cwd=ROOT, env=ENV)
    assert "t =" in _first_progress_line(p)
    time.sleep(0.5)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    assert "terminated at t =" in err and "--restart" in err
    assert (out / "summary.json").is_file() and not list(out.rglob("*.part"))
    assert not (out / ".railslosh.lock").exists()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (exited, not yet reaped by its parent) is not alive
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def test_sigterm_sweep_like_ctrl_c(tmp_path):
    """SIGTERM to the sweep alone (not its workers): exit 143; the running and waiting cases
    are 'interrupted' in sweep.csv (none 'pending'), no .part file, the worker is gone and no
    semaphore is reported leaked."""
    (tmp_path / "base.toml").write_text(SWEEP_BASE)
    study = tmp_path / "study.toml"
    study.write_text('base = "base.toml"\n[[case]]\nname = "long"\nrun.end_time = 36000.0\n'
                     '[[case]]\nname = "next"\n')
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "railslosh.cli", "sweep", str(study), "--out", str(out),
                          "--workers", "1"], stderr=subprocess.PIPE, text=True, cwd=ROOT, env=ENV)
    worker = None
    for line in p.stderr:
        m = re.search(r"start long \(pid (\d+)\)", line)
        if m:
            worker = int(m.group(1))
            break
    assert worker is not None
    time.sleep(1.0)
    p.send_signal(signal.SIGTERM)
    err = p.communicate(timeout=120)[1]
    assert p.returncode == 143, err
    assert "leaked" not in err and "Traceback" not in err, err
    with open(out / "sweep.csv") as f:
        status = {r["case"]: r["status"] for r in csv.DictReader(f)}
    assert status == {"long": "interrupted", "next": "interrupted"}
    assert not list(out.rglob("*.part")) and not (out / ".railslosh.lock").exists()
    deadline = time.time() + 10
    while _alive(worker) and time.time() < deadline:
        time.sleep(0.1)
    assert not _alive(worker)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_before_the_run_starts(tmp_path, sig):
    """A stop asked for while the scenario is still being built: nothing written, 128 + signal."""
    code = ("import os, sys\nfrom railslosh import cli, scenario\nreal = scenario.load_scenario\n"
            "def load(*a, **k):\n    sc = real(*a, **k)\n"
            f"    os.kill(os.getpid(), {int(sig)})  # the signal arrives while the run is set up\n"
            "    return sc\nscenario.load_scenario = load\nsys.exit(cli.main(sys.argv[1:]))\n")
    out = tmp_path / "never"
    p = subprocess.run([sys.executable, "-c", code, "run", EXAMPLE, "--out", str(out), "--set", "slosh.model=rigid"],
                       capture_output=True, text=True, cwd=ROOT, env=ENV, timeout=300)
    assert p.returncode == 128 + int(sig), p.stderr
    assert "nothing written" in p.stderr and not out.exists()


def test_a_refused_out_says_nothing_about_compiling(tmp_path, monkeypatch, capsys):
    """Issue #28: with a cold kernel cache, a run refused for its --out printed the compile
    notice before the refusal; --out is now claimed first, so the refusal is the one line."""
    from conftest import one_line

    from railslosh.cli import main

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cold"))  # the notice's test of the cache: cold
    out = tmp_path / "used"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    one_line(capsys, main(["run", "examples/paper.toml", "--out", str(out)]), "--out", "another run")
