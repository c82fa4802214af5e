"""`railslosh modes` and the geometry's bad-input cases through the CLI (exit 2, one line)."""

import json

import pytest

from railslosh.cli import main

EXAMPLE = "examples/paper.toml"


def test_modes_json(capsys):
    assert main(["modes", EXAMPLE, "--json", "--set", "slosh.modes=2"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["fill"] == 0.5 and out["liquid_mass_kg"] > 3.2e4
    lon, tra = out["longitudinal"], out["transverse"]
    assert len(lon) >= 1 and len(tra) >= 1
    assert {"frequency_hz", "modal_mass_kg", "height_m"} <= set(lon[0])
    # cfd-notes: first longitudinal mode of the default tank at 50 % is about 0.12 Hz
    assert 0.11 < lon[0]["frequency_hz"] < 0.135
    # validation-data table: lambda = omega^2 R / g = 1.3557 at h/D = 0.5 (long cylinder)
    lam = (2 * 3.141592653589793 * tra[0]["frequency_hz"]) ** 2 * 1.285 / 9.81
    assert abs(lam / 1.3557 - 1) < 0.01


def test_modes_table(capsys):
    assert main(["modes", EXAMPLE, "--set", "slosh.modes=1"]) == 0
    assert "Hz" in capsys.readouterr().out


GEOMETRY_BAD = [
    ('tank.baffles=[{x = 7.0, opening = "none"}]', "tank.baffles"),
    ('tank.baffles=[{x = 0.0, opening = "circle", size = 2.0}]', "tank.baffles"),
    ('tank.heads="ellipsoidal"', None),  # valid: no error
    ("tank.head_depth=2.0", "tank.head"),
]


@pytest.mark.parametrize("setting,key", GEOMETRY_BAD)
def test_geometry_bad_input(tmp_path, capsys, setting, key):
    out = tmp_path / "never"
    extra = ["--set", setting]
    if setting.startswith("tank.head_depth"):
        extra += ["--set", 'tank.heads="ellipsoidal"']
    rc = main(["run", EXAMPLE, "--out", str(out), "--set", "run.end_time=0.1", "--quiet", *extra])
    err = capsys.readouterr().err.strip()
    if key is None:
        assert rc == 0
        return
    assert rc == 2 and len(err.splitlines()) == 1 and key in err
    assert not out.exists()
