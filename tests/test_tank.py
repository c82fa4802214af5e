"""Tank geometry checked against independent closed forms and brute-force integration."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import roots_legendre

from railslosh.errors import ScenarioError
from railslosh.scenario import BaffleConfig, TankConfig
from railslosh.tank import build_tank

R, L = 1.285, 12.5
V_CYL = np.pi * R * R * L


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def segment_area(R, h):
    """Circular segment of depth h (textbook)."""
    return R * R * np.arccos((R - h) / R) - (R - h) * np.sqrt(2 * R * h - h * h)


def brute(profile, x0, x1, g, d, n=1500):
    """Raw moments of {g.r >= d} in the axisymmetric body r <= profile(x): Gauss in x and in
    y = rmax sin(theta), the z-extent integrated analytically (independent of the package)."""
    xg, wg = roots_legendre(n)
    x = 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * xg
    wx = 0.5 * (x1 - x0) * wg
    rho = profile(x)
    th = 0.5 * np.pi * xg
    wt = 0.5 * np.pi * wg
    y = rho[:, None] * np.sin(th)[None, :]
    wy = wx[:, None] * wt[None, :] * rho[:, None] * np.cos(th)[None, :]
    h = np.sqrt(np.maximum(rho[:, None] ** 2 - y * y, 0))
    X = np.broadcast_to(x[:, None], y.shape)
    zb = (d - g[0] * X - g[1] * y) / g[2]
    z0 = np.clip(zb, -h, h)
    z1 = h
    m0 = z1 - z0
    mz = (z1**2 - z0**2) / 2
    mzz = (z1**3 - z0**3) / 3
    V = (wy * m0).sum()
    m1 = np.array([(wy * X * m0).sum(), (wy * y * m0).sum(), (wy * mz).sum()])
    S = np.array(
        [
            [(wy * X * X * m0).sum(), (wy * X * y * m0).sum(), (wy * X * mz).sum()],
            [0, (wy * y * y * m0).sum(), (wy * y * mz).sum()],
            [0, 0, (wy * mzz).sum()],
        ]
    )
    S = np.triu(S) + np.triu(S, 1).T
    c = m1 / V
    Sc = S - V * np.outer(c, c)
    return V, c, np.trace(Sc) * np.eye(3) - Sc


@pytest.fixture(scope="module")
def cyl():
    return build_tank(TankConfig())


@pytest.fixture(scope="module")
def box():
    return build_tank(TankConfig(shape="box", length=6.0, width=2.0, height=1.5))


# --------------------------------------------------------------------------- cylinder


def test_cylinder_volume_bounds(cyl):
    assert cyl.volume == pytest.approx(V_CYL, rel=1e-14)
    lo, hi = cyl.bounds()
    np.testing.assert_allclose(lo, [-L / 2, -R, -R])
    np.testing.assert_allclose(hi, [L / 2, R, R])
    assert cyl.contains(
        np.array([[0, 0, 0], [6.2, 0, 1.28], [6.3, 0, 0], [0, 0.91, 0.91]])
    ).tolist() == [True, True, False, False]


def test_half_fill_centroid(cyl):
    r = cyl.liquid_at_rest(0.5)
    assert r.volume == pytest.approx(V_CYL / 2, rel=1e-13)
    np.testing.assert_allclose(r.centroid, [0, 0, 4 * R / (3 * np.pi)], atol=1e-13)
    assert cyl.height_for_fill(0.5) == pytest.approx(R, rel=1e-12)


@pytest.mark.parametrize("h", [1e-3, 0.3, 1.0, 1.285, 2.0, 2.569])
def test_segment_fill_height(cyl, h):
    fill = segment_area(R, h) * L / V_CYL
    assert cyl.fill_for_height(h) == pytest.approx(fill, rel=1e-11)
    assert cyl.height_for_fill(fill) == pytest.approx(h, rel=1e-9)
    # centroid of a segment, half-angle a: distance 4 R sin^3 a / (3 (2a - sin 2a))
    a = np.arccos((R - h) / R)
    zc = 4 * R * np.sin(a) ** 3 / (3 * (2 * a - np.sin(2 * a)))
    r = cyl.region_below([0, 0, 1], R - h)
    assert r.centroid[2] == pytest.approx(zc, rel=1e-9)


def test_second_moments_full_and_half(cyl):
    full = cyl.region_below([0, 0, 1], -2 * R)
    m = V_CYL
    np.testing.assert_allclose(
        np.diag(full.second_moment),
        [m * R * R / 2, m * (R * R / 4 + L * L / 12), m * (R * R / 4 + L * L / 12)],
        rtol=1e-13,
    )
    half = cyl.region_below([0, 0, 1], 0.0)
    c = 4 * R / (3 * np.pi)
    A = np.pi * R * R / 2
    Jxx = L * (np.pi * R**4 / 4 - A * c * c)  # half disc: polar moment pi R^4/4 about the centre
    Jyy = A * L * L * L / 12 + L * (np.pi * R**4 / 8 - A * c * c)  # int z^2 dA = pi R^4/8
    Jzz = A * L**3 / 12 + L * np.pi * R**4 / 8
    np.testing.assert_allclose(np.diag(half.second_moment), [Jxx, Jyy, Jzz], rtol=1e-12)
    assert np.abs(half.second_moment - np.diag(np.diag(half.second_moment))).max() < 1e-10


def test_ungula(cyl):
    """Plane through a head's diameter rising to the top at x = -L/2 + R/k: V = 2/3 R^2 (R/k)."""
    for k in (0.3, 1.0, 4.0):
        g = unit([-k, 0, 1])
        r = cyl.region_below(g, (k * L / 2) / np.hypot(k, 1))
        assert r.volume == pytest.approx(2 / 3 * R**3 / k, rel=1e-12)


