"""Speeds with their unit (issue #28 item 4): ``run.initial_speed = "100 km/h"`` is 100 / 3.6
m/s, resolved to m/s in the written scenario (so it reloads to the same run); a string without
a known unit is a one-line error; the summary and the terminal give the initial speed."""

from __future__ import annotations

import json

import pytest
from conftest import one_line

from railslosh.cli import main
from railslosh.scenario import load_scenario, scenario_from_dict


@pytest.mark.parametrize("given, m_s", [("100 km/h", 100 / 3.6), ("27.5 m/s", 27.5), (" 36km/h ", 10.0),
                                        (12.0, 12.0), ("1e1 m/s", 10.0)])
def test_a_speed_with_its_unit_is_stored_in_m_s(given, m_s):
    sc = scenario_from_dict({"run": {"initial_speed": given}, "motion": {"initial_speed": given},
                             "brake": {"wsp_min_speed": "5 km/h"}})
    assert sc.run.initial_speed == pytest.approx(m_s, rel=1e-15)
    assert sc.motion.initial_speed == pytest.approx(m_s, rel=1e-15)
    assert sc.brake.wsp_min_speed == pytest.approx(5 / 3.6, rel=1e-15)


def test_the_run_writes_m_s_and_reports_the_speed(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["run", "examples/paper.toml", "--set", "slosh.model=rigid", "--set", "run.initial_speed=18 km/h",
               "--set", "run.end_time=0.05", "--set", "output.figures=false", "--out", str(out)])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "initial speed" in printed and "(18.0 km/h)" in printed
    assert load_scenario(str(out / "scenario.toml"), []).run.initial_speed == 5.0
    assert json.loads((out / "summary.json").read_text())["initial_speed_m_s"] == 5.0


@pytest.mark.parametrize("value", ["100 kmh", "fast", "100 mph", "km/h"])
def test_a_speed_without_a_known_unit_is_one_line(tmp_path, capsys, value):
    rc = main(["run", "examples/paper.toml", "--set", f"run.initial_speed={value}", "--out", str(tmp_path / "x")])
    one_line(capsys, rc, f"run.initial_speed = '{value}'", "a string with its unit")
    assert not (tmp_path / "x").exists()
