"""``railslosh export openfoam`` (issue #28 item 5) and ``railslosh compare`` of the case's
forces, without OpenFOAM: the dictionaries' headers and syntax, the STL against the tank, the
motion table's axis conversion (a braking row: ax < 0 and the nose dipping, wy < 0, in tank
axes; in the case's x forward, y left, z up: ax < 0 and wy > 0), the fill's volume, the
baffles, the gas rule, bad input, and a v1912 force.dat read back in tank axes."""

from __future__ import annotations

import csv
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import one_line

from railslosh.cli import main
from railslosh.compare import _read_run
from railslosh.io.openfoam import parse_acceleration_table, window_means
from railslosh.scenario import load_scenario
from railslosh.tank import build_tank

RUN = ["--set", "slosh.model=rigid", "--set", "output.figures=false", "--quiet"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A coupled paper run with its tank_motion.csv, and a baffled guide-tank run without one."""
    base = tmp_path_factory.mktemp("export")
    assert main(["run", "examples/paper.toml", "--set", "run.end_time=0.2", "--set", "output.motion_table=true",
                 *RUN, "--out", str(base / "paper")]) == 0
    assert main(["run", "examples/guide_own_tank.toml", "--set", "run.end_time=0.1", *RUN,
                 "--out", str(base / "baffles")]) == 0
    for name in ("paper", "baffles"):
        assert main(["export", "openfoam", str(base / name), str(base / f"{name}_case"), "--cells", "5000",
                     "--quiet"]) == 0
    return base


# ----------------------------------------------------------------------------- a dictionary checker

_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[{}();]|[^\s{}();"]+')


def _tokens(text: str) -> list[str]:
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return _TOKEN.findall(text)


def parse_foam(text: str) -> dict:
    """A small OpenFOAM-dictionary parser: entries ``key value ... ;`` (values may hold
    balanced parentheses) and ``key { ... }``; raises AssertionError on unbalanced braces or
    parentheses, a missing ``;`` or a stray token."""
    toks = _tokens(text)
    pos = 0

    def block(end: str | None) -> dict:
        nonlocal pos
        out: dict = {}
        while pos < len(toks):
            key = toks[pos]
            if key == end:
                pos += 1
                return out
            assert key not in "{}();", f"stray {key!r} at token {pos}"
            pos += 1
            assert pos < len(toks), f"{key}: no value"
            if toks[pos] == "{":
                pos += 1
                out[key] = block("}")
                continue
            value, depth = [], 0
            while True:
                assert pos < len(toks), f"{key}: no ';'"
                t = toks[pos]
                pos += 1
                if t == "(":
                    depth += 1
                elif t == ")":
                    depth -= 1
                    assert depth >= 0, f"{key}: unbalanced ')'"
                elif t in "{}":
                    assert depth > 0, f"{key}: brace in a value"  # e.g. ( { file ...; } ) lists
                elif t == ";" and depth == 0:
                    break
                value.append(t)
            out[key] = value
        assert end is None, f"missing {end!r}"
        return out

    return block(None)


def _dictionaries(case: Path) -> list[Path]:
    skip = {"acceleration.dat", "tank_motion.csv", "tank.stl"}
    return sorted(p for d in ("system", "constant", "0", "0.orig") for p in (case / d).rglob("*")
                  if p.is_file() and p.name not in skip)


def test_the_checker_finds_broken_dictionaries():
    assert parse_foam("a 1; b { c (1 2 (3)); }")["b"]["c"] == ["(", "1", "2", "(", "3", ")", ")"]
    for bad in ("a 1", "a { b 1; ", "a (1 2;", "a 1; }", "a ) 1;"):
        with pytest.raises(AssertionError):
            parse_foam(bad)


def test_every_dictionary_has_its_header_and_parses(runs):
    for name in ("paper_case", "baffles_case"):
        case = runs / name
        files = _dictionaries(case)
        names = {p.relative_to(case).as_posix() for p in files}
        for need in ("system/blockMeshDict", "system/snappyHexMeshDict", "system/setAlphaFieldDict",
                     "system/controlDict", "system/fvSchemes", "system/fvSolution", "system/surfaceFeatureExtractDict",
                     "constant/transportProperties", "constant/g", "constant/fvOptions", "0/U", "0/p_rgh",
                     "0/alpha.water", "0.orig/alpha.water"):
            assert need in names
        for p in files:
            d = parse_foam(p.read_text())
            head = d["FoamFile"]
            assert head["object"] == [p.name], p
            assert head["version"] == ["2.0"] and head["format"] == ["ascii"]
            want = {"g": "uniformDimensionedVectorField", "U": "volVectorField"}.get(
                p.name, "volScalarField" if p.parent.name.startswith("0") else "dictionary")
            assert head["class"] == [want], p
        ctl = parse_foam((case / "system/controlDict").read_text())
        assert ctl["application"] == ["interFoam"] and ctl["adjustTimeStep"] == ["yes"]
        assert float(ctl["maxCo"][0]) == 0.5 and float(ctl["maxAlphaCo"][0]) == 0.5
        f = ctl["functions"]["forces"]
        assert f["type"] == ["forces"] and f["writeControl"] == ["timeStep"] and f["writeInterval"] == ["1"]
        assert f["CofR"] == ["(", "0", "0", "0", ")"]
        opts = parse_foam((case / "constant/fvOptions").read_text())["tankMotion"]
        assert opts["type"] == ["tabulatedAccelerationSource"]
        allrun = (case / "Allrun").read_text()
        assert (case / "Allrun").stat().st_mode & 0o111
        for app in ("blockMesh", "surfaceFeatureExtract", "snappyHexMesh -overwrite", "setAlphaField", "interFoam"):
            assert f"step {app}" in allrun


def _stl(path: Path) -> dict[str, np.ndarray]:
    """Vertices (M, 3, 3) per solid of an ASCII STL."""
    out, name, verts = {}, None, []
    for line in path.read_text().splitlines():
        w = line.split()
        if w and w[0] == "solid":
            name, verts = w[1], []
        elif w and w[0] == "vertex":
            verts.append([float(x) for x in w[1:]])
        elif w and w[0] == "endsolid":
            out[name] = np.array(verts).reshape(-1, 3, 3)
    return out


def _block_box(case: Path) -> np.ndarray:
    d = parse_foam((case / "system/blockMeshDict").read_text())
    nums = [float(t) for t in d["vertices"] if t not in "()"]
    return np.array(nums).reshape(8, 3)


def test_the_stl_is_the_tank_and_the_background_box_contains_it(runs):
    sc = load_scenario(str(runs / "paper" / "scenario.toml"), [])
    solids = _stl(runs / "paper_case/constant/triSurface/tank.stl")
    assert list(solids) == ["shell"]
    v = solids["shell"].reshape(-1, 3)
    L, R = sc.tank.length, sc.tank.radius
    np.testing.assert_allclose(v.min(axis=0), [-L / 2, -R, -R], atol=1e-9)
    np.testing.assert_allclose(v.max(axis=0), [L / 2, R, R], atol=1e-9)
    box = _block_box(runs / "paper_case")
    assert np.all(box.min(axis=0) < v.min(axis=0)) and np.all(box.max(axis=0) > v.max(axis=0))
    d = parse_foam((runs / "paper_case/system/blockMeshDict").read_text())
    n = [int(t) for t in d["blocks"][d["blocks"].index(")") + 2:][:3]]
    assert 4000 < np.prod(n) < 9000  # --cells 5000 over the tank's bounding box, a margin cell wider
    g, level = _level(runs / "paper_case")
    rows = (-level - box[:, 2].min()) / ((box[:, 2].max() - box[:, 2].min()) / n[2])
    assert rows == pytest.approx(round(rows), abs=1e-9)  # a row of cell faces on the rest level


def test_the_motion_table_is_the_runs_in_case_axes(runs):
    rows = np.loadtxt(runs / "paper" / "tank_motion.csv", delimiter=",", skiprows=1)
    case = parse_acceleration_table((runs / "paper_case/constant/acceleration.dat").read_text())
    assert len(case) == len(rows) + 1  # every row of the run, and the last held beyond the end
    np.testing.assert_array_equal(case[-1, 1:], case[-2, 1:])
    assert case[-1, 0] > rows[-1, 0]
    k = len(rows) - 1  # 0.2 s into the braking: decelerating, the nose dipping
    ax, wy, alphay = rows[k, 1], rows[k, 5], rows[k, 8]
    assert ax < -0.05 and wy < 0 and alphay != 0
    t, a, w, al = case[k, 0], case[k, 1:4], case[k, 4:7], case[k, 7:10]
    assert t == pytest.approx(rows[k, 0])
    assert a[0] == pytest.approx(ax, rel=1e-11) and a[0] < 0  # x forward in both
    assert w[1] == pytest.approx(-wy, rel=1e-11) and w[1] > 0  # y left: nose down is +w_y
    assert al[1] == pytest.approx(-alphay, rel=1e-11)
    np.testing.assert_allclose(a, rows[k, 1:4] * [1, -1, -1], rtol=1e-11, atol=1e-300)
    np.testing.assert_allclose(w, rows[k, 4:7] * [1, -1, -1], rtol=1e-11, atol=1e-300)
    g = parse_foam((runs / "paper_case/constant/g").read_text())
    assert [float(x) for x in g["value"][1:4]] == [0.0, 0.0, -9.81]  # z up


def _level(case: Path) -> tuple[np.ndarray, float]:
    """(unit g in tank axes, level along it) from a case's setAlphaFieldDict (a plane: the
    liquid on the side opposite its direction)."""
    d = parse_foam((case / "system/setAlphaFieldDict").read_text())
    assert d["field"] == ["alpha.water"] and d["type"] == ["plane"]
    origin, normal = (np.array([float(t) for t in d[k] if t not in "()"]) for k in ("origin", "direction"))
    g_case = -normal / np.linalg.norm(normal)
    return g_case * [1, -1, -1], float(g_case @ origin)


def test_the_fill_is_the_runs_liquid_volume(runs):
    for name in ("paper", "baffles"):
        summary = json.loads((runs / name / "summary.json").read_text())
        sc = load_scenario(str(runs / name / "scenario.toml"), [])
        tank = build_tank(sc.tank)
        g, level = _level(runs / f"{name}_case")
        v = tank.region_below(g, level).volume
        assert v == pytest.approx(summary["liquid_mass_kg"] / sc.liquid.density, rel=0.01)
        t = parse_foam((runs / f"{name}_case/constant/transportProperties").read_text())
        assert float(t["water"]["rho"][0]) == sc.liquid.density
        assert float(t["water"]["nu"][0]) == pytest.approx(sc.liquid.viscosity / sc.liquid.density)


def test_the_baffles_are_zero_thickness_wall_zones(runs):
    sc = load_scenario(str(runs / "baffles" / "scenario.toml"), [])
    solids = _stl(runs / "baffles_case/constant/triSurface/tank.stl")
    assert list(solids) == ["shell", "baffle0", "baffle1"]
    for i, b in enumerate(sc.tank.baffles):
        np.testing.assert_allclose(solids[f"baffle{i}"][:, :, 0], b.x, atol=1e-12)
    r0 = np.hypot(solids["baffle0"][:, :, 1], solids["baffle0"][:, :, 2])
    assert r0.min() == pytest.approx(sc.tank.baffles[0].size)  # the circular manway is open
    z1 = -solids["baffle1"][:, :, 2]  # tank z down: the plate stops above the drain slot
    assert z1.max() == pytest.approx(sc.tank.radius - sc.tank.baffles[1].size)
    snap = parse_foam((runs / "baffles_case/system/snappyHexMeshDict").read_text())
    regions = snap["castellatedMeshControls"]["refinementSurfaces"]["tank"]["regions"]
    for i in range(2):
        assert regions[f"baffle{i}"]["faceZone"] == [f"baffle{i}"]
        assert regions[f"baffle{i}"]["faceType"] == ["baffle"]
    assert "faceZone" not in regions["shell"]
    loc = np.array([float(t) for t in snap["castellatedMeshControls"]["locationInMesh"] if t not in "()"])
    tank = build_tank(sc.tank)
    g, level = _level(runs / "baffles_case")
    p = loc * [1, -1, -1]
    assert tank.contains(p[None])[0] and g @ p > level  # in the liquid at rest


def _gas(runs: Path, tmp_path: Path, gas: str, density: float) -> float:
    run = tmp_path / f"run_{gas}"
    shutil.copytree(runs / "paper", run)
    text = (run / "scenario.toml").read_text()
    text = re.sub(r'(?m)^gas = "\w+"', f'gas = "{gas}"', text)
    text = re.sub(r"(?m)^density = 1000\.0", f"density = {density}", text, count=1)
    (run / "scenario.toml").write_text(text)
    assert main(["export", "openfoam", str(run), str(tmp_path / f"case_{gas}"), "--cells", "2000", "--quiet"]) == 0
    t = parse_foam((tmp_path / f"case_{gas}/constant/transportProperties").read_text())
    assert float(t["water"]["rho"][0]) == density
    assert float(t["air"]["nu"][0]) == 1.5e-5
    return float(t["air"]["rho"][0])


def test_the_gas_void_and_air(runs, tmp_path):
    assert _gas(runs, tmp_path, "void", 850.0) == pytest.approx(850.0 * 1.2 / 1000.0)  # the water/air ratio
    assert _gas(runs, tmp_path, "air", 850.0) == pytest.approx(1.204)  # slosh.gas_density
    assert "density ratio" in (tmp_path / "case_void/README.md").read_text()


def test_the_motion_from_the_time_series_without_a_table(runs, tmp_path):
    import xarray as xr

    rows = parse_acceleration_table((runs / "baffles_case/constant/acceleration.dat").read_text())
    ds = xr.load_dataset(runs / "baffles" / "timeseries.nc", engine="h5netcdf")
    assert len(rows) == len(ds["time"]) + 1
    np.testing.assert_allclose(rows[:-1, 1], -ds["g_eff"].values[:, 0], atol=1e-15)
    np.testing.assert_allclose(rows[:-1, 5], -ds["omega"].values[:, 1], atol=1e-15)
    run = tmp_path / "bare"
    shutil.copytree(runs / "baffles", run)
    ds.drop_vars(["g_eff", "omega", "alpha"]).to_netcdf(run / "timeseries.nc", engine="h5netcdf")
    assert main(["export", "openfoam", str(run), str(tmp_path / "c")]) == 2


def test_bad_input(runs, tmp_path, capsys):
    run = str(runs / "paper")
    one_line(capsys, main(["export", "openfoam", str(tmp_path / "nothing"), str(tmp_path / "c")]), "RUN",
             "not a run directory")
    one_line(capsys, main(["export", "openfoam", str(tmp_path), str(tmp_path / "c")]), "RUN", "not a run directory")
    one_line(capsys, main(["export", "openfoam", run, str(runs / "paper_case")]), "DIR", "not empty", "--overwrite")
    one_line(capsys, main(["export", "openfoam", run, run]), "DIR", "holds the results")
    one_line(capsys, main(["export", "openfoam", run, str(runs / "paper" / "of")]), "DIR", "holds the results")
    one_line(capsys, main(["export", "openfoam", run, str(tmp_path / "c"), "--cells", "10"]), "--cells")
    one_line(capsys, main(["export", "openfoam", run, str(tmp_path / "c"), "--end", "-1"]), "--end")
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    one_line(capsys, main(["export", "openfoam", run, str(other), "--overwrite"]), "DIR", "not a case railslosh")
    assert (other / "notes.txt").is_file() and not (tmp_path / "c").exists()
    bare = tmp_path / "bare"
    shutil.copytree(runs / "baffles", bare)
    import xarray as xr

    ds = xr.load_dataset(bare / "timeseries.nc", engine="h5netcdf").drop_vars(["g_eff", "omega", "alpha"])
    ds.to_netcdf(bare / "timeseries.nc", engine="h5netcdf")
    one_line(capsys, main(["export", "openfoam", str(bare), str(tmp_path / "c")]), "RUN",
             "--set output.motion_table=true")


def test_overwrite_replaces_an_exported_case(runs, tmp_path):
    out = tmp_path / "case"
    assert main(["export", "openfoam", str(runs / "paper"), str(out), "--cells", "2000", "--end", "0.1",
                 "--quiet"]) == 0
    (out / "log.interFoam").write_text("old")
    assert main(["export", "openfoam", str(runs / "paper"), str(out), "--cells", "3000", "--overwrite",
                 "--quiet"]) == 0
    assert not (out / "log.interFoam").exists()
    meta = json.loads((out / "railslosh_case.json").read_text())
    assert meta["end_time_s"] == pytest.approx(0.2) and np.prod(meta["background_cells"]) > 2000
    ctl = parse_foam((out / "system/controlDict").read_text())
    assert float(ctl["endTime"][0]) == pytest.approx(0.2)


# ----------------------------------------------------------------------------- forces read back


def _fake_case(path: Path, t: np.ndarray, force: np.ndarray, moment: np.ndarray) -> None:
    """A case folder with v1912 ``forces`` output (the layout interFoam v1912 writes)."""
    d = path / "postProcessing" / "forces" / "0"
    d.mkdir(parents=True)
    for name, what, v in (("force.dat", "Force", force), ("moment.dat", "Moment", moment)):
        lines = [f"# {what}", "# CofR                : (0.00000000e+00 0.00000000e+00 0.00000000e+00)", "#",
                 "# Time          \t(total_x total_y total_z)\t(pressure_x pressure_y pressure_z)\t"
                 "(viscous_x viscous_y viscous_z)"]
        for ti, vi in zip(t, v, strict=True):
            p = " ".join(f"{x:.8e}" for x in vi)
            lines.append(f"{ti:<16.8g}\t({p})\t({p})\t(0.00000000e+00 0.00000000e+00 0.00000000e+00)")
        (d / name).write_text("\n".join(lines) + "\n")
    (path / "railslosh_case.json").write_text(json.dumps({"sample_interval_s": 0.01, "end_time_s": 0.04,
                                                          "fill": 0.5, "liquid_mass_kg": 1000.0}))
    (path / "log.interFoam").write_text("ExecutionTime = 1.5 s  ClockTime = 2 s\n\nEnd\n")


def test_compare_reads_a_v1912_force_dat_in_tank_axes(runs, tmp_path, capsys):
    t = np.array([0.004, 0.01, 0.015, 0.02, 0.03, 0.04])
    fx = np.array([100.0, 100.0, 100.0, 300.0, -50.0, -50.0])  # case axes: x forward, y left, z up
    force = np.column_stack([fx, np.full(6, 5.0), np.full(6, -3000.0)])
    moment = np.column_stack([np.zeros(6), np.full(6, 40.0), np.full(6, 7.0)])
    case = tmp_path / "foam"
    _fake_case(case, t, force, moment)
    summary, ds = _read_run(case)
    np.testing.assert_allclose(ds["time"].values, [0.0, 0.01, 0.02, 0.03, 0.04])
    np.testing.assert_allclose(ds["F_fx"].values, [100.0, 100.0, 200.0, -50.0, -50.0])  # 0.01 s means
    np.testing.assert_allclose(ds["F_fy"].values, -5.0)  # y left -> y right
    np.testing.assert_allclose(ds["F_fz"].values, 3000.0)  # the weight points down: +z in tank axes
    np.testing.assert_allclose(ds["M_fy"].values, -40.0)
    np.testing.assert_allclose(ds["M_fz"].values, -7.0)
    assert summary["max_abs_slosh_force_x_N"] == 200.0 and summary["complete"] is True
    assert summary["slosh_model"] == "interFoam" and summary["wall_time_s"] == 2.0
    out = tmp_path / "cmp"
    assert main(["compare", str(runs / "paper"), str(case), "--out", str(out), "--quiet"]) == 0
    rows = {r[0]: r for r in csv.reader((out / "compare.csv").open())}
    assert float(rows["peak slosh force F_x [N]"][2]) == 200.0
    assert rows["slosh model"][1:3] == ["rigid", "interFoam"]
    assert (out / "compare.png").is_file()
    empty = tmp_path / "empty"
    (empty / "postProcessing/forces/0").mkdir(parents=True)
    (empty / "postProcessing/forces/0/force.dat").write_text("# Force\n")
    one_line(capsys, main(["compare", str(runs / "paper"), str(empty), "--out", str(out)]), "RUN", "no rows")


def test_window_means_of_a_step_signal():
    t = np.array([0.005, 0.01, 0.02, 0.025])
    tw, m = window_means(t, np.array([1.0, 3.0, 5.0, 7.0]), 0.01)
    np.testing.assert_allclose(tw, [0.01, 0.02])
    np.testing.assert_allclose(m, [2.0, 5.0])