@pytest.mark.parametrize(
    "g,fill",
    [([0.08, 0, 1], 0.3), ([0.3, 0.2, 1], 0.5), ([-0.9, 0.1, 0.4], 0.7), ([0.05, 0.6, 0.8], 0.02)],
)
def test_tilted_cylinder_against_brute_force(cyl, g, fill):
    g = unit(g)
    d = cyl.level_for_volume(g, fill * V_CYL)
    r = cyl.region_below(g, d)
    assert r.volume == pytest.approx(fill * V_CYL, rel=1e-12)  # volume conservation
    V, c, J = brute(lambda x: np.full_like(x, R), -L / 2, L / 2, g, d)
    assert r.volume == pytest.approx(V, rel=2e-6)
    np.testing.assert_allclose(r.centroid, c, atol=2e-6 * R)
    np.testing.assert_allclose(r.second_moment, J, atol=1e-5 * np.abs(J).max())


def test_symmetry(cyl):
    a = cyl.region_below(unit([0.1, 0, 1]), 0.3)
    b = cyl.region_below(unit([-0.1, 0, 1]), 0.3)
    assert a.volume == pytest.approx(b.volume, rel=1e-14)
    np.testing.assert_allclose(a.centroid * [-1, 1, 1], b.centroid, atol=1e-13)
    for reg in (a, b):
        assert abs(reg.centroid[1]) < 1e-14
        assert abs(reg.second_moment[0, 1]) < 1e-12 and abs(reg.second_moment[1, 2]) < 1e-12
    np.testing.assert_allclose(a.second_moment[0, 2], -b.second_moment[0, 2], rtol=1e-12)
    # lateral tilt: mirror in y
    c = cyl.region_below(unit([0, 0.3, 1]), 0.2)
    e = cyl.region_below(unit([0, -0.3, 1]), 0.2)
    np.testing.assert_allclose(c.centroid * [1, -1, 1], e.centroid, atol=1e-13)


def test_gravity_along_axis(cyl):
    r = cyl.region_below([1, 0, 0], 2.0)  # liquid at x >= 2
    assert r.volume == pytest.approx(np.pi * R * R * (L / 2 - 2), rel=1e-13)
    assert r.centroid[0] == pytest.approx((L / 2 + 2) / 2, rel=1e-13)


