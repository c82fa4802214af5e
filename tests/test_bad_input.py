"""Every bad input exits 2 with one line naming the setting, the value and what is allowed:
binary and non-UTF-8 files, unknown keys inside a baffle, NaN and infinity (with their own
message), booleans given for numbers, a motion table beyond plausible bounds, a damaged
sweep.json. Plus ``railslosh --version``."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import one_line

from railslosh import __version__
from railslosh.cli import main
from railslosh.scenario import scenario_from_dict

EXAMPLE = "examples/paper.toml"
HEADER = "time, ax, ay, az, wx, wy, wz, alphax, alphay, alphaz"


def _run(tmp_path, *args: str) -> int:
    return main(["run", *args, "--out", str(tmp_path / "never"), "--quiet"])


@pytest.mark.parametrize("content, words", [
    (b"[liquid]\nfill = 0.5\n# caf\xe9 au lait\n", ("not a UTF-8 text file", "0xe9")),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", ("not a UTF-8 text file",)),
    (b"[liquid]\nfill = 0.5\x00\x00\n", ("binary file",)),
])
def test_binary_or_non_utf8_scenario_and_study(tmp_path, capsys, content, words):
    bad = tmp_path / "bad.toml"
    bad.write_bytes(content)
    one_line(capsys, _run(tmp_path, str(bad)), "SCENARIO", str(bad), *words)
    one_line(capsys, main(["sweep", str(bad), "--out", str(tmp_path / "never")]), "STUDY", *words)
    one_line(capsys, main(["modes", str(bad)]), "SCENARIO", *words)
    assert not (tmp_path / "never").exists()


def test_directory_as_scenario(tmp_path, capsys):
    one_line(capsys, _run(tmp_path, str(tmp_path)), "SCENARIO", "is a directory")


BAD_SETTINGS = [
    ('tank.baffles=[{x = 0.0, colour = "red"}]', "tank.baffles[0].colour", "allowed here: x, opening"),
    ("liquid.density=true", "liquid.density = True", "a boolean is not a number"),
    ("slosh.cells=false", "slosh.cells = False", "a boolean is not a number"),
    ('tank.baffles=[{x = true}]', "tank.baffles[0].x = True", "a boolean is not a number"),
    ("output.figures=1", "output.figures = 1", "expected true or false"),
    ("liquid.fill=nan", "liquid.fill = nan", "NaN is not a number; allowed: Liquid volume"),
    ("run.end_time=nan", "run.end_time = nan", "NaN is not a number"),
    ("liquid.fill=inf", "liquid.fill = inf", "must be finite"),
    ("output.checkpoint_interval=inf", "output.checkpoint_interval = inf", "must be finite"),
    ("output.interval=inf", "output.interval = inf", "must be finite"),
    ("output.fields_interval=nan", "output.fields_interval = nan", "NaN is not a number"),
    ("wagon.M_c=-inf", "wagon.M_c = -inf", "must be finite"),
    ("slosh.cell_size=nan", "slosh.cell_size = nan", "NaN is not a number"),
    ("brake.release_at=-1", "brake.release_at = -1", "greater than or equal to 0"),
    ("brake.wsp_slip=2", "brake.wsp_slip = 2", "less than 1"),
    ("track.profile=[[0, 0], [0, 5]]", "track.profile[1]", "distances must increase"),
    # issue #28: silently wrong before
    ("run.end_time=2.015", "run.end_time = 2.015", "whole multiple of run.exchange_step = 0.01"),
    ("run.end_time=0.004", "run.end_time = 0.004", "whole multiple of run.exchange_step = 0.01"),
    ("track.profile=[[true, 5.0]]", "track.profile[0] = [True, 5.0]", "numbers only"),
    ("track.profile=[[-1e308, 5.0], [1e308, -5.0]]", "track.profile[0]", "distance -1e+07 .. 1e+07 m"),
]


@pytest.mark.parametrize("setting, key, words", BAD_SETTINGS)
def test_bad_settingone_line(tmp_path, capsys, setting, key, words):
    one_line(capsys, _run(tmp_path, EXAMPLE, "--set", setting), key, words)
    assert not (tmp_path / "never").exists()


def test_the_same_in_a_scenario_file(tmp_path, capsys):
    sc = tmp_path / "s.toml"
    sc.write_text("[liquid]\ndensity = true\n[[tank.baffles]]\nx = 0.0\nsize = 0.5\n")
    one_line(capsys, _run(tmp_path, str(sc)), "liquid.density = True", "boolean")
    sc.write_text("[[tank.baffles]]\nx = 0.0\nsize = 0.5\nholes = 3\n")
    one_line(capsys, _run(tmp_path, str(sc)), "tank.baffles[0].holes", "unknown setting")
    sc.write_text("[output]\ncheckpoint_interval = inf\n")
    one_line(capsys, _run(tmp_path, str(sc)), "output.checkpoint_interval = inf", "finite")


def test_numbers_still_numbers():
    """Integers for floats and a float for an int with no fraction still read as numbers."""
    sc = scenario_from_dict({"liquid": {"density": 998}, "slosh": {"cells": 2e5}, "output": {"figures": False}})
    assert sc.liquid.density == 998.0 and isinstance(sc.liquid.density, float) and sc.slosh.cells == 200000


def _table_scenario(tmp_path, rows: str, model: str = "cfd") -> str:
    table = tmp_path / "m.csv"
    table.write_text(HEADER + "\n" + rows)
    sc = tmp_path / "t.toml"
    sc.write_text(f'[run]\nmode = "prescribed"\nend_time = 0.1\n[slosh]\nmodel = "{model}"\ncells = 2000\n'
                  f'[motion]\nkind = "table"\nfile = "{table.as_posix()}"\n[output]\nfigures = false\n')
    return str(sc)


@pytest.mark.parametrize("row, words", [
    ("1, 1e300, 0, 0, 0, 0, 0, 0, 0, 0", ("line 3: ax = 1e+300", "|a| <= 1000 m/s^2")),
    ("1, 0, 0, 0, 0, 0, 0, 1e5, 0, 0", ("line 3: alphax = 100000", "|alpha| <= 1000 rad/s^2")),
    ("1, 0, 0, 0, 0, -500, 0, 0, 0, 0", ("line 3: wy = -500", "|w| <= 100 rad/s")),
])
def test_motion_table_beyond_bounds(tmp_path, capsys, row, words):
    sc = _table_scenario(tmp_path, "0, 0, 0, 0, 0, 0, 0, 0, 0, 0\n" + row + "\n")
    one_line(capsys, _run(tmp_path, sc), "motion.file", *words)
    assert not (tmp_path / "never").exists()


def test_report_of_a_damaged_sweep_json(tmp_path, capsys):
    meta = tmp_path / "sweep.json"
    for content, words in [(b'{"name": "x", "cases": [', "damaged"), (b"\xff\xfe\x00", "damaged"),
                           (b"[1, 2]", "not a railslosh sweep index"),
                           (json.dumps({"cases": [{"name": "../../etc"}]}).encode(), "not a railslosh sweep"),
                           (json.dumps({"cases": [{"name": "a", "dir": "/etc"}]}).encode(), "not a railslosh")]:
        meta.write_bytes(content)
        one_line(capsys, main(["report", str(tmp_path), "--quiet"]), "SWEEP_DIR", words)


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"railslosh {__version__}"
    p = subprocess.run([sys.executable, "-m", "railslosh.cli", "--version"], capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.strip() == f"railslosh {__version__}"


@pytest.mark.parametrize("sets, words", [
    (["brake.wsp=true"], ("brake.wsp = true needs brake.kind = 'pneumatic'",)),
    (["train.coupling.kind=screw", "train.coupling.stiffness=1e6"],
     ("train.coupling.stiffness = 1000000.0 applies to kind 'linear' only", "kind 'screw'")),
    (["train.coupling.pretension=2e4"], ("train.coupling.pretension = 20000.0 applies to kind 'screw' only",)),
    (["train.coupling.kind=screw", "train.coupling.pretension=2e4", "train.coupling.slack=0.01"],
     ("train.coupling.pretension = 20000 N needs slack = 0",)),
])
def test_a_setting_of_another_kind_is_refused(tmp_path, capsys, sets, words):
    """Issue #28: keys the chosen kind ignores (wsp with the torque brake, a pretension on a
    linear coupling) were ignored without a word; a pretension with a loose coupling was found
    only at build time under another name."""
    args = [a for s in sets for a in ("--set", s)]
    one_line(capsys, _run(tmp_path, EXAMPLE, *args), *words)
    assert not (tmp_path / "never").exists()


@pytest.mark.parametrize("value, words", [
    ("9" * 5000, ("cannot be read", "ValueError")),
    ("[" * 3000 + "]" * 3000, ("cannot be read", "RecursionError")),
    ("[" + "1," * 60000 + "1]", ("characters long", "at most 100000")),
])
def test_monstrous_set_values_are_refused(tmp_path, capsys, value, words):
    one_line(capsys, _run(tmp_path, EXAMPLE, "--set", f"liquid.fill={value}"), "--set", *words)
    assert not (tmp_path / "never").exists()


def test_a_set_key_of_ten_thousand_parts_is_refused(tmp_path, capsys):
    key = ".".join(["a"] * 10000)
    one_line(capsys, _run(tmp_path, EXAMPLE, "--set", f"{key}=1"), "--set", "10000 parts", "at most 8")


def test_a_return_spring_stronger_than_the_cylinder_is_refused(tmp_path, capsys):
    # p A = 3.8e5 Pa x 0.1297 m^2 = 49,286 N: a spring of 1e9 N means the brake never applies
    one_line(capsys, _run(tmp_path, EXAMPLE, "--set", "brake.kind=pneumatic", "--set",
                          "brake.return_spring_force=1e9"), "brake.return_spring_force", "49286 N", "never apply")
    # with a load-dependent brake the empty setting's force is the bound (1.6e5 x 0.1297 = 20,752 N)
    one_line(capsys, _run(tmp_path, EXAMPLE, "--set", "brake.kind=pneumatic", "--set", "brake.load_mode=auto",
                          "--set", "brake.return_spring_force=30000"), "empty_pressure", "20752 N")


def _rigid(tmp_path, out: str, end: float = 0.2) -> list[str]:
    return ["run", EXAMPLE, "--set", "slosh.model=rigid", "--set", f"run.end_time={end}", "--set",
            "output.figures=false", "--out", str(tmp_path / out), "--quiet"]


def test_a_full_disk_gives_one_line_and_keeps_the_checkpoint(tmp_path, capsys, monkeypatch):
    """An injected ENOSPC while timeseries.nc is written: one 'cannot write' line naming it,
    exit 2, the checkpoint kept, no .part file and no summary claiming a complete run."""
    import errno

    from railslosh.io import results

    def full(ds, path):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(results, "write_netcdf", full)
    one_line(capsys, main(_rigid(tmp_path, "full")), "cannot write", "timeseries.nc", "No space left on device")
    out = tmp_path / "full"
    assert (out / "checkpoint.npz").exists()
    assert not list(out.glob("*.part"))
    assert not (out / "summary.json").exists() or not json.loads((out / "summary.json").read_text())["complete"]


def test_a_file_size_limit_gives_one_line_not_a_crash(tmp_path):
    """``ulimit -f``: HDF5 used to segfault in its clean-up (exit 139); now the write fails as an
    OSError (Python ignores SIGXFSZ) with one line and exit 2."""
    import resource

    def limit():  # above the checkpoint (about 98 kB), below timeseries.nc (about 160 kB)
        resource.setrlimit(resource.RLIMIT_FSIZE, (102_400, 102_400))

    # the kernels compiled first: a cold cache's own write would be the one refused
    subprocess.run([sys.executable, "-m", "railslosh.cli", *_rigid(tmp_path, "warm", end=0.1)], capture_output=True,
                   timeout=600, check=True)
    args = _rigid(tmp_path, "limited", end=2.0)
    p = subprocess.run([sys.executable, "-m", "railslosh.cli", *args], capture_output=True, text=True,
                       preexec_fn=limit, timeout=600)
    assert p.returncode == 2, p.stderr[-2000:]
    err = [ln for ln in p.stderr.splitlines() if ln.startswith("railslosh: error")]
    assert len(err) == 1 and "cannot write" in err[0], p.stderr[-2000:]
    assert "timeseries.nc" in err[0], err[0]
    assert (tmp_path / "limited" / "checkpoint.npz").exists()
    assert not list((tmp_path / "limited").glob("*.part"))


def test_a_train_of_ten_thousand_vehicles_is_refused_before_set_up(tmp_path, capsys):
    """50 entries of count = 200 passed each entry's bound and sat 12 minutes in set-up at 3.3 GB."""
    many = ",".join(['{kind="tank_wagon",count=200}'] * 50)
    err = one_line(capsys, _run(tmp_path, "examples/train.toml", "--set", f"train.vehicles=[{many}]"),
                   "train.vehicles", "10000 vehicles", "at most 400")
    assert "count': 200" not in err  # the check's own line, not the whole section


