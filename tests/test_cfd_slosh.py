"""CFD model against linear sloshing theory and the steady-deceleration limit (box tank).

validation-data.md sections 1 and 4; the full-size versions are validation/cfd_*.py.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import curve_fit

from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, box_grid

G = 9.81


def _tilt_release(nx: int, t_end: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, CFDModel]:
    """1 m long, half-full (h = 0.5 m) 2-D tank released from a 1 degree tilt."""
    m = CFDModel(box_grid(1.0, 0.1, 1.0, n=(nx, 1, nx)), 0.5, 1000.0, 1e-3, G)
    ang = np.radians(1.0)
    m.initialize(TankState(np.array([G * np.sin(ang), 0.0, G * np.cos(ang)]), np.zeros(3), np.zeros(3)))
    st = TankState.at_rest(G)
    dt = 0.01
    ts, xs, fx, mb = [], [], [], []
    for i in range(int(round(t_end / dt))):
        loads = m.advance(TankMotion(i * dt, dt, st, st))
        ts.append((i + 1) * dt)
        xs.append(loads.centroid[0])
        fx.append(loads.force[0])
        mb.append(loads.extra["mb_force_x"] - loads.extra["mean_force_x"])
    return np.array(ts), np.array(xs), np.array([fx, mb]), m


def _fit_omega(t: np.ndarray, x: np.ndarray, om1: float, om3: float) -> float:
    def model(t, a, w, p, gam, b, w3, p3, c):  # noqa: ANN001, ANN202
        return a * np.exp(-gam * t) * np.cos(w * t + p) + b * np.cos(w3 * t + p3) + c

    p0 = [x[0], om1, 0.0, 0.0, 0.03 * x[0], om3, 0.0, 0.0]
    popt, _ = curve_fit(model, t, x, p0=p0, maxfev=20000)
    return float(popt[1])


def test_first_mode_frequency_converges() -> None:
    k = np.pi / 1.0
    om1 = np.sqrt(G * k * np.tanh(k * 0.5))
    om3 = np.sqrt(G * 3 * k * np.tanh(3 * k * 0.5))
    errs = []
    for nx in (16, 32):  # 32 and 64 cells per wavelength (lambda = 2 L)
        t, x, f, m = _tilt_release(nx, 4.0 * 2 * np.pi / om1)
        errs.append(abs(_fit_omega(t, x, om1, om3) / om1 - 1))
        assert abs(m.diagnostics()["liquid_volume_drift_rel"]) < 1e-8
    assert errs[0] < 0.02
    assert errs[1] < errs[0]
    # wall-pressure force (averaged over the sub-steps) against the momentum balance
    assert np.abs(f[1]).max() < 0.005 * np.abs(f[0]).max()


def test_constant_deceleration_limit() -> None:
    a = 1.0
    m = CFDModel(box_grid(1.0, 0.1, 0.6, n=(16, 1, 10)), 0.5, 1000.0, 10.0, G)
    m.initialize(TankState.at_rest(G))

    def st(t: float) -> TankState:
        r = min(t / 2.0, 1.0)
        r = r * r * (3 - 2 * r)
        return TankState(np.array([a * r, 0.0, G]), np.zeros(3), np.zeros(3))

    dt = 0.02
    for i in range(300):
        loads = m.advance(TankMotion(i * dt, dt, st(i * dt), st((i + 1) * dt)))
    s = m.solver
    col = (s.f * s.vol).sum(axis=2)[:, 0] * s.h[2]
    x = s.grid.centres(0)
    slope = np.polyfit(x[2:-2], col[2:-2], 1)[0]
    assert abs(np.arctan(slope) / np.arctan(a / G) - 1) < 0.02
    assert abs(loads.force[0] / (m.mass * a) - 1) < 0.01
    assert abs(loads.force[2] / (m.mass * G) - 1) < 0.01
    # centroid of the liquid below the tilted plane: x_c = L^2 tan / (12 h)
    assert abs(loads.centroid[0] / (1.0 * (a / G) / (12 * 0.3)) - 1) < 0.05


def test_step_response_matches_linear_modal_sum(validation) -> None:  # noqa: ANN001
    """validation-data.md section 1: F(t) = a0 [m - sum m_n cos(omega_n t)]."""
    mod = validation("cfd_step_response")
    t, f, fl, m = mod.run(16, 0.02, periods=2.0)
    err = (f - fl) / (float(m) * 0.02)
    assert np.sqrt(np.mean(err**2)) < 0.03


def test_rotating_frame_terms_balance_momentum() -> None:
    """Euler, Coriolis and centrifugal terms: the wall-pressure load agrees with the
    liquid's momentum balance (which carries them explicitly) while the tank pitches
    (a sign error in the solver's alpha x r term would give a mismatch of ~2 m alpha z_c,
    about 20 N here)."""
    m = CFDModel(box_grid(1.0, 0.4, 0.6, n=(12, 4, 8)), 0.5, 1000.0, 1e-3, G)
    m.initialize(TankState.at_rest(G))
    dt = 0.01

    def st(t: float) -> TankState:
        w = 0.3 * np.sin(2.0 * t)
        al = 0.6 * np.cos(2.0 * t)
        return TankState(np.array([0.0, 0.0, G]), np.array([0.0, w, 0.02]), np.array([0.0, al, 0.0]))

    worst = 0.0
    scale = m.mass * 0.6 * 0.5  # m alpha L/2: the size of the rotational loads
    for i in range(150):
        loads = m.advance(TankMotion(i * dt, dt, st(i * dt), st((i + 1) * dt)))
        mb = np.array([loads.extra[f"mb_force_{c}"] for c in "xyz"])
        mean = np.array([loads.extra[f"mean_force_{c}"] for c in "xyz"])
        worst = max(worst, float(np.abs(mean - mb).max()))
    assert worst < 0.01 * scale


def test_cylinder_transverse_mode(validation) -> None:  # noqa: ANN001
    """Cut cells in motion: first antisymmetric transverse mode of the half-full cylinder,
    lambda = omega^2 R / g = 1.3557 (validation-data.md section 2)."""
    mod = validation("cfd_cylinder_modes")
    lam, ref, _ = mod.run(0.5, 24, periods=3.0)
    assert abs(lam / ref - 1) < 0.02


def test_violent_cylinder_braking_conserves_volume() -> None:
    """30 % fill, strong braking then release (breaking waves at the heads, cut cells):
    no numerical trouble, volume kept to 1e-8 (redistribution instead of clipping)."""
    from railslosh.scenario import TankConfig
    from railslosh.slosh.base import RigidBody
    from railslosh.slosh.cfd import tank_grid
    from railslosh.tank import build_tank

    tank = build_tank(TankConfig(length=6.0))
    reg = tank.liquid_at_rest(0.3)
    body = RigidBody(1000.0 * reg.volume, reg.centroid, 1000.0 * reg.second_moment)
    m = CFDModel(tank_grid(tank, cells=3000), 0.3, 1000.0, 1e-3, G, frozen=body)

    def st(t: float) -> TankState:
        return TankState(np.array([1.5 if t < 3.0 else 0.0, 0.0, G]), np.zeros(3), np.zeros(3))

    m.initialize(st(0.0))
    dt = 0.02
    for i in range(300):
        m.advance(TankMotion(i * dt, dt, st(i * dt), st((i + 1) * dt)))
    d = m.diagnostics()
    assert abs(d["liquid_volume_drift_rel"]) < 1e-8
    assert m.solver.speeds().max() > 0.3  # it did slosh
