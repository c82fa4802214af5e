"""``railslosh compare`` (issue #28 item 3): frozen against sloshing liquid, side by side. The
table's values and differences are each run's own summary.json numbers (read independently
here); the quasi-static liquid pitches the car body more than the frozen one, so its smallest
wheel load is lower (a sign the difference column must keep); bad input exits 2 with one line."""

from __future__ import annotations

import csv
import json

import matplotlib.image as mpimg
import numpy as np
import pytest
import xarray as xr
from conftest import one_line

from railslosh.cli import main
from railslosh.compare import _series

EXAMPLE = "examples/paper.toml"


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("cmp")
    for model in ("rigid", "quasi_static"):
        assert main(["run", EXAMPLE, "--set", f"slosh.model={model}", "--set", "run.end_time=1.0", "--set",
                     "liquid.fill=0.5", "--set", "output.figures=false", "--out", str(base / model), "--quiet"]) == 0
    return base


def test_the_table_holds_each_runs_numbers_and_their_differences(two_runs, capsys):
    out = two_runs / "cmp"
    assert main(["compare", str(two_runs / "rigid"), str(two_runs / "quasi_static"), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "min wheel load [N]" in printed  # the unit survives the terminal table
    a = json.loads((two_runs / "rigid" / "summary.json").read_text())
    b = json.loads((two_runs / "quasi_static" / "summary.json").read_text())
    rows = {r[0]: r for r in csv.reader((out / "compare.csv").open())}
    row = rows["min wheel load [N]"]
    assert float(row[1]) == pytest.approx(a["min_wheel_load_N"], rel=1e-4)
    assert float(row[2]) == pytest.approx(b["min_wheel_load_N"], rel=1e-4)
    diff = float(row[3].split()[0])
    assert diff == pytest.approx(b["min_wheel_load_N"] - a["min_wheel_load_N"], rel=1e-3)
    assert diff < 0  # the quasi-static liquid unloads the front wheels more than the frozen cargo
    assert rows["slosh model"][1:3] == ["rigid", "quasi_static"]
    img = mpimg.imread(out / "compare.png")
    assert img.shape[0] > 500 and img.std() > 0.01
    assert "| quantity |" in (out / "compare.md").read_text()


def test_bad_input(two_runs, tmp_path, capsys):
    run = str(two_runs / "rigid")
    one_line(capsys, main(["compare", run, "--out", str(tmp_path / "o")]), "RUN", "two or more")
    one_line(capsys, main(["compare", run, str(tmp_path), "--out", str(tmp_path / "o")]), "RUN", "not a run directory")
    one_line(capsys, main(["compare", run, run, "--out", run]), "--out", "holds the results")
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "summary.json").write_text("{not json")
    (bad / "timeseries.nc").write_bytes(b"\x89HDF\r\n")
    one_line(capsys, main(["compare", run, str(bad), "--out", str(tmp_path / "o")]), "RUN", "summary.json is damaged")
    (bad / "summary.json").write_text("{}")
    one_line(capsys, main(["compare", run, str(bad), "--out", str(tmp_path / "o")]), "RUN", "timeseries.nc cannot")
    assert not (tmp_path / "o").exists()


def test_a_trains_coupler_force_is_its_envelope():
    f = np.array([[1.0, -3.0, 2.0], [-5.0, 4.0, 0.5]])
    ds = xr.Dataset({"coupler_force": (("time", "coupling"), f)}, coords={"time": [0.0, 0.1]})
    t, v = _series(ds, "coupler_force")
    np.testing.assert_array_equal(v, [[-3.0, 2.0], [-5.0, 4.0]])  # (compression, tension) per time
    assert _series(ds, "F_fx") is None
