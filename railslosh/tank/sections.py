"""2-D primitives: circular-segment moments, disc/rectangle intersections, quadrature rules.

All functions are vectorised over numpy arrays and exact up to round-off.
"""

from __future__ import annotations

from functools import lru_cache
from math import factorial

import numpy as np

# --------------------------------------------------------------------------- quadrature


@lru_cache(maxsize=32)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (n points, exact to degree 2n-1)."""
    x, w = np.polynomial.legendre.leggauss(n)
    return x, w


@lru_cache(maxsize=32)
def _cos_map_ref(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = gauss_legendre(n)
    phi = 0.5 * np.pi * (x + 1.0)
    return -np.cos(phi), 0.5 * np.pi * w * np.sin(phi)


def cos_map_rule(a: np.ndarray, b: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on each interval [a, b] after x = (a+b)/2 - (b-a)/2 cos(phi).

    The map makes integrands with sqrt(x - a) or sqrt(b - x) endpoint behaviour (a plane
    tangent to a circle, the tip of a dished head) analytic in phi, so Gauss-Legendre in phi
    converges spectrally. Returns arrays of shape (len(a), n).
    """
    a = np.atleast_1d(np.asarray(a, float))
    b = np.atleast_1d(np.asarray(b, float))
    s, w = _cos_map_ref(n)
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    return mid[:, None] + half[:, None] * s[None, :], half[:, None] * w[None, :]


# --------------------------------------------------------------------------- segments

_SERIES_ALPHA = 0.1  # below this half-angle the cancellation-free series are used


def _x_minus_sin(x: np.ndarray) -> np.ndarray:
    """x - sin x without cancellation for small x (Taylor series below 0.4)."""
    x = np.asarray(x, float)
    out = x - np.sin(x)
    small = np.abs(x) < 0.4
    if np.any(small):
        xs = x[small]
        x2 = xs * xs
        term = xs * x2 / 6.0
        acc = term.copy()
        for k in range(2, 10):  # x^3/3! - x^5/5! + ...
            term = -term * x2 / ((2 * k) * (2 * k + 1))
            acc += term
        out[small] = acc
    return out


def _sin4_integral(alpha: np.ndarray) -> np.ndarray:
    """int_0^alpha sin^4 = 3a/8 - sin(2a)/4 + sin(4a)/32 (series for small a)."""
    a = np.asarray(alpha, float)
    out = 3 * a / 8 - np.sin(2 * a) / 4 + np.sin(4 * a) / 32
    small = a < _SERIES_ALPHA
    if np.any(small):
        s = a[small]
        acc = np.zeros_like(s)
        for k in range(2, 10):
            c = (
                (-1) ** k
                / factorial(2 * k + 1)
                * (4.0 ** (2 * k + 1) / 32 - 2.0 ** (2 * k + 1) / 4)
            )
            acc += c * s ** (2 * k + 1)
        out[small] = acc
    return out


def segment_moments(rho: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, ...]:
    """Moments of the circular segment {w >= rho c} of a disc of radius rho (|c| <= 1).

    With t = rho cos(alpha) the distance of the chord from the centre (w along the chord's
    normal, v along the chord), alpha the half-angle (Abramowitz-Stegun / standard tables):

        A    = rho^2 (alpha - sin a cos a)
        Q_w  = int w dA = 2/3 rho^3 sin^3 a
        I_ww = int w^2 dA = rho^4/4 (alpha - sin(4a)/4)
        I_vv = int v^2 dA = 2/3 rho^4 (3a/8 - sin(2a)/4 + sin(4a)/32)

    Returns (A, Q_w, I_ww, I_vv); int v dA = int w v dA = 0 by symmetry.
    """
    rho = np.asarray(rho, float)
    c = np.clip(np.asarray(c, float), -1.0, 1.0)
    alpha = np.arccos(c)
    s = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    r2 = rho * rho
    area = 0.5 * r2 * _x_minus_sin(2 * alpha)
    qw = (2.0 / 3.0) * rho * r2 * s**3
    iww = r2 * r2 / 16.0 * _x_minus_sin(4 * alpha)
    ivv = (2.0 / 3.0) * r2 * r2 * _sin4_integral(alpha)
    return area, qw, iww, ivv