def test_empty_and_full(cyl):
    g = unit([0.2, 0.1, 1])
    assert cyl.level_for_volume(g, 0.0) == pytest.approx(cyl.support(g))
    assert cyl.region_below(g, cyl.support(g) + 1e-9).volume == 0.0
    assert cyl.region_below(g, -cyl.support(-g)).volume == pytest.approx(V_CYL, rel=1e-13)
    # support of a flat-headed cylinder: gx L/2 + |(gy, gz)| R
    assert cyl.support(g) == pytest.approx(g[0] * L / 2 + np.hypot(g[1], g[2]) * R, rel=1e-14)


def test_signed_distance(cyl):
    p = np.array(
        [[0, 0, 0], [0, 0, 1.0], [6.0, 0, 0], [0, 2.285, 0], [7.25, 0, 0], [7.25, 0, 2.285]]
    )
    np.testing.assert_allclose(
        cyl.signed_distance(p), [-R, -0.285, -0.25, 1.0, 1.0, np.sqrt(2)], atol=1e-12
    )


# --------------------------------------------------------------------------- box


def test_box_full_and_prism(box):
    Lb, W, H = 6.0, 2.0, 1.5
    assert box.volume == pytest.approx(Lb * W * H, rel=1e-14)
    full = box.region_below([0, 0, 1], -H)
    V = Lb * W * H
    np.testing.assert_allclose(
        np.diag(full.second_moment),
        [V * (W**2 + H**2) / 12, V * (Lb**2 + H**2) / 12, V * (Lb**2 + W**2) / 12],
        rtol=1e-13,
    )
    # liquid forced forward: a triangular prism, legs a (bottom, x) and b (front wall, z)
    a, b = 2.5, 1.2
    n = np.hypot(a, b)
    g = np.array([b / n, 0, a / n])
    d = g @ [Lb / 2 - a, 0, H / 2]
    r = box.region_below(g, d)
    A = a * b / 2
    assert r.volume == pytest.approx(A * W, rel=1e-13)
    np.testing.assert_allclose(r.centroid, [Lb / 2 - a / 3, 0, H / 2 - b / 3], atol=1e-13)
    Jxx = A * W**3 / 12 + W * a * b**3 / 36
    Jyy = W * (a**3 * b + a * b**3) / 36
    Jzz = A * W**3 / 12 + W * a**3 * b / 36
    Jxz = W * a * a * b * b / 72  # minus the product of inertia of the right triangle
    np.testing.assert_allclose(
        r.second_moment, [[Jxx, 0, Jxz], [0, Jyy, 0], [Jxz, 0, Jzz]], atol=1e-12
    )
    assert box.level_for_volume(g, A * W) == pytest.approx(d, abs=1e-12)


def test_box_rest_and_tilt(box):
    Lb, H = 6.0, 1.5
    assert box.height_for_fill(0.3) == pytest.approx(0.45, rel=1e-12)
    assert box.fill_for_height(0.6) == pytest.approx(0.4, rel=1e-12)
    r = box.liquid_at_rest(0.3)
    np.testing.assert_allclose(r.centroid, [0, 0, H / 2 - 0.225], atol=1e-13)
    # small tilt with the surface crossing both ends: trapezoid, V unchanged by the tilt
    g = unit([0.05, 0, 1])
    d = box.level_for_volume(g, 0.3 * box.volume)
    assert box.region_below(g, d).volume == pytest.approx(0.3 * box.volume, rel=1e-12)
    x_mid_level = d / g[2]  # plane height at x = 0: z = (d - gx*0)/gz
    assert x_mid_level == pytest.approx(H / 2 - 0.45, rel=1e-12)
    # centroid x of the trapezoid: int x (H/2 - z_s(x)) dx / int (...) with z_s = (d - gx x)/gz
    k = g[0] / g[2]
    depth0 = 0.45
    xc = (k * Lb**3 / 12) / (depth0 * Lb)
    assert box.region_below(g, d).centroid[0] == pytest.approx(xc, rel=1e-12)


# --------------------------------------------------------------------------- grid


