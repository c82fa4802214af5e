"""CLI: end-to-end run, outputs, bad input (exit 2, one line, nothing written), Ctrl-C."""

import json
import subprocess
import sys
import tomllib

import pytest
import xarray as xr

from railslosh.cli import main
from railslosh.scenario import Scenario, scenario_from_dict, to_toml

EXAMPLE = "examples/paper.toml"


def test_show_defaults_round_trip(capsys):
    assert main(["show-defaults"]) == 0
    text = capsys.readouterr().out
    assert scenario_from_dict(tomllib.loads(text)) == Scenario()
    assert "kg" in text and "N m" in text


def test_run_writes_everything(tmp_path, capsys):
    out = tmp_path / "r"
    rc = main(["run", EXAMPLE, "--out", str(out), "--set", "run.end_time=1.0", "--quiet"])
    assert rc == 0
    for name in ("summary.json", "timeseries.nc", "timeseries.csv", "scenario.toml"):
        assert (out / name).is_file()
    for fig in ("velocity", "deceleration", "carbody", "wheel_loads", "liquid_force"):
        assert (out / "figures" / f"{fig}.png").is_file()
    s = json.loads((out / "summary.json").read_text())
    keys = ("slosh_model dof_count fill liquid_mass_kg total_mass_kg complete stopped stopping_time_s "
            "stopping_distance_m max_deceleration_m_s2 mean_deceleration_m_s2 max_abs_slosh_force_x_N "
            "max_abs_slosh_moment_y_Nm max_abs_carbody_vertical_m max_abs_carbody_pitch_rad "
            "max_abs_carbody_roll_rad initial_wheel_loads_N min_wheel_load_N max_wheel_unloading_ratio "
            "wall_time_s railslosh_version").split()
    assert all(k in s for k in keys)
    assert s["complete"] is True and s["stopped"] is False and s["dof_count"] == 22
    ds = xr.open_dataset(out / "timeseries.nc", engine="h5netcdf")
    for v in ("x", "v", "a", "z_c", "theta_c", "phi_c", "F_fx", "F_fz", "M_fx", "M_fy",
              "wheel_load", "creep_force", "brake_torque"):
        assert "units" in ds[v].attrs and "long_name" in ds[v].attrs
    assert ds["wheel_load"].shape[1] == 8 and ds["creep_force"].shape[1] == 4
    assert "railslosh_version" in ds.attrs and "[liquid]" in ds.attrs["scenario"]
    ds.close()
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert "v [m s-1]" in header and "wheel_load_8 [N]" in header
    resolved = tomllib.loads((out / "scenario.toml").read_text())
    assert resolved["run"]["end_time"] == 1.0


BAD = [
    (["--set", "liquid.fill=1.5"], "liquid.fill"),
    (["--set", "liquid.fill=0"], "liquid.fill"),
    (["--set", "wagon.M_c=-100"], "wagon.M_c"),
    (["--set", "slosh.model=magic"], "slosh.model"),
    (["--set", "liquid.colour=1"], "liquid.colour"),
    (["--set", "run.end_time=abc"], "run.end_time"),
    (["--set", "nofield"], "--set"),
]


@pytest.mark.parametrize("extra,key", BAD)
def test_bad_input_exit_2(tmp_path, capsys, extra, key):
    out = tmp_path / "never"
    rc = main(["run", EXAMPLE, "--out", str(out), *extra])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and key in err
    assert not out.exists()