# --------------------------------------------------------------------------- disc ∩ rectangle


def _circle_prim(y: np.ndarray, r: np.ndarray) -> np.ndarray:
    """P(y) = int_0^y sqrt(r^2 - s^2) ds = (y sqrt(r^2-y^2) + r^2 asin(y/r)) / 2, |y| <= r."""
    with np.errstate(invalid="ignore", divide="ignore"):
        q = np.where(r > 0, y / np.where(r > 0, r, 1.0), 0.0)
    q = np.clip(q, -1.0, 1.0)
    return 0.5 * r * r * (q * np.sqrt(np.maximum(1.0 - q * q, 0.0)) + np.arcsin(q))


def disc_quadrant_area(a: np.ndarray, b: np.ndarray, r: np.ndarray) -> np.ndarray:
    """G(a, b) = area of {y <= a, z <= b} inside the disc y^2 + z^2 <= r^2 (finite r).

    With h(y) = sqrt(r^2 - y^2) and y_b = sqrt(r^2 - b^2): the column height is b + h on
    |y| <= y_b, and 2h (b >= 0) or 0 (b < 0) outside; integrated with P(y).
    """
    a, b, r = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float), np.asarray(r, float))
    ac = np.clip(a, -r, r)
    yb = np.sqrt(np.maximum(r * r - b * b, 0.0))
    hi = np.clip(ac, -yb, yb)
    term1 = np.where(hi > -yb, b * (hi + yb) + _circle_prim(hi, r) - _circle_prim(-yb, r), 0.0)
    left = np.minimum(ac, -yb)
    right = np.maximum(ac, yb)
    term2 = 2.0 * (_circle_prim(left, r) - _circle_prim(-r, r)) + 2.0 * (
        _circle_prim(right, r) - _circle_prim(yb, r)
    )
    return np.where(b <= -r, 0.0, term1 + np.where(b >= 0, term2, 0.0))


def disc_rect_area(r: np.ndarray, y0, y1, z0, z1) -> np.ndarray:
    """Area of the disc of radius r (inf: no disc) centred at 0 intersected with the
    rectangle [y0, y1] x [z0, z1] (empty if y1 <= y0 or z1 <= z0). Exact (inclusion-exclusion
    of disc_quadrant_area)."""
    r = np.asarray(r, float)
    y0, y1, z0, z1 = (np.asarray(v, float) for v in (y0, y1, z0, z1))
    fin = np.isfinite(r)
    rf = np.where(fin, r, 1.0)
    y1c, z1c = np.maximum(y1, y0), np.maximum(z1, z0)
    a = (
        disc_quadrant_area(y1c, z1c, rf)
        - disc_quadrant_area(y0, z1c, rf)
        - disc_quadrant_area(y1c, z0, rf)
        + disc_quadrant_area(y0, z0, rf)
    )
    rect = (y1c - y0) * (z1c - z0)
    return np.where(fin, np.clip(a, 0.0, None), rect)


def chord_overlap(r: np.ndarray, y: np.ndarray, z0, z1) -> np.ndarray:
    """Length of [z0, z1] inside the disc of radius r (inf: no disc) at abscissa y (|y| < r)."""
    r = np.asarray(r, float)
    y = np.asarray(y, float)
    with np.errstate(invalid="ignore"):
        h = np.where(np.isfinite(r), np.sqrt(np.maximum(r * r - y * y, 0.0)), np.inf)
    inside = np.abs(y) < r
    lo = np.maximum(z0, -h)
    hi = np.minimum(z1, h)
    return np.where(inside, np.maximum(hi - lo, 0.0), 0.0)
