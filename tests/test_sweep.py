"""railslosh sweep: study files, validation, parallel runs, failures, re-runs, killed workers,
the Dask path. Cheap models (rigid, none, quasi_static) and short runs only."""

from __future__ import annotations

import csv
import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import SWEEP_BASE as BASE
from conftest import InlineExecutor, one_line

from railslosh import simulation
from railslosh.cli import main
from railslosh.errors import NumericalError, ScenarioError
from railslosh.report import load_sweep
from railslosh.sweep import completed_summary, load_study, run_sweep

ROOT = Path(__file__).resolve().parents[1]


def _write(folder: Path, study: str, base: str = BASE) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "base.toml").write_text(base)
    (folder / "study.toml").write_text(study)
    return folder / "study.toml"


STUDY = """
base = "base.toml"
[sweep]
"liquid.fill" = [0.3, 0.7]
[[case]]
name = "empty"
"slosh.model" = "none"
[[case]]
name = "qs-30"
slosh.model = "quasi_static"
liquid.fill = 0.3
run.end_time = 7.0
"""


def _csv(out: Path) -> dict[str, dict[str, str]]:
    with open(out / "sweep.csv") as f:
        return {r["case"]: r for r in csv.DictReader(f)}


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    study = load_study(_write(folder, STUDY))
    res = run_sweep(study, folder / "out", workers=2, progress=False)
    return study, res


def test_study_cases_and_names(swept):
    study, _ = swept
    assert [c.name for c in study.cases] == ["fill-0.3", "fill-0.7", "empty", "qs-30"]
    qs = study.cases[3].scenario
    assert (qs.slosh.model, qs.liquid.fill, qs.run.end_time) == ("quasi_static", 0.3, 7.0)
    assert study.cases[2].scenario.run.end_time == 12.0  # from the base file
    assert study.override_keys() == ["liquid.fill", "slosh.model", "run.end_time"]


def test_sweep_equals_single_runs(swept):
    """Each case run by the sweep (in worker processes) gives what a single run gives, to the
    integrator's tolerance (run.rtol = 1e-6): the workers use one BLAS thread, this process may
    use several, and rounding differences steer the adaptive steps."""
    study, res = swept
    assert res.exit_code == 0 and all(o.status == "ok" for o in res.outcomes)
    for o in res.outcomes[:3]:
        single = simulation.simulate(o.case.scenario).summary
        for k in ("stopping_distance_m", "stopping_time_s", "max_deceleration_m_s2",
                  "max_abs_slosh_force_x_N", "liquid_mass_kg"):
            assert o.summary[k] == pytest.approx(single[k], rel=1e-5, abs=1e-9), (o.case.name, k)


def test_loadings_model_notes_15_16(swept):
    """Rigid cargo: docs/model.md correction 15's distances; empty wagon much shorter; a liquid
    (quasi-static) of equal mass stops where the rigid cargo does (item 16)."""
    _, res = swept
    d = {o.case.name: o.summary["stopping_distance_m"] for o in res.outcomes}
    t = {o.case.name: o.summary["stopping_time_s"] for o in res.outcomes}
    assert d["fill-0.3"] == pytest.approx(18.3, abs=0.06) and t["fill-0.3"] == pytest.approx(6.5, abs=0.06)
    assert d["fill-0.7"] == pytest.approx(28.1, abs=0.06) and t["fill-0.7"] == pytest.approx(10.3, abs=0.06)
    assert d["empty"] < 0.65 * d["fill-0.3"]
    assert d["qs-30"] == pytest.approx(d["fill-0.3"], rel=0.01)


