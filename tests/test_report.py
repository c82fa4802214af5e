"""railslosh report on a small real sweep: the paper's study run with the rigid model."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest

from railslosh.cli import main
from railslosh.report import load_sweep, primary_cases, viscosity_groups, write_report
from railslosh.sweep import load_study, run_sweep

ROOT = Path(__file__).resolve().parents[1]
QUICK = ["slosh.model=rigid", "run.end_time=11", "run.exchange_step=0.05", "output.figures=false"]
FIGS = ("fig09_centroid", "fig10_speed", "fig12_slosh_loads", "fig13_carbody", "fig14_viscosity",
        "fig15_stopping_distance")


@pytest.fixture(scope="module")
def reported(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper_study")
    res = run_sweep(load_study(ROOT / "examples/paper_study.toml", QUICK), out, workers=2,
                    progress=False)
    assert res.exit_code == 0
    assert main(["report", str(out), "--quiet"]) == 0
    return out, {o.case.name: o.summary for o in res.outcomes}


def _table(path: Path) -> dict[str, dict[str, str]]:
    with open(path) as f:
        return {r["case"]: r for r in csv.DictReader(f)}


def test_table2_is_what_was_run(reported):
    out, summaries = reported
    t = _table(out / "report" / "table2.csv")
    assert set(t) == set(summaries)
    for name, s in summaries.items():
        r = t[name]
        assert float(r["stopping distance [m]"]) == pytest.approx(s["stopping_distance_m"], rel=1e-12)
        assert float(r["max braking deceleration [m/s²]"]) == pytest.approx(s["max_deceleration_m_s2"], rel=1e-12)
        assert float(r["liquid mass [kg]"]) == pytest.approx(s["liquid_mass_kg"], rel=1e-12)
    # rigid cargo with T_bmax per wheel: docs/model.md, correction 15 (18.3 / 23.2 / 28.1 m)
    for fill, d in ((30, 18.3), (50, 23.2), (70, 28.1)):
        r = t[f"rigid-{fill}"]
        assert float(r["fill [%]"]) == fill and float(r["stopping distance [m]"]) == pytest.approx(d, abs=0.06)
        assert r["paper: stopping distance [m]"] != ""  # shown beside the paper's value
    assert float(t["rigid-30"]["paper: stopping distance [m]"]) == 27.5
    assert float(t["rigid-70"]["paper: liquid mass [kg]"]) == 45351
    e = t["empty"]
    assert float(e["fill [%]"]) == 0 and float(e["liquid mass [kg]"]) == 0 and e["paper: stopping distance [m]"] == ""
    assert float(e["stopping distance [m]"]) < 0.6 * float(t["rigid-30"]["stopping distance [m]"])
    assert all(r["brake"] == "2000 N m per wheel" for r in t.values())
    md = (out / "report" / "report.md").read_text()
    assert "2000 N m per wheel" in md and "correction 15" in md


def test_grouping_by_recorded_overrides(reported):
    out, _ = reported
    sw = load_sweep(out)
    prim, caption = primary_cases(sw)
    assert [c.name for c in prim] == ["fill-0.3_viscosity-0.001", "fill-0.5_viscosity-0.001",
                                      "fill-0.7_viscosity-0.001"]
    assert caption == "μ = 0.001 Pa s"
    groups = viscosity_groups(sw)
    assert [[c.name for c in g] for g in groups] == [
        [f"fill-{f}_viscosity-0.001", f"fill-{f}_viscosity-0.05"] for f in (0.3, 0.5, 0.7)]
    v = _table(out / "report" / "viscosity.csv")
    # the rigid model has no viscosity in it: the pairs must agree exactly
    assert all(float(r["Δ stopping distance [m]"]) == 0.0 for r in v.values())


def test_figures_written(reported):
    import matplotlib.image as mpimg

    out, _ = reported
    md = (out / "report" / "report.md").read_text()
    for name in FIGS:
        png = out / "report" / f"{name}.png"
        img = mpimg.imread(png)
        assert img.shape[0] > 300 and img.shape[1] > 500 and img.std() > 0.01, name
        assert f"({name}.png)" in md


def test_missing_case_and_other_out(reported, tmp_path):
    out, _ = reported
    copy = tmp_path / "sweep"
    shutil.copytree(out, copy, ignore=shutil.ignore_patterns("report"))
    (copy / "cases" / "empty" / "summary.json").unlink()  # e.g. a lost case
    paths = write_report(copy, tmp_path / "rep")
    assert (tmp_path / "rep" / "report.md") in paths
    assert "without results: empty" in (tmp_path / "rep" / "report.md").read_text()
    assert "empty" not in _table(tmp_path / "rep" / "table2.csv")
    assert json.loads((copy / "sweep.json").read_text())["cases"][6]["name"] == "empty"


def test_not_a_sweep_dir(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "sweep.json" in capsys.readouterr().err


def test_fill_map(reported):
    """The paper study sweeps three fills: the report adds the fill-level map, whose rows are the
    grid cases' summaries and whose rule column is RID/ADR 4.3.2.2.4 (fill <= 20 % or >= 80 %)."""
    import matplotlib.image as mpimg

    from railslosh.fillmap import rule

    out, summaries = reported
    with open(out / "report" / "fill_map.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6  # 3 fills x 2 viscosities; the explicit cases are not on the map
    for r in rows:
        s = summaries[f"fill-{float(r['fill [%]']) / 100:g}_viscosity-{r['group'].split('= ')[1]}"]
        assert float(r["stopping distance [m]"]) == pytest.approx(s["stopping_distance_m"], rel=1e-12)
        assert float(r["max wheel unloading [1]"]) == pytest.approx(s["max_wheel_unloading_ratio"], rel=1e-12)
        assert r["RID/ADR (undivided shell)"] == "not allowed" and r["max coupler compression [kN]"] == ""
    # a torque-limited brake stops a heavier wagon later: the distance grows with the fill
    water = [float(r["stopping distance [m]"]) for r in rows if r["group"].endswith("0.001")]
    assert water == sorted(water) and water[0] < water[-1]
    img = mpimg.imread(out / "report" / "fig16_fill_map.png")
    assert img.shape[0] > 300 and img.std() > 0.01
    assert "Fill-level safety map" in (out / "report" / "report.md").read_text()
    assert [rule(f) for f in (0.05, 0.2, 0.2001, 0.5, 0.7999, 0.8, 0.95)] == [
        "allowed", "allowed", "not allowed", "not allowed", "not allowed", "allowed", "allowed"]


def test_a_train_sweep_draws_only_what_its_runs_have(tmp_path, recwarn):
    """Issue #28: figures 9, 12 and 13 (the single wagon's liquid centroid, slosh loads and car
    body) of a train sweep were empty axes that report.md embedded, with a matplotlib warning."""
    st = tmp_path / "train_study.toml"
    st.write_text('name = "t"\n[scenario.run]\nend_time = 0.2\ninitial_speed = 10.0\n'
                  '[scenario.slosh]\nmodel = "rigid"\n[scenario.output]\nfigures = false\n'
                  '[scenario.train]\nvehicles = [{kind = "vehicle", preset = "db151"}, {kind = "tank_wagon"}]\n'
                  '[sweep]\n"liquid.fill" = [0.3, 0.6]\n')
    assert main(["sweep", str(st), "--out", str(tmp_path / "sw"), "--workers", "1", "--quiet"]) == 0
    assert main(["report", str(tmp_path / "sw")]) == 0
    rep = tmp_path / "sw" / "report"
    for name in ("fig09_centroid.png", "fig12_slosh_loads.png", "fig13_carbody.png"):
        assert not (rep / name).exists()
    assert (rep / "fig10_speed.png").is_file()
    md = (rep / "report.md").read_text()
    assert "Figure 12: slosh force and moment: not drawn" in md and "fig12_slosh_loads.png" not in md
    assert not [w for w in recwarn if "No artists with labels" in str(w.message)]
    # issue #28: --out into another run's (here a case's) folder was written into without a word
    case = next(p for p in (tmp_path / "sw" / "cases").iterdir() if p.is_dir())
    before = sorted(q.name for q in case.iterdir())
    assert main(["report", str(tmp_path / "sw"), "--out", str(case)]) == 2
    assert sorted(q.name for q in case.iterdir()) == before
    assert main(["report", str(tmp_path / "sw"), "--out", str(tmp_path / "sw")]) == 2  # the sweep's own folder
    # a sweep.json edited so that one case's dir is the other's: refused, not shown under the wrong name
    index = tmp_path / "sw" / "sweep.json"
    original = index.read_text()
    meta = json.loads(original)
    meta["cases"][1]["dir"] = meta["cases"][0]["dir"]
    index.write_text(json.dumps(meta))
    assert main(["report", str(tmp_path / "sw"), "--out", str(tmp_path / "rep2")]) == 2
    assert not (tmp_path / "rep2").exists()
    index.write_text(original)
    # a case summary edited to hold a string for a number, or a truncated timeseries.nc: one line, exit 2
    summary = case / "summary.json"
    good = summary.read_text()
    summary.write_text(json.dumps(json.loads(good) | {"max_deceleration_m_s2": "fast"}))
    assert main(["report", str(tmp_path / "sw"), "--out", str(tmp_path / "rep3")]) == 2
    summary.write_text(good)
    nc = case / "timeseries.nc"
    nc.write_bytes(nc.read_bytes()[:2000])
    assert main(["report", str(tmp_path / "sw"), "--out", str(tmp_path / "rep4")]) == 2