@pytest.mark.parametrize("kind", ["cyl", "box"])
def test_cell_fractions_sum(cyl, box, kind):
    """Exact per cell (analytic disc ∩ rectangle areas), so the sum matches the volume to
    round-off (1e-12), for a grid not aligned with the tank."""
    t = cyl if kind == "cyl" else box
    lo, hi = t.bounds()
    dx = np.array([0.0917, 0.0871, 0.0833])
    lo = lo - [0.031, 0.047, 0.013]
    n = tuple(int(np.ceil(v)) + 1 for v in (hi - lo) / dx)
    vol, ax, ay, az = t.cell_fractions(lo, dx, n)
    assert vol.shape == n and ax.shape == (n[0] + 1, n[1], n[2])
    assert ay.shape == (n[0], n[1] + 1, n[2]) and az.shape == (n[0], n[1], n[2] + 1)
    assert vol.sum() * dx.prod() == pytest.approx(t.volume, rel=1e-12)
    for a in (vol, ax, ay, az):
        assert a.min() >= 0 and a.max() <= 1
    # an x-face inside the tank carries the whole section
    i = n[0] // 2
    sec = np.pi * R * R if kind == "cyl" else 2.0 * 1.5
    assert ax[i].sum() * dx[1] * dx[2] == pytest.approx(sec, rel=1e-12)
    # faces outside / on the walls are closed
    assert ax[0].max() == 0 and ax[-1].max() == 0


def test_cell_fraction_face_independent(cyl):
    """y-face fractions against the chord formula: open z-length 2 sqrt(R^2 - y^2)."""
    dx = 0.1
    lo = np.array([-6.3, -1.35, -1.35])
    vol, ax, ay, az = cyl.cell_fractions(lo, dx, (127, 27, 27))
    yf = lo[1] + dx * np.arange(28)
    open_len = ay[60].sum(axis=1) * dx  # column inside the shell
    np.testing.assert_allclose(open_len, 2 * np.sqrt(np.maximum(R * R - yf**2, 0)), atol=1e-12)
    # symmetric grid -> symmetric fractions
    np.testing.assert_allclose(vol[:, ::-1, :], vol, atol=1e-13)
    np.testing.assert_allclose(vol[:, :, ::-1], vol, atol=1e-13)


# --------------------------------------------------------------------------- dished heads


def _head_volume_tori(R, Rc, rk):
    """Independent torispherical head volume: knuckle solid of revolution + crown cap."""
    a = R - rk
    b = np.sqrt((Rc - rk) ** 2 - a * a)
    xj = b * rk / (Rc - rk)
    depth = Rc - b
    P = (xj * np.sqrt(rk * rk - xj * xj) + rk * rk * np.arcsin(xj / rk)) / 2
    knuckle = np.pi * (a * a * xj + 2 * a * P + rk * rk * xj - xj**3 / 3)
    hc = depth - xj
    cap = np.pi * hc * hc * (3 * Rc - hc) / 3
    return knuckle + cap, depth


def test_dished_volumes():
    e = build_tank(TankConfig(heads="ellipsoidal"))
    assert e.volume == pytest.approx(V_CYL + 4 / 3 * np.pi * R * R * (R / 2), rel=1e-12)
    assert e.bounds()[1][0] == pytest.approx(L / 2 + R / 2)
    e2 = build_tank(TankConfig(heads="ellipsoidal", head_depth=R))  # hemispheres
    assert e2.volume == pytest.approx(V_CYL + 4 / 3 * np.pi * R**3, rel=1e-12)
    t = build_tank(TankConfig(heads="torispherical"))
    vh, depth = _head_volume_tori(R, 2 * R, 0.2 * R)
    assert t.volume == pytest.approx(V_CYL + 2 * vh, rel=1e-12)
    assert t.bounds()[1][0] == pytest.approx(L / 2 + depth, rel=1e-13)
    t2 = build_tank(TankConfig(heads="torispherical", crown_radius=2.0, knuckle_radius=0.3))
    vh, depth = _head_volume_tori(R, 2.0, 0.3)
    assert t2.volume == pytest.approx(V_CYL + 2 * vh, rel=1e-12)
    t3 = build_tank(TankConfig(heads="torispherical", head_depth=depth, knuckle_radius=0.3))
    assert t3.volume == pytest.approx(t2.volume, rel=1e-10)


