"""Dished heads of a horizontal cylinder: profiles rho(xi) beyond the shell end.

xi >= 0 is the distance outward from the shell end (the head's tangent line); the head's
internal radius is rho(xi) for 0 <= xi <= depth (pressure-vessel practice, e.g. EN 13445-3
/ ASME VIII-1 geometry):

- ellipsoidal: rho = R sqrt(1 - (xi/h)^2), volume per head 2/3 pi R^2 h (2:1: h = R/2);
- torispherical: a knuckle torus (radius r_k, centre at xi = 0, rho = a = R - r_k) tangent
  to the shell and to a spherical crown (radius R_c, centre on the axis at xi = -b,
  b = sqrt((R_c - r_k)^2 - a^2)); depth h = R_c - b; the knuckle meets the crown at
  xi_j = b r_k / (R_c - r_k).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

# A profile piece: (xi0, xi1, (a, B, C, xi_c)) with rho(xi) = a + sqrt(B - C (xi - xi_c)^2),
# a form shared by the ellipse, the knuckle torus and the spherical crown (all concave).
Conic = tuple[float, float, float, float]


@dataclass(frozen=True)
class Head:
    """A dished head: kind, depth and its profile as conic pieces in xi."""

    kind: str
    depth: float
    pieces: tuple[tuple[float, float, Conic], ...]
    crown_radius: float | None = None
    knuckle_radius: float | None = None


def conic_rho(conic: Conic, x: np.ndarray) -> np.ndarray:
    """rho = a + sqrt(max(B - C (x - x_c)^2, 0))."""
    a, B, C, xc = conic
    u = np.asarray(x, float) - xc
    return a + np.sqrt(np.maximum(B - C * u * u, 0.0))


def ellipsoidal(radius: float, depth: float) -> Head:
    """Semi-ellipsoidal head of the given depth: rho = sqrt(R^2 - (R/h)^2 xi^2)."""
    R, h = float(radius), float(depth)
    return Head("ellipsoidal", h, ((0.0, h, (0.0, R * R, (R / h) ** 2, 0.0)),))


def torispherical_depth(radius: float, crown: float, knuckle: float) -> float:
    """Depth h = R_c - sqrt((R_c - r_k)^2 - (R - r_k)^2) of a torispherical head."""
    return crown - np.sqrt((crown - knuckle) ** 2 - (radius - knuckle) ** 2)


def crown_for_depth(radius: float, knuckle: float, depth: float) -> float:
    """Crown radius giving the head depth (depth in (r_k, R]; decreasing in R_c)."""
    R = radius
    if depth >= R:
        return R

    def f(c: float) -> float:
        return torispherical_depth(R, c, knuckle) - depth

    hi = 2 * R
    while f(hi) > 0:
        hi *= 2
    return float(brentq(f, R, hi, xtol=1e-15 * R))


def torispherical(radius: float, crown: float, knuckle: float) -> Head:
    """Torispherical head: knuckle rho = a + sqrt(r_k^2 - xi^2), crown
    rho = sqrt(R_c^2 - (xi + b)^2)."""
    R, Rc, rk = float(radius), float(crown), float(knuckle)
    a = R - rk
    b = float(np.sqrt(max((Rc - rk) ** 2 - a * a, 0.0)))
    depth = Rc - b
    xj = b * rk / (Rc - rk)
    pieces = []
    if xj > 1e-14 * R:
        pieces.append((0.0, xj, (a, rk * rk, 1.0, 0.0)))
    pieces.append((xj, depth, (0.0, Rc * Rc, 1.0, -b)))
    return Head("torispherical", depth, tuple(pieces), Rc, rk)
