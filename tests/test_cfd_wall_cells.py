"""The wall loads visit only the cells of ``loads.wall_cells`` (open and cut, or with a closed
face): the loads equal those of a scan over every cell (no cell that carries a wall load is
left out), ``stable_dt`` under several states is the smallest of its single-state values, and
the face speeds keep a NaN."""

from __future__ import annotations

import numpy as np

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, tank_grid
from railslosh.slosh.cfd import loads as _loads
from railslosh.tank import CylinderTank

G = 9.81


def _every_cell(n: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray]:
    nx, ny, nz = n
    start = np.arange(nx + 1, dtype=np.int64) * ny * nz
    j, k = np.meshgrid(np.arange(ny), np.arange(nz), indexing="ij")
    jk = np.tile(np.stack([j.ravel(), k.ravel()], axis=1), (nx, 1)).astype(np.int64)
    return start, jk


def _braking_model(mirror: bool) -> CFDModel:
    tank = CylinderTank(length=4.0, radius=1.0)
    m = CFDModel(tank_grid(tank, cells=3000, mirror_y=mirror), 0.5, 1000.0, 1e-3, G)
    m.initialize(TankState.at_rest(G))
    st = TankState(np.array([-2.0, 0.0, G]), np.zeros(3), np.array([0.0, 0.05, 0.0]))
    for i in range(30):  # a sloshing state: the surface crosses cut cells and wall faces
        m.advance(TankMotion(0.02 * i, 0.02, st, st))
    return m


def _loads_over(s, start: np.ndarray, jk: np.ndarray, st: TankState) -> np.ndarray:
    g, om, al = s.kinematics(st)
    out = np.zeros(9)
    geo = _loads.patch_geometry(start, jk, s.vol, *s.fr, s.lo, s.h, s.mirror, s.ay_mir)
    _loads.wall_loads(start, jk, geo, s.f, s.liquid, s.p, *s.vel, s.vol, *s.fr, s.lo, s.h, s.rho, s.mu, g, om, al,
                      s.part9, out, s.mirror, s.ay_mir, s.pg, np.zeros(len(jk)))
    return out


def test_wall_cells_carry_every_wall_load() -> None:
    st = TankState(np.array([-2.0, 0.0, G]), np.array([0.0, 0.1, 0.0]), np.array([0.0, 0.05, 0.0]))
    for mirror in (False, True):
        s = _braking_model(mirror).solver
        start, jk, _ = s.walls
        assert start[-1] == len(jk) < int((s.vol > 0).sum())  # fewer cells than the open ones
        full = _loads_over(s, *_every_cell(s.grid.n), st)
        listed = _loads_over(s, start, jk, st)
        assert abs(full[0]) > 100.0 and abs(full[2]) > 1e4  # a real braking load
        np.testing.assert_allclose(listed, full, rtol=1e-13, atol=1e-9 * np.abs(full).max())


def test_stable_dt_under_several_states() -> None:
    s = _braking_model(False).solver
    a = TankState(np.array([-2.0, 0.0, G]), np.zeros(3), np.zeros(3))
    b = TankState(np.array([-30.0, 0.0, G]), np.zeros(3), np.array([0.0, 2.0, 0.0]))
    assert s.stable_dt(a, b) == min(s.stable_dt(a), s.stable_dt(b))
    assert s.stable_dt(b) < s.stable_dt(a)  # the gravity-wave limit of the stronger state binds


def test_max_speed_keeps_a_nan() -> None:
    """A non-finite face speed anywhere is reported as NaN (it was lost when a finite face
    followed it in the same slab), so stable_dt raises instead of stepping on."""
    from railslosh.slosh.cfd.momentum import max_speed

    q = np.zeros((3, 4, 5))
    mask = np.ones(q.shape, np.uint8)
    q[1, 2, 3] = 0.5
    assert max_speed(q, mask, np.zeros(3)) == 0.5
    for where in ((1, 0, 0), (1, 3, 4), (0, 0, 0), (2, 3, 4)):
        qq = q.copy()
        qq[where] = np.nan
        assert np.isnan(max_speed(qq, mask, np.zeros(3))), where


def test_closed_form_patch_equals_the_sampling() -> None:
    """A cut-cell wall patch wholly wet or dry in closed form (``wall_patch.patch_load`` from
    ``loads.patch_geometry``) gives the sampled patch's force and moment (``cut_patch``) to
    round-off, on every cut cell of a cylinder's grid, whole and mirror half; a patch the
    surface crosses is left to the sampling."""
    from railslosh.slosh.cfd.wall_patch import FULL, cut_patch, patch_load

    rng = np.random.default_rng(7)
    tank = CylinderTank(length=3.0, radius=1.0)
    for mirror in (False, True):
        m = CFDModel(tank_grid(tank, cells=2000, mirror_y=mirror), 0.5, 1000.0, 1e-3, G)
        s = m.solver
        start, jk, geo = s.walls
        counts = {"closed": 0, "sampled": 0}
        for i in range(s.grid.n[0]):
            for q in range(start[i], start[i + 1]):
                j, k = jk[q]
                if not 0.0 < s.vol[i, j, k] < FULL:
                    continue
                r = s.lo + (np.array([i, j, k]) + 0.5) * s.h
                fv = rng.normal(size=3) * np.array([2.0, 2.0, 1.0]) + np.array([0.0, 0.0, G])
                for pref in (rng.uniform(-2e3, 2e3), 3e4, -3e4):  # often crossed by p = 0; wet; dry
                    a, b = np.zeros((s.grid.n[0], 9)), np.zeros((s.grid.n[0], 9))
                    cut_patch(i, j, k, pref, *r, *fv, 1000.0, s.vol[i, j, k], *s.fr, s.lo, s.h, s.mirror, s.ay_mir, a)
                    if patch_load(geo, q, i, j, k, pref, *r, *fv, 1000.0, *s.fr, s.h, s.mirror, s.ay_mir, b):
                        counts["closed"] += 1
                        scale = 1e-12 * (np.abs(a[i, :3]).max() + 1.0)
                        np.testing.assert_allclose(b[i, :3], a[i, :3], rtol=1e-12, atol=scale)
                        np.testing.assert_allclose(b[i, 3:6], a[i, 3:6], rtol=1e-12, atol=scale * 10.0)
                    else:
                        counts["sampled"] += 1
                        assert (b == 0.0).all()
        assert counts["closed"] > 100 and counts["sampled"] > 10, counts
