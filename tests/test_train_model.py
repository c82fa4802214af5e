"""The train of full wagons (railslosh/train_model.py, issue #12): symmetry, momentum, brake
propagation, the coupler force at buffer height against a hand moment balance, the scenario's
bad input, and a `railslosh run` of a train."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import one_line

from railslosh.build import build
from railslosh.cli import main
from railslosh.scenario import scenario_from_dict

FAST = {"rtol": 1e-4, "atol": 1e-6}


def _train(vehicles, run=None, **train):
    # the paper's wagon and torque brake (wagon.preset 'paper'), for which these checks were written
    data = {"wagon": {"preset": "paper"}, "run": {"initial_speed": 5.0, "end_time": 2.0, **FAST, **(run or {})},
            "slosh": {"model": "rigid"}, "brake": {"ramp_time": 0.2}, "train": {"vehicles": vehicles, **train}}
    return build(scenario_from_dict(data))[1]


def _brake_force(model, i: int) -> float:
    """Final longitudinal brake force of vehicle i, N (its holding force)."""
    from railslosh.wagon.brake import holding_force

    w = model.wagons[i].w
    return holding_force(w.brake_params, w.p.r_w)


def test_identical_wagons_braked_at_once_carry_no_coupler_force():
    m = _train([{"kind": "tank_wagon", "count": 3}], brake_propagation_speed=math.inf)  # all at once
    peak = 0.0
    for _ in range(50):
        m.advance(0.02)
        peak = max(peak, float(np.max(np.abs(m.sample()["coupler_force"]))))
    assert m.sample()["vehicle_v"][0] < 5.0 - 0.3  # it braked
    assert peak <= 1e-6 * _brake_force(m, 0)


def _momentum(m) -> float:
    """Longitudinal momentum of the train, kg m/s: (M q')_x of each wagon (every body's x
    velocity is x' + ... with dx/dx = 1) plus m v of each rigid vehicle."""
    from railslosh.wagon import layout as L

    p, y = 0.0, m.y
    for o, w, u in zip(m.off, m.wagons, m.units, strict=True):
        p += u.mass * y[o + 1] if w is None else float(w.w.M[L.X] @ y[o + L.N_DOF:o + 2 * L.N_DOF])
    return p


def _external_force(m, t: float, y: np.ndarray) -> float:
    """Sum of the forces from outside the train on x, N: creep (rails), brake of the rigid
    vehicles (via rhs: m a - coupler force), gravity; the couplers' forces cancel."""
    from railslosh.wagon import layout as L

    n = L.N_DOF
    total = 0.0
    ydot = m.rhs(t, y)
    for o, w, u in zip(m.off, m.wagons, m.units, strict=True):
        if w is None:
            total += u.mass * ydot[o + 1]
        else:
            total += float(w.w.M[L.X] @ ydot[o + n:o + 2 * n])
    return total


def test_coupler_forces_are_internal_and_momentum_follows_the_external_impulse():
    """Instantaneously the couplers add nothing to the train's momentum rate (the sum of
    M q'' over the train equals the sum of the creep, brake and gravity forces to 1e-9 of the
    brake force); over 0.6 s the momentum change equals the impulse of those forces
    (Simpson's rule on 1 ms samples) to 1e-6 of the initial momentum."""
    from railslosh.wagon import layout as L

    m = _train([{"kind": "tank_wagon", "count": 2}, {"kind": "vehicle", "mass": 60000.0, "length": 15.0}],
               run={"rtol": 1e-7, "atol": 1e-9}, brake_propagation_speed=100.0)
    p0 = _momentum(m)
    dt, steps = 1e-3, 600
    forces = []
    for k in range(steps + 1):
        if k:
            m.advance(dt)
        t, y = m.t, m.y
        ext = 0.0
        for o, w, u in zip(m.off, m.wagons, m.units, strict=True):
            yi = y[o:o + 2 * L.N_DOF] if w is not None else None
            if w is None:
                ext += m._rigid_forces(t, m.units.index(u), float(y[o + 1]))[0]
            else:
                q, v = yi[:L.N_DOF], yi[L.N_DOF:]
                P = w.w.wheel_loads(q)
                F = w.w.creep(v, P)[0]
                ext += float(F.sum()) + float(w.w.Qg[L.X])
        forces.append(ext)
        if k in (100, 450):  # the instantaneous balance
            assert abs(_external_force(m, t, y) - ext) <= 1e-9 * _brake_force(m, 0)
    f = np.array(forces)
    impulse = dt / 3.0 * (f[0] + f[-1] + 4.0 * f[1:-1:2].sum() + 2.0 * f[2:-1:2].sum())
    assert np.min(m.sample()["coupler_force"]) < -1e3  # the couplers did work
    assert abs(_momentum(m) - p0 - impulse) <= 1e-6 * abs(p0)


def test_brake_propagation_compresses_the_train_from_the_rear():
    """The front brakes first, so the rear runs into it: every coupling is in compression
    while the brake signal travels and builds up, the rear wagon brakes last."""
    m = _train([{"kind": "tank_wagon", "count": 3}], brake_propagation_speed=50.0)
    t_app = [u.brake.application_time for u in m.units]
    assert t_app == pytest.approx([8.25 / 50.0, 24.75 / 50.0, 41.25 / 50.0])
    forces = []
    for _ in range(60):
        m.advance(0.02)
        forces.append(m.sample()["coupler_force"])
    F = np.array(forces)
    assert np.all(F[:7] == 0.0)  # nothing before the front brakes (0.165 s)
    assert np.all(F[9:50] < 0)  # 0.2 .. 1.0 s: all compressed while the signal travels and builds up
    assert -F.min() > 1e4 and -F.min() > 10 * max(F.max(), 0.0)
    assert np.argmin(F[:, 1]) > np.argmin(F[:, 0])  # the rear coupling's peak comes later


def test_coupler_force_at_buffer_height_moves_wheel_loads_as_statics_says():
    """A braked rigid vehicle in front pushes an unbraked wagon (overdamped coupling, so the
    deceleration is quasi-steady after 2 s). Moments about the rail under the wagon's centre
    (x forward, z up): sum_w x_w P_w = h_b G - a (sum_k m_k h_k + 4 J_wy / r_w), G the coupler
    force on the wagon at buffer height h_b, a its acceleration, h_k the bodies' heights
    (car body, frozen liquid, bogies, wheelsets), the last term the wheelsets' spin."""
    vehicles = [{"kind": "vehicle", "mass": 84000.0, "length": 19.5, "brake_force": 1.5e5},
                {"kind": "tank_wagon", "braked": False}]
    m = _train(vehicles, coupling={"stiffness": 5e6, "damping": 1e6})
    for _ in range(100):
        m.advance(0.02)
    s = m.sample()
    w = m.wagons[1]
    p = w.unit.wagon
    G, a = float(s["coupler_force"][0]), float(s["vehicle_a"][1])
    assert G < -5e4 and a < -0.5
    fr = w.slosh.wagon_frozen
    heights = [(p.M_c, p.carbody_cg_height), (fr.mass, p.tank_axis_height - fr.centroid[2]),
               (2 * p.M_b, p.bogie_cg_height), (4 * p.M_w, p.r_w)]
    expected = p.buffer_height * G - a * (sum(mk * hk for mk, hk in heights) + 4 * p.J_wy / p.r_w)
    xw = np.repeat([p.l_c + p.l_b, p.l_c - p.l_b, -p.l_c + p.l_b, -p.l_c - p.l_b], 2)
    P, P0 = s["vehicle_wheel_load"][1], w.w.wheel_loads(w.q_eq)
    assert float(xw @ P0) == pytest.approx(0.0, abs=1e-6 * P0.sum())
    assert float(xw @ P) == pytest.approx(expected, rel=2e-3)  # measured: 3.4e-4
    assert abs(expected) > 1e4  # the moment is not negligible
    assert np.isnan(s["vehicle_wheel_load"][0]).all()  # the rigid vehicle has no wheels


def test_checkpoint_is_plain_data_and_restart_continues():
    from railslosh.io.checkpoint import _decode, _encode

    m = _train([{"kind": "tank_wagon", "count": 2}], brake_propagation_speed=250.0)
    for _ in range(10):
        m.advance(0.02)
    arrays: dict = {}
    c = _decode(json.loads(json.dumps(_encode(m.checkpoint(), arrays))), arrays)  # data only, as on disk
    for _ in range(10):
        m.advance(0.02)
    ref = m.sample()
    m2 = _train([{"kind": "tank_wagon", "count": 2}], brake_propagation_speed=250.0)
    m2.restore(c)
    for _ in range(10):
        m2.advance(0.02)
    assert m2.t == pytest.approx(m.t)
    np.testing.assert_allclose(m2.sample()["vehicle_v"], ref["vehicle_v"], rtol=0, atol=1e-6)


BAD = [
    ("train.vehicles=[]", "train.vehicles = []", "at least 1"),
    ('train.vehicles=[{kind = "vehicle", mass = -1.0, length = 3.0}]', "train.vehicles[0].mass = -1.0",
     "greater than 0"),
    ("train.coupling.stiffness=-5e6", "train.coupling.stiffness = -5000000.0", "greater than 0"),
    ('train.vehicles=[{kind = "tank_wagon"}, {kind = "tank_wagon", fill = 1.2}]', "train.vehicles[1].fill = 1.2",
     "less than 1"),
    ('train.vehicles=[{kind = "locomotive"}]', "train.vehicles[0].kind = 'locomotive'", "'tank_wagon' or 'vehicle'"),
    ('train.vehicles=[{kind = "vehicle", length = 3.0}]', "train.vehicles[0]", "needs mass"),
    ('train.vehicles=[{kind = "tank_wagon", mass = 3.0}]', "train.vehicles[0]", "does not apply"),
    ('train.vehicles=[{kind = "tank_wagon"}]', "run.integrator = 'rk4'", "implicit"),
]


@pytest.mark.parametrize("setting, named, words", BAD)
def test_bad_train_input_exits_2_with_one_line(tmp_path, capsys, setting, named, words):
    extra = ["--set", "run.integrator=rk4"] if "rk4" in named else []
    if not setting.startswith("train."):  # a single-wagon setting inside a train
        extra += ["--set", 'train.vehicles=[{kind = "tank_wagon", count = 2}]']
    base = tmp_path / "base.toml"
    base.write_text("[run]\nend_time = 0.1\n")
    rc = main(["run", str(base), "--set", setting, *extra, "--out", str(tmp_path / "never"), "--quiet"])
    one_line(capsys, rc, named, words)
    assert not (tmp_path / "never").exists()


def test_run_a_train_writes_its_outputs(tmp_path):
    sc = tmp_path / "train.toml"
    sc.write_text("[run]\nend_time = 0.2\nrtol = 1e-4\natol = 1e-6\n[output]\nfigures = true\n"
                  "[train]\nbrake_propagation_speed = 250.0\nvehicles = [{kind = \"vehicle\", mass = 84000.0, "
                  "length = 19.5}, {kind = \"tank_wagon\", count = 2, slosh_model = \"mechanical\"}]\n")
    out = tmp_path / "run"
    assert main(["run", str(sc), "--out", str(out), "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["vehicles"] == 3 and s["complete"]
    assert s["max_coupler_compression_N"] >= 0 and s["max_coupler_tension_N"] >= 0
    assert s["max_coupler_compression_coupling"] in (1, 2) and s["max_wheel_unloading_vehicle"] in (2, 3)
    import xarray as xr

    with xr.open_dataset(out / "timeseries.nc", engine="h5netcdf") as ds:
        assert ds["coupler_force"].dims == ("time", "coupling") and ds["coupler_force"].attrs["units"] == "N"
        assert ds["vehicle_wheel_load"].dims == ("time", "vehicle", "wheel")
        assert list(ds["vehicle"].values) == [1, 2, 3]
        assert ds["vehicle_v"].shape == (21, 3)
    assert (out / "figures" / "train.png").stat().st_size > 0  # heat map, peaks per coupling, unloading
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert "coupler_force_1 [N]" in header and "vehicle_wheel_load_3_8 [N]" in header


@pytest.mark.parametrize("coupling", [{"kind": "linear", "slack": 0.005}, {"kind": "screw"},
                                      {"kind": "knuckle", "slack": 0.01}])
def test_sparse_jacobian_matches_finite_differences(coupling):
    """Wagon blocks, coupling blocks at buffer height and the couplings' internal states
    against central differences of rhs, mid-run (couplings loaded)."""
    m = _train([{"kind": "tank_wagon", "count": 2}, {"kind": "vehicle", "mass": 50000.0, "length": 15.0}],
               coupling=coupling, brake_propagation_speed=30.0)
    for _ in range(40):
        m.advance(0.02)
    t, y = m.t, m.y.copy()
    assert np.min(m.sample()["coupler_force"]) < -5e3
    J = m.jac(t, y).toarray()
    for k in range(m.size):
        h = 1e-7 * max(1e-3, abs(y[k])) if k >= m.iz else 1e-8
        yp, ym = y.copy(), y.copy()
        yp[k] += h
        ym[k] -= h
        col = (m.rhs(t, yp) - m.rhs(t, ym)) / (2 * h)
        assert np.max(np.abs(col - J[:, k])) <= 1e-6 * max(1.0, np.max(np.abs(col))), k


def test_cli_restart_of_a_train_continues_bit_for_bit(tmp_path):
    """`railslosh run --restart` of a train (ros23: the solver's state is data) gives the
    straight run's series exactly."""
    import xarray as xr

    sc = tmp_path / "train.toml"
    sc.write_text("[run]\nend_time = 0.2\nrtol = 1e-4\natol = 1e-6\n[output]\nfigures = false\n"
                  "checkpoint_interval = 0.1\n[slosh]\nmodel = \"mechanical\"\n[train]\n"
                  "brake_propagation_speed = 250.0\nvehicles = [{kind = \"tank_wagon\", count = 2}]\n")
    assert main(["run", str(sc), "--out", str(tmp_path / "a"), "--quiet"]) == 0
    assert main(["run", str(sc), "--set", "run.end_time=0.1", "--out", str(tmp_path / "b"), "--quiet"]) == 0
    assert main(["run", str(sc), "--restart", str(tmp_path / "b"), "--out", str(tmp_path / "c"), "--quiet"]) == 0
    with (xr.open_dataset(tmp_path / "a" / "timeseries.nc", engine="h5netcdf") as a,
          xr.open_dataset(tmp_path / "c" / "timeseries.nc", engine="h5netcdf") as c):
        for name in ("vehicle_v", "coupler_force", "vehicle_wheel_load", "vehicle_slosh_force"):
            np.testing.assert_array_equal(a[name].values, c[name].values)


@pytest.mark.parametrize("coupling", [{"kind": "linear"}, {"kind": "screw"}])
def test_block_solve_matches_a_dense_solve(coupling):
    """The block-tridiagonal elimination of I - h d J (train.blocksolve) against
    numpy.linalg.solve of the assembled dense matrix, mid-run, with a rigid vehicle in the
    train and coupling states (screw: two per coupling)."""
    m = _train([{"kind": "tank_wagon"}, {"kind": "vehicle", "mass": 50000.0, "length": 15.0},
                {"kind": "tank_wagon", "count": 2}], coupling=coupling, brake_propagation_speed=30.0)
    for _ in range(20):
        m.advance(0.02)
    t, y = m.t, m.y.copy()
    pattern, values = m.jac_blocks(t, y)
    scale = -1e-3
    A = np.eye(m.size) + scale * m.jac(t, y).toarray()
    fac = pattern.factor(values, scale)
    rng = np.random.default_rng(1)
    for _ in range(3):
        r = rng.standard_normal(m.size) * np.abs(m.rhs(t, y)).clip(1e-3)
        x = pattern.solve(fac, r)
        ref = np.linalg.solve(A, r)
        assert np.max(np.abs(x - ref)) <= 1e-10 * np.max(np.abs(ref))


def test_block_pattern_rejects_entries_beyond_the_neighbours():
    from railslosh.train.blocksolve import BlockPattern

    blocks = [np.array([0, 1]), np.array([2]), np.array([3, 4])]
    with pytest.raises(ValueError, match="tridiagonal"):
        BlockPattern(blocks, np.array([0]), np.array([4]))


def test_batched_mechanical_exchange_matches_the_per_wagon_path():
    """The batched liquid exchange (train_exchange) against the per-wagon path of
    ``_Wagon.exchange`` (slosh.mechanical, coupling): the same state and loads to round-off."""
    data = {"run": {"initial_speed": 10.0, "end_time": 1.0, **FAST}, "slosh": {"model": "mechanical"},
            "train": {"vehicles": [{"kind": "tank_wagon", "count": 2}], "brake_propagation_speed": 30.0}}
    sc = scenario_from_dict(data)
    fast, ref = build(sc)[1], build(sc)[1]
    assert fast._batch is not None
    ref._batch = None
    ref._states = ref._tank_states(0.0, ref.y0)
    for _ in range(40):
        fast.advance(0.01)
        ref.advance(0.01)
    assert np.max(np.abs(fast.y - ref.y) / (np.abs(ref.y) + 1e-3)) < 1e-8
    a, b = fast.sample(), ref.sample()
    for name in ("vehicle_slosh_force", "vehicle_slosh_moment", "coupler_force", "vehicle_wheel_load"):
        np.testing.assert_allclose(a[name], b[name], rtol=1e-7, atol=1e-6 * np.max(np.abs(b[name])))
    la, lb = fast.wagons[1].loads, ref.wagons[1].loads
    assert la.extra.keys() == lb.extra.keys()
    np.testing.assert_allclose(la.centroid, lb.centroid, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(fast.wagons[1].slosh.d, ref.wagons[1].slosh.d, rtol=1e-7, atol=1e-12)


def test_mechanical_added_mass_is_the_sloshing_masses():
    """The mechanical analogue's instantaneous response: its sloshing masses along x do not
    follow the tank at once, a negative added mass -sum m_n on the wagon's x (exact: d_n''
    holds e . g_eff with unit weight), and nothing on the lateral force of straight modes."""
    m = build(scenario_from_dict({"slosh": {"model": "mechanical"},
                                  "train": {"vehicles": [{"kind": "tank_wagon", "count": 2}]}}))[1]
    w = m.wagons[0]
    from railslosh.wagon import layout as L

    sloshing = float(sum(mass for mass, a in zip(w.slosh.m, w.slosh.axis, strict=True) if a == 0))
    assert sloshing > 0.1 * w.slosh.mass
    assert w.A[L.X, L.X] == pytest.approx(-sloshing, rel=1e-6)
    assert w.A[L.ZC, L.ZC] == pytest.approx(0.0, abs=1e-6 * sloshing)


def test_lightly_damped_couplers_stay_stable_with_the_mechanical_liquid():
    """3 wagons, 50 kN s/m couplings, emergency brake from 100 km/h: the explicit exchange of
    the sloshing masses' instantaneous part diverged within 8 s (coupler force to 3.5 MN);
    with it in the wagons' mass matrices the peak stays that of the well-damped train's order."""
    from railslosh.simulation import simulate

    sc = scenario_from_dict({"run": {"initial_speed": 27.78, "end_time": 9.0, **FAST}, "brake": {"kind": "pneumatic"},
                             "slosh": {"model": "mechanical"}, "output": {"figures": False},
                             "train": {"brake_propagation_speed": 250.0,
                                       "vehicles": [{"kind": "tank_wagon", "count": 3}],
                                       "coupling": {"kind": "linear", "stiffness": 5e6, "damping": 5e4}}})
    s = simulate(sc).summary
    assert s["complete"], s.get("error")
    assert s["max_coupler_compression_N"] < 2e4