@pytest.mark.parametrize("heads", ["ellipsoidal", "torispherical"])
def test_dished_tilted_brute_force(heads):
    t = build_tank(TankConfig(heads=heads))
    lo, hi = t.bounds()
    prof = lambda x: t.section_at(x, 1)[0]  # noqa: E731  (the profile itself is input data)
    for g, fill in (([0.3, 0.2, 1], 0.5), ([0.1, 0, 1], 0.2), ([-2, 0.3, 1], 0.8)):
        g = unit(g)
        d = t.level_for_volume(g, fill * t.volume)
        r = t.region_below(g, d)
        assert r.volume == pytest.approx(fill * t.volume, rel=1e-11)
        V, c, J = brute(prof, lo[0], hi[0], g, d, n=2000)
        assert r.volume == pytest.approx(V, rel=1e-5)
        np.testing.assert_allclose(r.centroid, c, atol=1e-5)
        np.testing.assert_allclose(r.second_moment, J, atol=3e-5 * np.abs(J).max())


def test_dished_cell_fractions():
    """Heads use 6 cos-mapped Gauss nodes per column: sum within 1e-7 of the volume."""
    t = build_tank(TankConfig(heads="torispherical"))
    lo, hi = t.bounds()
    dx = 0.085
    n = tuple(int(np.ceil(v)) + 1 for v in (hi - lo + 0.02) / dx)
    vol, ax, ay, az = t.cell_fractions(lo - 0.01, dx, n)
    assert vol.sum() * dx**3 == pytest.approx(t.volume, rel=1e-7)


# --------------------------------------------------------------------------- baffles


def test_baffles_faces_and_compartments():
    bs = [
        BaffleConfig(x=-3.0, opening="circle", size=0.5),
        BaffleConfig(x=0.02, opening="segment", size=0.3),
        BaffleConfig(x=3.0, opening="none"),
    ]
    t = build_tank(TankConfig(baffles=bs))
    assert t.volume == pytest.approx(V_CYL, rel=1e-13)  # thin plates
    dx = 0.1
    lo = np.array([-6.3, -1.3, -1.3])
    vol, ax, ay, az = t.cell_fractions(lo, dx, (126, 26, 26))
    f = lambda x: int(np.rint((x - lo[0]) / dx))  # noqa: E731
    assert ax[f(-3.0)].sum() * dx * dx == pytest.approx(np.pi * 0.25, rel=1e-12)
    assert ax[f(0.02)].sum() * dx * dx == pytest.approx(segment_area(R, 0.3), rel=1e-12)
    assert ax[f(3.0)].max() == 0.0
    assert ax[f(1.5)].sum() * dx * dx == pytest.approx(np.pi * R * R, rel=1e-12)
    comps = t.compartments()
    assert [c.index for c in comps] == [0, 1, 2, 3]
    assert sum(c.volume for c in comps) == pytest.approx(V_CYL, rel=1e-13)
    assert comps[0].volume == pytest.approx(np.pi * R * R * (L / 2 - 3.0), rel=1e-13)
    op = comps[1].openings
    assert len(op) == 2 and op[0].kind == "circle" and op[1].kind == "segment"
    # circle opening radius 0.5 at rest: deepest point z = 0.5, shallowest -0.5
    assert op[0].deepest([0, 0, 1]) == pytest.approx(0.5, abs=1e-12)
    assert op[0].shallowest([0, 0, 1]) == pytest.approx(-0.5, abs=1e-12)
    assert op[1].shallowest([0, 0, 1]) == pytest.approx(R - 0.3, abs=1e-12)
    assert (
        comps[3].openings[0].kind == "none" and comps[3].openings[0].deepest([0, 0, 1]) == -np.inf
    )
    # a compartment is a tank of its own
    c0 = comps[0].shape
    r = c0.liquid_at_rest(0.5)
    assert r.centroid[0] == pytest.approx((-L / 2 - 3.0) / 2, rel=1e-12)


