"""VOF kernels of the CFD model: PLIC relations, conservative bounded advection."""

from __future__ import annotations

import numpy as np
import pytest

from railslosh.slosh.cfd import vof


def test_plane_alpha_inverts_plane_volume() -> None:
    rng = np.random.default_rng(1)
    for _ in range(300):
        n = rng.normal(size=3)
        if rng.random() < 0.3:
            n[rng.integers(3)] = 0.0
        n /= np.abs(n).sum()
        f = rng.random()
        a = vof.plane_alpha(n[0], n[1], n[2], f)
        assert vof.plane_volume(n[0], n[1], n[2], a) == pytest.approx(f, abs=1e-12)


def test_plane_volume_matches_sampling() -> None:
    rng = np.random.default_rng(2)
    pts = rng.random((200_000, 3))
    for _ in range(5):
        n = rng.normal(size=3)
        a = float(n @ np.array([0.5, 0.5, 0.5]) + 0.3 * rng.normal())
        est = np.mean(pts @ n <= a)
        assert vof.plane_volume(n[0], n[1], n[2], a) == pytest.approx(est, abs=4e-3)


def _rotation_field(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Discretely divergence-free rotation in the x-z plane from a stream function."""
    xs = np.linspace(0.0, 1.0, n + 1)
    psi = np.sin(np.pi * xs)[:, None] ** 2 * np.sin(np.pi * xs)[None, :] ** 2  # at corners
    u = np.zeros((n + 1, 1, n))
    w = np.zeros((n, 1, n + 1))
    h = 1.0 / n
    u[:, 0, :] = (psi[:, 1:] - psi[:, :-1]) / h
    w[:, 0, :] = -(psi[1:, :] - psi[:-1, :]) / h
    return u, np.zeros((n, 2, n)), w


def test_split_advection_conserves_volume_and_bounds() -> None:
    n = 24
    u, v, w = _rotation_field(n)
    f = np.zeros((n, 1, n))
    xc = (np.arange(n) + 0.5) / n
    X, Z = np.meshgrid(xc, xc, indexing="ij")
    f[:, 0, :] = ((X - 0.5) ** 2 + (Z - 0.7) ** 2 < 0.15**2).astype(float)
    f[:, 0, :] = np.where(np.abs(X - 0.3) < 0.12, np.clip((Z - 0.4) * n, 0, 1), f[:, 0, :])
    vol = np.ones_like(f)
    fr = (np.ones_like(u), np.ones_like(v), np.ones_like(w))
    nrm = np.zeros((3, n, 1, n))
    al = np.zeros_like(f)
    cc = np.zeros(f.shape, np.uint8)
    flux = [np.zeros_like(u), np.zeros_like(v), np.zeros_like(w)]
    vel = (u, v, w)
    h = 1.0 / n
    dt = 0.3 * h / max(np.abs(u).max(), np.abs(w).max())
    v0 = f.sum()
    scratch = np.zeros(n + 1)
    for step in range(120):
        vof.liquid_mask(f, vol, cc, scratch, 0.0)
        for q in range(3):
            d = (step + q) % 3
            vof.reconstruct(f, vol, nrm, al)
            vof.sweep_fluxes(d, f, vol, nrm, al, vel[d], fr[d], dt / h, flux[d])
            vof.sweep_update(d, f, flux[d], vel[d], fr[d], vol, cc, dt / h)
    assert abs(f.sum() - v0) / v0 < 1e-12
    assert f.min() > -1e-12 and f.max() < 1 + 1e-12


def test_fill_below_plane_is_exact() -> None:
    n = (6, 3, 5)
    f = np.zeros(n)
    h = np.array([0.2, 0.3, 0.25])
    lo = -0.5 * h * np.array(n)
    g = np.array([0.3, 0.0, 1.0])
    g /= np.linalg.norm(g)
    vof.fill_below_plane(f, lo, h, g, 0.1)
    # exact volume of {g.r >= 0.1} in the box by dense sampling
    rng = np.random.default_rng(0)
    p = lo + rng.random((400_000, 3)) * (h * np.array(n))
    est = np.mean(p @ g >= 0.1) * np.prod(h * np.array(n))
    assert f.sum() * np.prod(h) == pytest.approx(est, rel=5e-3)


def test_clip_and_restore_conserve_volume() -> None:
    """Fractions pushed outside [0, 1] (as a breaking wave leaves them after the split
    sweeps): clipping alone loses volume; clip + restore_volume keeps the total to
    round-off, leaves every cell in [0, 1] and touches only interface cells."""
    from railslosh.slosh.cfd.repair import clip_fraction, restore_volume

    rng = np.random.default_rng(3)
    f = np.clip(rng.normal(0.5, 0.6, (12, 5, 9)), -0.05, 1.05)
    vol = rng.uniform(0.2, 1.0, f.shape)
    total = float((f * vol).sum())
    g = f.copy()
    part = np.zeros(12)
    clipped = clip_fraction(g, vol, part)
    assert abs(clipped) > 1e-3  # clipping alone changes the volume
    inner = (g > 0.0) & (g < 1.0)
    left = restore_volume(g, vol, clipped, part)
    assert abs(left) < 1e-12 * total  # everything fitted (round-off only)
    assert abs(float((g * vol).sum()) - total) < 1e-12 * total
    assert g.min() >= 0.0 and g.max() <= 1.0
    assert np.array_equal(g[~inner], np.clip(f, 0.0, 1.0)[~inner])