def test_malformed_toml_and_missing_file(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[liquid\nfill = 0.5\n")
    out = tmp_path / "never"
    assert main(["run", str(bad), "--out", str(out)]) == 2
    assert "malformed TOML" in capsys.readouterr().err
    assert main(["run", str(tmp_path / "nope.toml"), "--out", str(out)]) == 2
    assert not out.exists()


def test_cli_subprocess_exit_status(tmp_path):
    p = subprocess.run([sys.executable, "-m", "railslosh.cli", "run", EXAMPLE, "--set", "liquid.fill=2",
                        "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert p.returncode == 2 and "liquid.fill = 2" in p.stderr


def test_interrupt_writes_incomplete(tmp_path):
    """Ctrl-C mid-run: what was computed is written and marked incomplete."""
    import railslosh
    from railslosh.io.results import write_run
    from railslosh.simulation import Callback

    def boom(sim):
        if sim.time >= 0.5:
            raise KeyboardInterrupt

    sc = scenario_from_dict({"run": {"end_time": 5.0}})
    res = railslosh.simulate(sc, callbacks=[Callback(lambda s: True, boom)])
    assert res.summary["complete"] is False and res.summary["interrupted"] is True
    write_run(res, tmp_path / "part", figures=False)
    s = json.loads((tmp_path / "part" / "summary.json").read_text())
    assert s["complete"] is False and 0.4 < s["end_time_s"] < 1.0


def test_to_toml_lists_every_field():
    text = to_toml(Scenario())
    for key in ("fill", "density", "viscosity", "torque_max", "torque_per", "ramp_time",
                "initial_speed", "end_time", "exchange_step", "model", "length", "radius"):
        assert f"{key} =" in text


def test_docs_scenario_reference_is_current():
    from pathlib import Path

    from railslosh.scenario import reference_markdown

    doc = Path(__file__).resolve().parents[1] / "docs" / "scenario.md"
    assert doc.read_text() == reference_markdown(), "run: python -m railslosh.scenario"


def test_sigint_stops_cleanly(tmp_path):
    """A real SIGINT to `railslosh run`: exit 130, partial results, summary complete = false."""
    import signal
    import time

    out = tmp_path / "sig"
    p = subprocess.Popen([sys.executable, "-m", "railslosh.cli", "run", EXAMPLE, "--out", str(out),
                          "--set", "run.end_time=36000", "--set", "output.figures=false",
                          "--set", "slosh.model=rigid"],
                         stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    first = p.stderr.readline()  # the progress log's first line: the time loop has started
    if "compiling kernels" in first:  # a cold numba cache says so first
        first = p.stderr.readline()
    assert "t =" in first
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and s["interrupted"] is True
    assert (out / "timeseries.nc").is_file()


def test_cfd_fields_written_for_paraview(tmp_path):
    """output.fields_interval: one .vti per interval with the liquid fraction, and a .pvd."""
    out = tmp_path / "f"
    rc = main(["run", EXAMPLE, "--out", str(out), "--quiet", "--set", "run.end_time=0.2",
               "--set", "slosh.cells=3000", "--set", "output.fields_interval=0.1", "--set", "output.figures=false"])
    assert rc == 0
    vti = sorted((out / "fields").glob("liquid_*.vti"))
    assert len(vti) == 3  # t = 0, 0.1, 0.2
    head = vti[0].read_bytes()[:4000]
    assert b"ImageData" in head and b"fraction" in head and b"velocity" in head
    pvd = (out / "fields" / "liquid.pvd").read_text()
    assert pvd.count("<DataSet") == 3 and 'timestep="0.2' in pvd


def test_fields_interval_needs_cfd(tmp_path, capsys):
    out = tmp_path / "never"
    rc = main(["run", EXAMPLE, "--out", str(out), "--set", "slosh.model=rigid", "--set", "output.fields_interval=0.1"])
    assert rc == 2 and "output.fields_interval" in capsys.readouterr().err
    assert not out.exists()


def test_train_summary_table_shows_the_in_train_forces(capsys):
    """A train's terminal summary lists the peak coupler forces and where they are, not the single
    wagon's slosh-load rows (which a train leaves empty)."""
    from railslosh.cli import _summary_table

    s = {"vehicles": 6, "slosh_model": "mechanical", "complete": True, "train_stopping_distance_m": 626.3,
         "max_coupler_compression_N": 62346.0, "max_coupler_compression_coupling": 10,
         "max_coupler_tension_N": 46657.7, "max_wheel_unloading_vehicle": 2}
    _summary_table(s)
    out = capsys.readouterr().out
    assert "max coupler compression" in out and "62.35" in out and "kN" in out and "coupling of max compression" in out
    assert "peak slosh force" not in out
    _summary_table({"slosh_model": "rigid", "complete": True, "stopping_distance_m": 22.5})
    out = capsys.readouterr().out
    assert "peak slosh force" in out and "coupler" not in out


def test_a_speed_meant_in_km_h_warns(tmp_path, capsys):
    """run.initial_speed = 100 (meant as km/h) runs at 360 km/h: the summary and the terminal say
    so, naming the unit (issue 28); 27.78 m/s (100 km/h) does not warn."""
    f = tmp_path / "s.toml"
    f.write_text('[slosh]\nmodel = "rigid"\n[run]\nend_time = 0.5\nexchange_step = 0.05\n[output]\nfigures = false\n')
    assert main(["run", str(f), "--out", str(tmp_path / "fast"), "--quiet", "--set", "run.initial_speed=100"]) == 0
    s = json.loads((tmp_path / "fast" / "summary.json").read_text())
    assert any("360 km/h" in w and "m/s" in w for w in s["warnings"])
    assert "360 km/h" in capsys.readouterr().err
    assert main(["run", str(f), "--out", str(tmp_path / "ok"), "--quiet", "--set", "run.initial_speed=27.78"]) == 0
    assert "warnings" not in json.loads((tmp_path / "ok" / "summary.json").read_text())