def test_a_study_of_a_hundred_million_cases_is_refused_at_once(tmp_path, capsys):
    """Issue #28: a grid of 1e8 cases hung --dry-run (every case is validated first)."""
    vals = ", ".join(["0.5"] * 100)
    keys = ("liquid.fill", "liquid.density", "liquid.viscosity", "run.end_time")
    study = tmp_path / "big.toml"
    study.write_text(f'base = "{Path(EXAMPLE).resolve()}"\n[sweep]\n' + "".join(f'"{k}" = [{vals}]\n' for k in keys))
    one_line(capsys, main(["sweep", str(study), "--dry-run"]), "sweep", "100,000,000 cases", "at most 10,000")


def test_long_case_names_are_refused_or_shortened(tmp_path, capsys):
    """A 300-character case name is refused; many swept keys give a grid name that is shortened
    (with a digest, so that the points stay apart) instead of 'File name too long'."""
    from railslosh.sweep.study import _grid_names

    study = tmp_path / "named.toml"
    study.write_text(f'base = "{Path(EXAMPLE).resolve()}"\n[[case]]\nname = "{"a" * 300}"\n')
    one_line(capsys, main(["sweep", str(study), "--dry-run"]), "case[0].name", "at most 100 characters")
    names = [n for n, _ in _grid_names({f"section.a_rather_long_key_{i}": [1.0, 2.0] for i in range(12)})]
    assert max(len(n) for n in names) == 100 and len(set(names)) == len(names) == 2**12