def test_thick_baffles():
    tau = 0.05
    bs = [
        BaffleConfig(x=-2.0, opening="circle", size=0.6, thickness=tau),
        BaffleConfig(x=2.0, opening="segment", size=0.4, thickness=tau),
    ]
    t = build_tank(TankConfig(baffles=bs))
    v_plates = tau * (np.pi * R * R - np.pi * 0.36) + tau * (np.pi * R * R - segment_area(R, 0.4))
    assert t.volume == pytest.approx(V_CYL - v_plates, rel=1e-12)
    # at rest below the openings' reach: region loses the plate parts under the surface
    r = t.region_below([0, 0, 1], 0.0)
    expect = (
        V_CYL / 2
        - tau * (np.pi * R * R / 2 - (np.pi * 0.36 / 2))
        - tau * (np.pi * R * R / 2 - segment_area(R, 0.4))
    )
    assert r.volume == pytest.approx(expect, rel=1e-9)
    g = unit([0.2, 0.1, 1])
    d = t.level_for_volume(g, 0.4 * t.volume)
    assert t.region_below(g, d).volume == pytest.approx(0.4 * t.volume, rel=1e-11)
    lo = np.array([-6.3, -1.3, -1.3])
    vol, *_ = t.cell_fractions(lo, 0.1, (126, 26, 26))
    assert vol.sum() * 1e-3 == pytest.approx(t.volume, rel=1e-12)


def test_box_baffle():
    t = build_tank(
        TankConfig(
            shape="box",
            length=6,
            width=2,
            height=1.5,
            baffles=[BaffleConfig(x=0.0, opening="segment", size=0.2, thickness=0.1)],
        )
    )
    assert t.volume == pytest.approx(6 * 2 * 1.5 - 0.1 * 2 * 1.3, rel=1e-13)
    r = t.region_below([0, 0, 1], 0.75 - 0.5)  # depth 0.5
    assert r.volume == pytest.approx(6 * 2 * 0.5 - 0.1 * 2 * 0.3, rel=1e-12)
    comps = t.compartments()
    assert comps[0].volume == pytest.approx(2.95 * 3, rel=1e-13)


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    "cfg,key",
    [
        (dict(baffles=[BaffleConfig(x=6.3)]), "tank.baffles[0].x"),
        (dict(baffles=[BaffleConfig(x=6.2, thickness=0.2)]), "tank.baffles[0].x"),
        (dict(baffles=[BaffleConfig(x=0, size=1.3)]), "tank.baffles[0].size"),
        (dict(baffles=[BaffleConfig(x=0, opening="segment", size=2.6)]), "tank.baffles[0].size"),
        (dict(baffles=[BaffleConfig(x=0), BaffleConfig(x=0)]), "tank.baffles[1].x"),
        (dict(heads="ellipsoidal", head_depth=1.3), "tank.head_depth"),
        (dict(heads="torispherical", head_depth=0.1), "tank.head_depth"),
        (dict(heads="torispherical", knuckle_radius=1.3), "tank.knuckle_radius"),
        (dict(heads="torispherical", crown_radius=1.0), "tank.crown_radius"),
        (dict(heads="flat", head_depth=0.5), "tank.head_depth"),
        (dict(shape="box", heads="ellipsoidal"), "tank.heads"),
        (
            dict(shape="box", baffles=[BaffleConfig(x=0, opening="segment", size=3.0)]),
            "tank.baffles[0].size",
        ),
    ],
)
def test_scenario_errors(cfg, key):
    with pytest.raises(ScenarioError) as ei:
        build_tank(TankConfig(**cfg))
    assert ei.value.key == key


def test_level_for_volume_bad():
    t = build_tank(TankConfig())
    with pytest.raises(ValueError):
        t.level_for_volume([0, 0, 1], 2 * V_CYL)


def test_signed_distance_dished():
    """Hemispherical heads (ellipsoidal with depth R, torispherical with R_c = R): exact
    distance to a sphere beyond the shell end."""
    p = np.random.default_rng(1).uniform([6.3, -2, -2], [8.5, 2, 2], (2000, 3))
    exact = np.linalg.norm(p - [L / 2, 0, 0], axis=1) - R
    for cfg in (
        TankConfig(heads="ellipsoidal", head_depth=R),
        TankConfig(heads="torispherical", crown_radius=R, knuckle_radius=0.2),
    ):
        np.testing.assert_allclose(build_tank(cfg).signed_distance(p), exact, atol=1e-12)
