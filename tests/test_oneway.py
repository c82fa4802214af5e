"""The one-way CFD path of a train (io/oneway.py, docs/train.md): a train run with
output.motion_table writes each tank wagon's motion table, equal to its recorded tank
kinematics, and a study that validates into one prescribed CFD case per wagon."""

from __future__ import annotations

import numpy as np
import xarray as xr

from railslosh.cli import main
from railslosh.motion import parse_motion_table
from railslosh.sweep.study import load_study


def test_train_writes_per_wagon_motion_tables_and_a_cfd_study(tmp_path):
    sc = tmp_path / "train.toml"
    sc.write_text('''
[run]
initial_speed = 5.0
end_time = 0.5
rtol = 1e-4
atol = 1e-6
[slosh]
model = "mechanical"
[output]
motion_table = true
figures = false
[train]
vehicles = [{ kind = "vehicle", mass = 80000.0, length = 19.5 },
            { kind = "tank_wagon", count = 2 }, { kind = "tank_wagon", fill = 0.3 }]
''')
    out = tmp_path / "run"
    assert main(["run", str(sc), "--out", str(out), "--quiet"]) == 0
    ds = xr.open_dataset(out / "timeseries.nc")
    assert not (out / "tank_motion_01.csv").exists()  # the locomotive has no tank
    for k in (2, 3, 4):
        rows = parse_motion_table((out / f"tank_motion_{k:02d}.csv").read_text(), "t")
        g = ds["vehicle_g_eff"].values[:, k - 1]
        assert np.allclose(rows[:, 0], ds["time"].values, rtol=0, atol=1e-12)
        ref = -g
        ref[:, 2] += 9.81
        assert np.allclose(rows[:, 1:4], ref, rtol=1e-12, atol=1e-12)  # (0, 0, g) - g_eff
        assert np.allclose(rows[:, 4:7], ds["vehicle_omega"].values[:, k - 1], atol=1e-12)
        assert np.all(np.abs(g[:, 0]) > 0.0)  # the wagons braked: the tables are not empty motion
    study = load_study(out / "oneway_cfd.toml")
    names = [c.name for c in study.cases]
    assert names == ["wagon_02", "wagon_03", "wagon_04"]
    for c in study.cases:
        s = c.scenario
        assert s.run.mode == "prescribed" and s.motion.kind == "table" and s.slosh.model == "cfd"
        assert s.train.vehicles is None
    assert study.cases[0].scenario.liquid.fill == 0.5 and study.cases[2].scenario.liquid.fill == 0.3


def test_overwrite_removes_a_trains_motion_tables(tmp_path):
    """--overwrite of a train's run directory leaves no motion table or study of the old run
    (a shorter train would otherwise sit beside a longer one's tank_motion_kk.csv), and nobody
    else's file goes."""
    from railslosh.io.outdir import remove_results

    for n in ("summary.json", "tank_motion_02.csv", "tank_motion_17.csv", "oneway_cfd.toml", "oneway_base.toml",
              "notes.txt", "tank_motion_notes.csv"):
        (tmp_path / n).write_text("x")
    remove_results(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt", "tank_motion_notes.csv"]
