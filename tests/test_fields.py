"""ParaView output: fields read back with the vtk package (cell and point data, z up, gas
velocity masked, clean .pvd times), the tank surface (closed, outward, exact areas), the
field writer asking the slosh model for its fields, and the off-screen free-surface render."""

import importlib.util
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from railslosh.build import fields_every as field_writer_every
from railslosh.cli import main
from railslosh.io.fields import LIQUID_MIN, write_fields
from railslosh.io.tank_surface import tank_surface
from railslosh.scenario import BaffleConfig, TankConfig, load_scenario
from railslosh.tank import build_tank

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

R = 1.285


def _read(path: Path):
    r = vtk.vtkXMLImageDataReader() if path.suffix == ".vti" else vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


def _array(data, name: str, dims) -> np.ndarray:
    """A vtk array as (x, y, z[, 3]) numpy (VTK order: x fastest)."""
    a = vtk_to_numpy(data.GetArray(name))
    shape = tuple(dims[::-1]) + ((3,) if a.ndim == 2 else ())
    a = a.reshape(shape)
    return np.moveaxis(a, [0, 1, 2], [2, 1, 0])


def test_fields_file_frame_is_z_up(tmp_path):
    """Synthetic fields with known positions: the file is the tank frame turned 180 deg about x."""
    n, lo, h = (4, 3, 5), np.array([-1.0, -0.75, -1.25]), np.array([0.5, 0.5, 0.5])
    zc = lo[2] + (np.arange(n[2]) + 0.5) * h[2]  # tank frame, z down
    yc = lo[1] + (np.arange(n[1]) + 0.5) * h[1]
    Z = np.broadcast_to(zc, n).copy()
    Y = np.broadcast_to(yc[None, :, None], n).copy()
    frac = np.where(Z > 0, 1.0, np.where(Z > -0.5, 0.5 * LIQUID_MIN, 0.0))  # liquid below z = 0, a trace above
    vel = np.stack([np.full(n, 1.0), np.full(n, 2.0), np.full(n, 3.0)])
    write_fields(tmp_path / "f.vti", {"fraction": frac, "open": np.ones(n), "depth": Z, "side": Y,
                                      "velocity": vel, "origin": lo, "spacing": h})
    im = _read(tmp_path / "f.vti")
    assert im.GetDimensions() == (5, 4, 6) and im.GetBounds() == pytest.approx((-1, 1, -0.75, 0.75, -1.25, 1.25))
    cd, pd = im.GetCellData(), im.GetPointData()
    assert {pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())} == {"fraction", "open", "depth", "side",
                                                                          "velocity"}
    o, dims = np.array(im.GetOrigin()), (4, 3, 5)
    z_file = o[2] + (np.arange(5) + 0.5) * h[2]
    y_file = o[1] + (np.arange(3) + 0.5) * h[1]
    np.testing.assert_allclose(_array(cd, "depth", dims)[0, 0], -z_file, rtol=0, atol=1e-6)  # depth = -z_up
    np.testing.assert_allclose(_array(cd, "side", dims)[0, :, 0], -y_file, rtol=0, atol=1e-6)
    f_cells = _array(cd, "fraction", dims)
    assert np.all(f_cells[:, :, z_file < 0] == 1.0) and np.all(f_cells[:, :, z_file > 0.5] == 0.0)
    v = _array(cd, "velocity", dims)
    liquid = f_cells >= LIQUID_MIN
    np.testing.assert_allclose(v[liquid], np.broadcast_to([1.0, -2.0, -3.0], v[liquid].shape), atol=1e-6)
    assert np.all(v[~liquid] == 0.0)  # the trace of liquid above counts as gas
    # point data on the corners: full at the bottom, empty at the top, liquid velocity only
    fp = _array(pd, "fraction", (5, 4, 6))
    assert np.all(fp[:, :, 0] == 1.0) and np.all(fp[:, :, -1] == 0.0)
    vp = _array(pd, "velocity", (5, 4, 6))
    np.testing.assert_allclose(vp[:, :, 0], np.broadcast_to([1.0, -2.0, -3.0], vp[:, :, 0].shape), atol=1e-6)
    assert np.all(_array(pd, "open", (5, 4, 6))[1:-1, 1:-1, 1:-1] == 1.0)


