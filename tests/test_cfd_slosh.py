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
        mb.append(loads.extra["mb_force_x"])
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
    # wall-pressure force against the momentum balance (mid-step average)
    fw = 0.5 * (f[0, 1:] + f[0, :-1])
    assert np.abs(fw - f[1, 1:]).max() < 0.05 * np.abs(fw).max()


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