def test_a_brake_setting_of_the_other_kind_is_refused_unless_it_is_its_default(tmp_path, capsys):
    """Issue #28: keys of another kind were ignored without a word. The paper's brake is the
    torque law: a cylinder pressure there, or a torque with the pneumatic brake, is refused; a
    value equal to the one the scenario has without it (the preset's, else the default) passes,
    so show-defaults' file and a run's own resolved scenario.toml run as written."""
    one_line(capsys, _run(tmp_path, EXAMPLE, "--set", "brake.cylinder_pressure=3e5"),
             "brake.cylinder_pressure", "brake.kind = 'pneumatic'", "this brake is 'torque'")
    one_line(capsys, _run(tmp_path, EXAMPLE, "--set", "brake.kind=pneumatic", "--set", "brake.torque_max=3000"),
             "brake.torque_max", "brake.kind = 'torque'")
    one_line(capsys, _run(tmp_path, EXAMPLE, "--set", "brake.wsp_min_speed=2.0"), "brake.wsp_min_speed = 2")
    assert main(["show-defaults"]) == 0
    defaults = tmp_path / "defaults.toml"
    defaults.write_text(capsys.readouterr().out)
    from railslosh.scenario import load_scenario, to_toml

    sc = load_scenario(defaults)  # every torque key at its default beside the pneumatic brake
    assert sc.brake.kind == "pneumatic" and sc.brake.torque_max == 2000.0
    # the Y25 preset's pneumatic values under a torque brake, as a run's scenario.toml writes them
    torque = load_scenario(None, ["brake.kind=torque", "brake.torque_max=2500"])
    again = tmp_path / "resolved.toml"
    again.write_text(to_toml(torque))
    back = load_scenario(again)
    assert back.brake == torque.brake and back.brake.cylinder_pressure == torque.brake.cylinder_pressure
    # ... but the same file with a pressure the preset does not have is refused
    with pytest.raises(Exception, match="brake.cylinder_pressure"):
        load_scenario(again, ["brake.cylinder_pressure=2.9e5"])