def test_tables_and_case_dirs(swept):
    study, res = swept
    out = res.out
    rows = _csv(out)
    assert list(rows) == [c.name for c in study.cases]
    for o in res.outcomes:
        r = rows[o.case.name]
        assert r["status"] == "ok" and r["error"] == ""
        assert float(r["liquid.fill"]) == o.case.scenario.liquid.fill
        assert float(r["stopping_distance_m"]) == pytest.approx(o.summary["stopping_distance_m"], rel=1e-12)
        folder = out / "cases" / o.case.name
        s = json.loads((folder / "summary.json").read_text())
        assert s["complete"] is True and s == o.summary
        assert json.loads((folder / "case.json").read_text())["overrides"] == o.case.overrides
        assert (folder / "timeseries.nc").is_file() and (folder / "scenario.toml").is_file()
    assert rows["empty"]["slosh.model"] == "none" and float(rows["empty"]["liquid_mass_kg"]) == 0.0
    md = (out / "sweep.md").read_text()
    assert "| qs-30 | ok |" in md and "stopping distance [m]" in md
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["grid"] == {"liquid.fill": [0.3, 0.7]}
    assert [c["status"] for c in meta["cases"]] == ["ok"] * 4


def test_rerun_reuses_complete_cases(swept):
    study, res = swept
    ex = InlineExecutor()
    again = run_sweep(study, res.out, executor=ex, progress=False)
    assert ex.calls == 0 and again.exit_code == 0
    assert [o.status for o in again.outcomes] == ["reused"] * 4
    assert [o.summary for o in again.outcomes] == [o.summary for o in res.outcomes]
    # a changed scenario is not "the same case"
    case = study.cases[0]
    folder = res.out / "cases" / case.name
    assert completed_summary(folder, case.scenario) is not None
    changed = case.scenario.model_copy(update={"run": case.scenario.run.model_copy(update={"end_time": 11.0})})
    assert completed_summary(folder, changed) is None


def test_failing_cases_do_not_stop_the_others(tmp_path, monkeypatch):
    """A case raising in the worker, and one ending in a NumericalError, are reported; the
    others complete; a re-run redoes only the failed ones."""
    study = load_study(_write(tmp_path, 'base = "base.toml"\n[sweep]\n"run.initial_speed" = [3.0, 4.0, 5.0]\n',
                              BASE.replace("12.0", "3.0")))
    real = simulation.simulate

    def flaky(sc, *a, **k):
        if sc.run.initial_speed == 3.0:
            raise RuntimeError("boom in the worker")
        res = real(sc, *a, **k)
        if sc.run.initial_speed == 4.0:  # what Simulation.run records for a NumericalError
            res.summary.update(complete=False, error=str(NumericalError("NaN in the state", 1.5, "reduce dt")))
        return res

    monkeypatch.setattr(simulation, "simulate", flaky)
    res = run_sweep(study, tmp_path / "out", executor=InlineExecutor(), progress=False)
    st = {o.case.name: o for o in res.outcomes}
    assert res.exit_code == 1
    assert st["initial_speed-3"].status == "failed" and "boom in the worker" in st["initial_speed-3"].error
    assert st["initial_speed-4"].status == "failed" and "NaN in the state" in st["initial_speed-4"].error
    assert st["initial_speed-5"].status == "ok"
    rows = _csv(tmp_path / "out")
    assert "RuntimeError: boom" in rows["initial_speed-3"]["error"]
    assert rows["initial_speed-4"]["status"] == "failed" and rows["initial_speed-5"]["status"] == "ok"
    assert "Traceback" in (tmp_path / "out/cases/initial_speed-3/error.txt").read_text()
    monkeypatch.setattr(simulation, "simulate", real)
    ex = InlineExecutor()
    again = run_sweep(study, tmp_path / "out", executor=ex, progress=False)
    assert ex.calls == 2 and again.exit_code == 0
    assert [o.status for o in again.outcomes] == ["ok", "ok", "reused"]
    assert not (tmp_path / "out/cases/initial_speed-3/error.txt").exists()