def _volume_area(p, t, mask):
    a, b, c = (p[t[mask, k]] for k in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6, area


@pytest.mark.parametrize("kw", [{}, {"heads": "torispherical"}, {"heads": "ellipsoidal", "head_depth": 0.4},
                                {"shape": "box", "length": 4.0, "width": 2.0, "height": 1.5}])
def test_tank_surface_encloses_the_tank_volume(kw):
    """Divergence theorem: the outward-oriented closed shell encloses the tank's volume (to the
    polygon's 0.07 % at 96 points around and the head profiles' chords)."""
    tank = build_tank(TankConfig(**kw))
    p, t, part = tank_surface(tank)
    vol, _ = _volume_area(p, t, part == 0)
    assert vol == pytest.approx(tank.volume, rel=1.5e-3)
    # no triangle of zero area: there were 384 where two torispherical head pieces meet (a ring
    # twice) and 192 at an ellipsoidal apex (a ring of radius 1.5e-8 m)
    a, b, c = (p[t[:, k]] for k in range(3))
    assert np.linalg.norm(np.cross(b - a, c - a), axis=1).min() > 1e-9


def test_baffle_plates_have_their_openings():
    h = 0.5
    tank = build_tank(TankConfig(baffles=[BaffleConfig(x=0.0, opening="circle", size=0.6),
                                          BaffleConfig(x=3.0, opening="segment", size=h),
                                          BaffleConfig(x=-3.0, opening="none")]))
    p, t, part = tank_surface(tank)
    segment = R * R * math.acos((R - h) / R) - (R - h) * math.sqrt(2 * R * h - h * h)
    for i, area in ((1, math.pi * (R * R - 0.36)), (2, math.pi * R * R - segment), (3, math.pi * R * R)):
        assert _volume_area(p, t, part == i)[1] == pytest.approx(area, rel=1e-3)
        assert np.allclose(p[np.unique(t[part == i])][:, 0], [0.0, 3.0, -3.0][i - 1])  # at the mid-plane
    box = build_tank(TankConfig(shape="box", length=4.0, width=2.0, height=1.5,
                                baffles=[BaffleConfig(x=0.0, opening="circle", size=0.5)]))
    p, t, part = tank_surface(box)
    assert _volume_area(p, t, part == 1)[1] == pytest.approx(3.0 - math.pi * 0.25, rel=1e-3)


def test_field_output_needs_a_model_with_fields():
    """The writer asks the slosh model class for ``fields``; no model names in io/fields.py."""
    assert field_writer_every(load_scenario("examples/paper.toml", ["output.fields_interval=0.1"])) == 10
    from railslosh.errors import ScenarioError

    with pytest.raises(ScenarioError, match="slosh.model = cfd"):
        field_writer_every(load_scenario("examples/paper.toml",
                                         ["output.fields_interval=0.1", "slosh.model=mechanical"]))
    src = (Path(__file__).parents[1] / "railslosh" / "io" / "fields.py").read_text()
    assert "'cfd'" not in src and '"cfd"' not in src


def test_cfd_run_fields_for_paraview(tmp_path):
    """A short CFD run: point data, z up (liquid below, hydrostatic pressure rising downward),
    tank.vtp once, .pvd times i * dt; then the docs' off-screen free-surface render."""
    out = tmp_path / "f"
    rc = main(["run", "examples/paper.toml", "--out", str(out), "--quiet", "--set", "run.mode=prescribed",
               "--set", "motion.deceleration=0", "--set", "run.end_time=0.3", "--set", "slosh.cells=3000",
               "--set", "output.fields_interval=0.1", "--set", "output.figures=false"])
    assert rc == 0
    rows = [(d.get("timestep"), d.get("file")) for d in ET.parse(out / "fields" / "liquid.pvd").iter("DataSet")]
    assert rows == [("0.0", "liquid_00000.vti"), ("0.1", "liquid_00001.vti"), ("0.2", "liquid_00002.vti"),
                    ("0.3", "liquid_00003.vti")]
    im = _read(out / "fields" / "liquid_00003.vti")
    dims = im.GetDimensions()
    f = _array(im.GetPointData(), "fraction", dims)
    p = _array(im.GetPointData(), "pressure", dims)
    i, j = dims[0] // 2, dims[1] // 2
    assert f[i, j, 1] == pytest.approx(1.0) and f[i, j, -2] == pytest.approx(0.0)  # liquid at the bottom (z up)
    g = np.diff(p[i, j, 2:5]) / im.GetSpacing()[2]  # dp/dz inside the liquid = -rho g
    np.testing.assert_allclose(g, -1000 * 9.81, rtol=1e-3)
    tank = _read(out / "fields" / "tank.vtp")
    assert tank.GetNumberOfCells() > 0 and tank.GetBounds()[4:] == pytest.approx((-R, R))
    script = Path(__file__).parents[1] / "docs" / "scripts" / "render_free_surface.py"
    spec = importlib.util.spec_from_file_location("render_free_surface", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    png = tmp_path / "fs.png"
    assert mod.render(out / "fields", 0.3, png, size=(320, 160)) == pytest.approx(0.3)
    r = vtk.vtkPNGReader()
    r.SetFileName(str(png))
    r.Update()
    img = vtk_to_numpy(r.GetOutput().GetPointData().GetScalars())[:, :3].reshape(160, 320, 3)[:, :270].astype(int)
    coloured = (img.max(axis=2) - img.min(axis=2) > 80).mean()  # the surface (the grey tank is unsaturated)
    assert coloured > 0.02