def test_interrupted_rerun_leaves_no_stale_summary(tmp_path, monkeypatch):
    """Ctrl-C in a --force re-run of a complete case: the case is 'interrupted' (exit 130) and
    its folder has no summary.json -- the earlier run's is removed before the case runs -- so
    the report lists it without results and the next run redoes it."""
    study = load_study(_write(tmp_path, '[[case]]\nname = "one"\n', BASE.replace("12.0", "3.0")))
    out = tmp_path / "out"
    assert run_sweep(study, out, executor=InlineExecutor(), progress=False).exit_code == 0

    def interrupted(sc, *a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(simulation, "simulate", interrupted)
    res = run_sweep(study, out, executor=InlineExecutor(), progress=False, force=True)
    assert res.exit_code == 130 and res.outcomes[0].status == "interrupted"
    assert _csv(out)["one"]["status"] == "interrupted"
    assert not (out / "cases/one/summary.json").exists()
    assert load_sweep(out).missing == ["one"]
    assert completed_summary(out / "cases/one", study.cases[0].scenario) is None


def test_killed_worker_loses_only_its_case(tmp_path):
    """SIGKILL the worker process running one case: the concurrent and later cases complete,
    that case is 'lost'; the re-run completes it and reuses the rest."""
    study = _write(tmp_path, """
base = "base.toml"
[[case]]
name = "long"
run.end_time = 150.0
[[case]]
name = "a"
liquid.fill = 0.3
[[case]]
name = "b"
slosh.model = "none"
""")
    cmd = [sys.executable, "-m", "railslosh.cli", "sweep", str(study), "--out", str(tmp_path / "out"),
           "--workers", "2"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env)
    killed = False
    for line in p.stderr:  # the worker announces each case it starts, with its pid
        m = re.search(r"start long \(pid (\d+)\)", line)
        if m:
            os.kill(int(m.group(1)), signal.SIGKILL)
            killed = True
            break
    err = p.communicate(timeout=120)[1]
    assert killed and p.returncode == 1, err
    rows = _csv(tmp_path / "out")
    assert rows["long"]["status"] == "lost" and "worker process died" in rows["long"]["error"]
    assert rows["a"]["status"] == "ok" and rows["b"]["status"] == "ok"
    assert not (tmp_path / "out/cases/long/summary.json").exists()
    ex = InlineExecutor()  # the re-run, in this process: only "long" is run again
    again = run_sweep(load_study(study), tmp_path / "out", executor=ex, progress=False)
    assert again.exit_code == 0 and ex.calls == 1
    rows = _csv(tmp_path / "out")
    assert [rows[n]["status"] for n in ("long", "a", "b")] == ["ok", "reused", "reused"]
    assert json.loads((tmp_path / "out/cases/long/summary.json").read_text())["complete"] is True


def test_dask_cluster_path(swept, tmp_path):
    """--scheduler: the same cases on a Dask LocalCluster give the same results."""
    pytest.importorskip("distributed")
    from distributed import LocalCluster

    study, res = swept
    study2 = load_study(Path(study.path))
    study2.cases[:] = [c for c in study2.cases if c.name in ("fill-0.3", "empty")]
    with LocalCluster(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as cl:
        got = run_sweep(study2, tmp_path / "dask", scheduler=cl.scheduler_address, progress=False)
    assert got.exit_code == 0
    ref = {o.case.name: o.summary for o in res.outcomes}
    for o in got.outcomes:
        assert o.summary["stopping_distance_m"] == pytest.approx(ref[o.case.name]["stopping_distance_m"], rel=1e-5)
    assert set(_csv(tmp_path / "dask")) == {"fill-0.3", "empty"}


BAD_STUDIES = [
    ('[sweep]\n"liquid.fill" = [0.3, 1.2]\n', "case 'fill-1.2': liquid.fill"),
    ('[[case]]\nname = "x"\n"liquid.colour" = 1\n', "case 'x': liquid.colour"),
    ('[[case]]\nname = "m"\n"slosh.model" = "magic"\n', "case 'm': slosh.model"),
    ('[[case]]\nname = "r"\n"run.end_time" = -1\n', "case 'r': run.end_time"),
    ('[sweep]\n"liquid.fill" = 0.3\n', "sweep.liquid.fill"),
    ('[[case]]\nname = "a b"\n', "case[0].name"),
    ('[[case]]\nname = "a"\n[[case]]\nname = "a"\n', "duplicate"),
    ('bogus = 1\n', "bogus"),
    ('base = "nothere.toml"\n', "base"),
]


@pytest.mark.parametrize("text, needle", BAD_STUDIES)
def test_bad_study_exit_2_nothing_written(tmp_path, capsys, text, needle):
    study = _write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["sweep", str(study), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_set_changes_base_and_cases_win(tmp_path):
    study = load_study(_write(tmp_path, STUDY), ["slosh.model=mechanical", "run.end_time=5"])
    models = {c.name: c.scenario.slosh.model for c in study.cases}
    assert models == {"fill-0.3": "mechanical", "fill-0.7": "mechanical", "empty": "none",
                      "qs-30": "quasi_static"}
    assert study.cases[0].scenario.run.end_time == 5.0 and study.cases[3].scenario.run.end_time == 7.0
    with pytest.raises(ScenarioError, match="case 'empty': liquid.fill = 2"):  # the grid's own win
        load_study(tmp_path / "study.toml", ["liquid.fill=2"])


def test_paper_study_file(capsys):
    """examples/paper_study.toml: 3 fills x water/oil with CFD for 80 s, empty, rigid of equal mass."""
    study = load_study(ROOT / "examples/paper_study.toml")
    grid = [c for c in study.cases if c.kind == "grid"]
    assert len(grid) == 6 and {c.scenario.slosh.model for c in grid} == {"cfd"}
    assert {(c.scenario.liquid.fill, c.scenario.liquid.viscosity) for c in grid} == {
        (f, mu) for f in (0.3, 0.5, 0.7) for mu in (1e-3, 5e-2)}
    assert all(c.scenario.run.end_time == 80.0 and c.scenario.run.exchange_step == 0.01 for c in grid)
    by = {c.name: c.scenario for c in study.cases}
    assert by["empty"].slosh.model == "none"
    for f in (30, 50, 70):
        rigid, liquid = by[f"rigid-{f}"], by[f"fill-{f / 100:g}_viscosity-0.001"]
        assert rigid.slosh.model == "rigid"
        assert rigid.model_copy(update={"slosh": liquid.slosh}) == liquid  # same mass, same all
    assert main(["sweep", str(ROOT / "examples/paper_study.toml"), "--dry-run"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 10


def test_train_sweep_tables_show_the_in_train_forces(tmp_path):
    """A study of trains lists each case's peak coupler forces and where they are in sweep.csv
    and sweep.md (not the single wagon's empty slosh-load columns; issue 28)."""
    base = ('[slosh]\nmodel = "rigid"\n[run]\ninitial_speed = 10.0\nend_time = 1.0\nexchange_step = 0.05\n'
            'rtol = 1e-4\natol = 1e-6\n[output]\nfigures = false\n[train]\n'
            'vehicles = [{kind = "vehicle", preset = "db151"}, {kind = "tank_wagon", count = 2}]\n')
    study = _write(tmp_path, 'base = "base.toml"\n[sweep]\n"liquid.fill" = [0.3, 0.7]\n', base)
    res = run_sweep(load_study(study), tmp_path / "out", executor=InlineExecutor(), progress=False)
    assert res.exit_code == 0
    with open(tmp_path / "out" / "sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2
    for r, o in zip(rows, sorted(res.outcomes, key=lambda o: o.case.name), strict=True):
        assert float(r["max_coupler_compression_N"]) == o.summary["max_coupler_compression_N"] > 0.0
        assert int(r["max_coupler_compression_coupling"]) in (1, 2)
        assert "max_abs_slosh_force_x_N" not in r
    assert "max coupler compression" in (tmp_path / "out" / "sweep.md").read_text()


def test_a_key_swept_twice_is_refused(tmp_path, capsys):
    """Issue #28: "liquid.fill" and [sweep.liquid] fill in one study dropped the first list."""
    st = tmp_path / "s.toml"
    st.write_text(f'base = "{ROOT / "examples/paper.toml"}"\n[sweep]\n"liquid.fill" = [0.3, 0.5]\n'
                  "[sweep.liquid]\nfill = [0.7]\n")
    one_line(capsys, main(["sweep", str(st), "--dry-run"]), "sweep.liquid.fill = [0.7]", "given twice",
             "[0.3, 0.5]")


def test_a_swept_key_every_wagon_overrides_is_refused(tmp_path, capsys):
    """Issue #28: every tank wagon's own fill hid the swept liquid.fill, and a fill map labelled
    three identical 90 % runs as 20, 50 and 80 %."""
    st = tmp_path / "s.toml"
    st.write_text(f'base = "{ROOT / "examples/paper.toml"}"\n[scenario.slosh]\nmodel = "mechanical"\n'
                  '[scenario.train]\nvehicles = [{kind = "tank_wagon", count = 2, fill = 0.9}]\n'
                  '[sweep]\n"liquid.fill" = [0.2, 0.5, 0.8]\n')
    one_line(capsys, main(["sweep", str(st), "--dry-run"]), "liquid.fill = 0.2", "changes nothing",
             "train.vehicles[0].fill = 0.9")
    # one wagon with its own fill in a train of others is a train, not a hidden key
    st.write_text(st.read_text().replace('vehicles = [{kind = "tank_wagon", count = 2, fill = 0.9}]',
                                         'vehicles = [{kind = "tank_wagon", fill = 0.9}, {kind = "tank_wagon"}]'))
    assert main(["sweep", str(st), "--dry-run"]) == 0


def _alive(pid: int) -> bool:
    """The process exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_do_not_outlive_a_sweep_killed_hard(tmp_path):
    """Issue #28: after SIGKILL of a sweep its workers (650 MB each) lived on, computing their
    cases. The sweep's process is killed while both workers are in the middle of a case: they
    are gone within a few seconds (prctl's parent-death signal, else the workers' watch)."""
    import time

    study = _write(tmp_path, """
base = "base.toml"
[[case]]
name = "long1"
run.end_time = 2000.0
[[case]]
name = "long2"
run.end_time = 2000.0
""")
    cmd = [sys.executable, "-m", "railslosh.cli", "sweep", str(study), "--out", str(tmp_path / "out"),
           "--workers", "2"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env)
    pids: set[int] = set()
    for line in p.stderr:
        m = re.search(r"start long\d \(pid (\d+)\)", line)
        if m:
            pids.add(int(m.group(1)))
        if len(pids) == 2:
            break
    assert len(pids) == 2 and all(_alive(q) for q in pids)
    time.sleep(1.0)  # both inside their case
    p.kill()
    p.wait(timeout=30)
    deadline = time.monotonic() + 15.0
    while any(_alive(q) for q in pids) and time.monotonic() < deadline:
        time.sleep(0.2)
    left = [q for q in pids if _alive(q)]
    for q in left:
        os.kill(q, signal.SIGKILL)
    assert not left, f"workers {left} outlived the sweep"


@pytest.mark.skipif(not hasattr(__import__("resource"), "RLIMIT_FSIZE"), reason="no file-size limit")
def test_a_sweep_onto_a_full_disk_fails_its_cases_with_one_line_each(tmp_path):
    """Issue #28: a sweep onto a small filesystem segfaulted its process and left every case
    'pending' with the workers alive. Under a file-size limit that the case results exceed
    (but sweep.json does not), every case ends 'failed' with a "cannot write" naming the
    file, no partial file is left, and the sweep exits 1 (cases failed) without a traceback."""
    import resource

    study = _write(tmp_path, """
base = "base.toml"
[sweep]
"liquid.fill" = [0.3, 0.7]
""")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "railslosh.cli", "sweep", str(study), "--out", str(out), "--workers", "2"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (24_000, 24_000))

    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env=env, preexec_fn=limit, timeout=300)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    index = json.loads((out / "sweep.json").read_text())
    assert [c["status"] for c in index["cases"]] == ["failed", "failed"]
    for c in index["cases"]:
        assert c["error"].startswith("cannot write ") and "File too large" in c["error"], c["error"]
        assert not (out / c["dir"] / "summary.json").exists()
    assert not list(out.rglob("*.part"))
