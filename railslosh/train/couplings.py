"""Coupling force laws between neighbouring vehicles of a train (longitudinal only).

Sign convention: the stroke ``s`` of a coupling is the change of the distance between the two
vehicles' centres from the nominal one, **positive in tension** (vehicles separating); its
rate is ``sd = v_front - v_rear``; the force ``F`` is **positive in tension** (it pulls the
front vehicle back and the rear one forward).

Every law works on arrays (one entry per coupling) and has ``n_state`` internal states per
coupling, held as a plain ``(n_state, n)`` array (checkpointed as data). ``evaluate(s, sd, z)``
returns a ``CouplingEval``: the force, the state rates, their partial derivatives (for the
banded Jacobian), and the dissipated power ``P``; ``stored_energy(s, z)`` is the elastic
energy, such that ``F sd = d(stored_energy)/dt + P`` with ``P >= 0`` exactly.

Hysteresis (buffers, friction draft gear) uses one element, ``FrictionElement``: a backbone
``m(c) = (L + U) / 2`` between a loading curve ``L(c)`` and an unloading curve ``U(c)``, in
parallel with a regularised Jenkin element (a stick spring ``k_t`` in series with a slider
whose friction force is ``H(c) = (L - U) / 2``). Its force ``z`` obeys

    dz/dt = k_t (q - q_slip),   q = rho(c) dc/dt,
    q_slip = q phi(+z/H) for q > 0,  q phi(-z/H) for q < 0,   phi(u) = max(u, 0)^n,

so the element follows the loading curve while compressing and the unloading curve while
releasing, with a stick stiffness ``k_t`` at the reversals (the "locked" stage of friction
draft gears: Wu, Cole, Luo & Spiryagin, "A review of dynamics modelling of friction draft
gear", Vehicle System Dynamics 52(6), 733-758, 2014; Cole, "Longitudinal train dynamics", in
Iwnicki (ed.), Handbook of Railway Vehicle Dynamics, CRC Press, 2006). It is rate independent,
dissipates ``P = z q_slip >= 0`` and, as ``k_t`` and ``n`` grow, a closed stroke cycle
dissipates the area between ``L`` and ``U``. ``rho`` is a smoothstep over ``ramp`` metres that
regularises the jump to the preload at contact.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..errors import ScenarioError

_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)


class CouplingEval(NamedTuple):
    """A law evaluated on n couplings (state arrays are (n_state, n), diagonal in the state)."""

    force: np.ndarray
    rate: np.ndarray
    dF_ds: np.ndarray
    dF_dsd: np.ndarray
    dF_dz: np.ndarray
    dg_ds: np.ndarray
    dg_dsd: np.ndarray
    dg_dz: np.ndarray
    power: np.ndarray


def _positive(key: str, value: float, allow_zero: bool = False) -> None:
    if not (np.isfinite(value) and (value >= 0 if allow_zero else value > 0)):
        raise ScenarioError(key, value, "must be a finite number " + (">= 0" if allow_zero else "> 0"))


def _ramp(c: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Smoothstep 3u^2 - 2u^3 (u = c / eps, clipped to [0, 1]) and its derivative in c."""
    u = np.clip(c / eps, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / eps


def _slack(s: np.ndarray, slack: float) -> tuple[np.ndarray, np.ndarray]:
    """Stroke beyond a total free play ``slack`` (centred on s = 0) and its sign (0 inside)."""
    half = 0.5 * slack
    sig = np.where(s > half, 1.0, np.where(s < -half, -1.0, 0.0))
    return sig * (np.abs(s) - half) * (sig != 0), sig


@dataclass(frozen=True)
class Characteristic:
    """A loading curve L(c) = F0 + (F1 - F0) (c / S)^p on 0 <= c <= S, continued by a solid
    stop of stiffness k_s beyond S; the unloading curve is U = (1 - absorbed) L on the stroke
    (the solid stop is elastic), so a full cycle 0 -> S -> 0 dissipates ``absorbed`` times the
    loading work. c is the element's compression (m), forces in N."""

    preload: float
    stroke: float
    end_force: float
    exponent: float = 2.0
    absorbed: float = 0.5
    solid_stiffness: float = 1.0e9
    name: str = "element"

    def __post_init__(self) -> None:
        _positive(f"{self.name}.preload", self.preload, allow_zero=True)
        _positive(f"{self.name}.stroke", self.stroke)
        _positive(f"{self.name}.exponent", self.exponent)
        _positive(f"{self.name}.solid_stiffness", self.solid_stiffness)
        if not (np.isfinite(self.end_force) and self.end_force >= self.preload and self.end_force > 0):
            raise ScenarioError(f"{self.name}.end_force", self.end_force, f"must be >= the preload {self.preload} N")
        if not 0.0 <= self.absorbed < 1.0:
            raise ScenarioError(f"{self.name}.absorbed", self.absorbed, "must be in [0, 1)")

    @classmethod
    def from_capacity(cls, capacity: float, stroke: float, preload: float, exponent: float = 2.0,
                      absorbed: float = 0.5, name: str = "element") -> Characteristic:
        """The curve whose loading work over the full stroke is ``capacity`` (J):
        F0 S + (F1 - F0) S / (p + 1) = capacity."""
        _positive(f"{name}.capacity", capacity)
        f1 = preload + (capacity - preload * stroke) * (exponent + 1.0) / stroke
        return cls(preload, stroke, f1, exponent, absorbed, name=name)

    @property
    def capacity(self) -> float:
        """Loading work over the full stroke, J."""
        return self.preload * self.stroke + (self.end_force - self.preload) * self.stroke / (self.exponent + 1.0)

    def _core(self, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = np.clip(c, 0.0, self.stroke) / self.stroke
        p, df = self.exponent, self.end_force - self.preload
        inside = (c > 0) & (c < self.stroke)
        d = np.where(inside, df * p * np.where(inside, u, 1.0) ** (p - 1.0) / self.stroke, 0.0)
        return self.preload + df * u**p, d

    def mean_and_half(self, c: np.ndarray) -> tuple[np.ndarray, ...]:
        """Backbone m = (L + U) / 2, friction H = (L - U) / 2 and their slopes."""
        core, dcore = self._core(c)
        solid = self.solid_stiffness * np.maximum(c - self.stroke, 0.0)
        dsolid = np.where(c > self.stroke, self.solid_stiffness, 0.0)
        k = 1.0 - 0.5 * self.absorbed
        return k * core + solid, k * dcore + dsolid, 0.5 * self.absorbed * core, 0.5 * self.absorbed * dcore

    def loading(self, c: np.ndarray) -> np.ndarray:
        """L(c), N."""
        m, _, h, _ = self.mean_and_half(np.asarray(c, float))
        return m + h

    def unloading(self, c: np.ndarray) -> np.ndarray:
        """U(c), N."""
        m, _, h, _ = self.mean_and_half(np.asarray(c, float))
        return m - h

    def scaled(self, in_series: int, in_parallel: int) -> Characteristic:
        """The curve of ``in_series`` identical elements in series, ``in_parallel`` such rows in
        parallel: stroke x in_series, forces x in_parallel."""
        return Characteristic(self.preload * in_parallel, self.stroke * in_series, self.end_force * in_parallel,
                              self.exponent, self.absorbed, self.solid_stiffness * in_parallel / in_series, self.name)


@dataclass(frozen=True)
class FrictionElement:
    """The hysteretic element of the module docstring on a ``Characteristic``, with viscous
    damping ``damping`` (N s/m) in parallel while engaged."""

    curve: Characteristic
    stick_stiffness: float = 2.0e8
    sharpness: float = 8.0
    ramp: float = 5.0e-4
    damping: float = 0.0

    def __post_init__(self) -> None:
        _positive(f"{self.curve.name}.stick_stiffness", self.stick_stiffness)
        _positive(f"{self.curve.name}.ramp", self.ramp)
        _positive(f"{self.curve.name}.damping", self.damping, allow_zero=True)
        if self.sharpness < 1.0:
            raise ScenarioError(f"{self.curve.name}.sharpness", self.sharpness, "must be >= 1")

    def evaluate(self, c: np.ndarray, cd: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, ...]:
        """Force F = rho (m + z) + rho b cd, dz/dt, and dF/dc, dF/dcd, dF/dz, dg/dc, dg/dcd,
        dg/dz, dissipated power."""
        rho, drho = _ramp(c, self.ramp)
        m, dm, h, dh = self.curve.mean_and_half(c)
        hf = np.maximum(h, 1e-9 * self.curve.end_force + 1e-3)
        q = rho * cd
        sq = np.where(q >= 0.0, 1.0, -1.0)
        u = sq * z / hf
        up = np.maximum(u, 0.0)
        n = self.sharpness
        phi, dphi = up**n, n * up ** (n - 1.0)
        kt, b = self.stick_stiffness, self.damping
        g = kt * q * (1.0 - phi)
        force = rho * (m + z) + b * rho * cd
        dF_dc = drho * (m + z) + rho * dm + b * drho * cd
        dh_eff = np.where(h >= hf, dh, 0.0)
        dg_dc = kt * drho * cd * (1.0 - phi) + kt * q * dphi * u * dh_eff / hf
        dg_dz = -kt * q * dphi * sq / hf
        power = z * q * phi + b * rho * cd * cd
        return force, g, dF_dc, b * rho, rho, dg_dc, kt * rho * (1.0 - phi), dg_dz, power

    def stored_energy(self, c: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Integral of rho m over [0, c] (Gauss-Legendre on the ramp, the stroke and beyond)
        plus the stick spring's z^2 / (2 k_t), J."""
        c = np.asarray(c, float)
        total = z * z / (2.0 * self.stick_stiffness)
        edges = (0.0, self.ramp, self.curve.stroke, np.inf)
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            hi = np.clip(c, a, b)
            half = 0.5 * (hi - a)
            x = a + half[..., None] * (1.0 + _GL_X)
            rho, _ = _ramp(x, self.ramp)
            m = self.curve.mean_and_half(x)[0]
            total = total + half * np.sum(_GL_W * rho * m, axis=-1)
        return total


def _eval(n: int, n_state: int, **kw) -> CouplingEval:
    zero = np.zeros((n_state, n))
    parts = {k: kw.get(k, zero if k.startswith("dg") or k in ("rate", "dF_dz") else np.zeros(n))
             for k in CouplingEval._fields}
    return CouplingEval(**parts)


@dataclass(frozen=True)
class LinearCoupling:
    """One spring k (N/m) and damper c (N s/m) beyond a total free play ``slack`` (m): F = 0
    inside the slack, F = k e + c sd rho(|e|) outside (e the stroke beyond the slack; rho a
    smoothstep over ``ramp`` that switches the damper on at contact; rho = 1 without slack)."""

    stiffness: float
    damping: float = 0.0
    slack: float = 0.0
    ramp: float = 1.0e-3
    n_state: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        _positive("train.coupling.stiffness", self.stiffness)
        _positive("train.coupling.damping", self.damping, allow_zero=True)
        _positive("train.coupling.slack", self.slack, allow_zero=True)
        _positive("train.coupling.ramp", self.ramp)

    def initial_state(self, n: int) -> np.ndarray:
        return np.zeros((0, n))

    def evaluate(self, s: np.ndarray, sd: np.ndarray, z: np.ndarray) -> CouplingEval:
        k, c = self.stiffness, self.damping
        if self.slack == 0.0:  # no kink: F = k s + c sd (the general lines with e = s, rho = 1, sig = 1)
            n, zero = len(s), np.zeros((0, len(s)))
            return CouplingEval(k * s + c * sd, zero, np.full(n, float(k)), np.full(n, float(c)), zero, zero,
                                zero, zero, c * sd * sd)
        e, sig = _slack(s, self.slack)
        rho, drho = _ramp(np.abs(e), self.ramp)
        return _eval(len(s), 0, force=k * e + c * rho * sd, dF_ds=k * sig * sig + c * sd * drho * sig,
                     dF_dsd=c * rho, power=c * rho * sd * sd)

    def stored_energy(self, s: np.ndarray, z: np.ndarray) -> np.ndarray:
        e, _ = _slack(s, self.slack)
        return 0.5 * self.stiffness * e * e


# Buffers: EN 15551 (formerly UIC 526-1) sorts wagon buffers of 105 mm stroke into categories by
# the energy one buffer takes up over its stroke; the minimum capacities used here are 30, 50 and
# 70 kJ for A, B and C (see docs/train.md for what was and was not verified). Preload, curve shape
# and the absorbed fraction are assumptions of these presets, not values of the standard.
BUFFER_CAPACITY_J = {"A": 30.0e3, "B": 50.0e3, "C": 70.0e3}


def buffer_category(category: str, preload: float = 30.0e3, exponent: float = 2.0,
                    absorbed: float = 0.5) -> Characteristic:
    """One side buffer of EN 15551 category A, B or C: stroke 0.105 m, loading work over the
    stroke = the category's capacity."""
    if category not in BUFFER_CAPACITY_J:
        raise ScenarioError("train.coupling.buffer_category", category, f"must be one of {sorted(BUFFER_CAPACITY_J)}")
    return Characteristic.from_capacity(BUFFER_CAPACITY_J[category], 0.105, preload, exponent, absorbed,
                                        name="train.coupling.buffer")


def _find_preset(element: FrictionElement, force: float) -> float:
    """Compression c0 at which the element's backbone rho m equals ``force`` (z = 0)."""
    from scipy.optimize import brentq

    def f(c):
        return float(element.evaluate(np.array([c]), np.zeros(1), np.zeros(1))[0][0]) - force

    hi = element.curve.stroke
    if f(hi) < 0:
        raise ScenarioError("train.coupling.pretension", force,
                            "exceeds the buffers' or the draw gear's force at full stroke")
    return brentq(f, 0.0, hi, xtol=1e-12)


def _stack(n: int, parts: list[tuple[np.ndarray, ...]], signs: list[float]) -> CouplingEval:
    """Sum of elements acting on the coupling with dc/ds = sign (one state each)."""
    f = sum(sg * p[0] for p, sg in zip(parts, signs, strict=True))
    return CouplingEval(
        force=f, rate=np.array([p[1] for p in parts]),
        dF_ds=sum(p[2] for p in parts), dF_dsd=sum(p[3] for p in parts),
        dF_dz=np.array([sg * p[4] for p, sg in zip(parts, signs, strict=True)]),
        dg_ds=np.array([sg * p[5] for p, sg in zip(parts, signs, strict=True)]),
        dg_dsd=np.array([sg * p[6] for p, sg in zip(parts, signs, strict=True)]),
        dg_dz=np.array([p[7] for p in parts]), power=sum(p[8] for p in parts))


@dataclass(frozen=True)
class ScrewCoupling:
    """UIC screw coupling with two side buffers per vehicle end.

    Buffers: the two buffer pairs (left, right) act in parallel, the two buffers of a pair in
    series: ``buffer`` is one buffer's curve. Draw gear: ``draw`` is the curve of the whole
    tension path (two draw gears and the screw coupling in series). Tightened with
    ``pretension`` T0 (N), the buffers are pre-compressed by c0 and the draw gear stretched by
    d0 with B(c0) = T(d0) = T0, so at s = 0 both work in parallel; loose (``gap`` g > 0, then
    T0 = 0), the buffers touch at s = -g/2 and the draw gear is taut at s = +g/2.
    F = T(d) - B(c_b), d = d0 + s (or s - g/2), c_b = c0 - s (or -s - g/2). States: the stick
    forces of the buffer and of the draw-gear elements (N)."""

    buffer: Characteristic = field(default_factory=lambda: buffer_category("A"))
    draw: Characteristic = field(default_factory=lambda: Characteristic(
        20.0e3, 0.06, 20.0e3 + 6.0e6 * 0.06, exponent=1.0, absorbed=0.3, name="train.coupling.draw"))
    pretension: float = 0.0
    gap: float = 0.0
    stick_stiffness: float = 2.0e8
    damping: float = 0.0
    n_state: int = field(default=2, init=False)

    def __post_init__(self) -> None:
        _positive("train.coupling.pretension", self.pretension, allow_zero=True)
        _positive("train.coupling.gap", self.gap, allow_zero=True)
        if self.pretension > 0 and self.gap > 0:
            raise ScenarioError("train.coupling.gap", self.gap, "must be 0 when the coupling is pre-tensioned")
        buffers = FrictionElement(self.buffer.scaled(2, 2), self.stick_stiffness, damping=self.damping)
        draw = FrictionElement(self.draw, self.stick_stiffness, damping=self.damping)
        object.__setattr__(self, "_buffers", buffers)
        object.__setattr__(self, "_draw", draw)
        c0 = _find_preset(buffers, self.pretension) if self.pretension > 0 else -0.5 * self.gap
        d0 = _find_preset(draw, self.pretension) if self.pretension > 0 else -0.5 * self.gap
        object.__setattr__(self, "_c0", c0)
        object.__setattr__(self, "_d0", d0)

    def initial_state(self, n: int) -> np.ndarray:
        return np.zeros((2, n))

    def evaluate(self, s: np.ndarray, sd: np.ndarray, z: np.ndarray) -> CouplingEval:
        buf = self._buffers.evaluate(self._c0 - s, -sd, z[0])
        drw = self._draw.evaluate(self._d0 + s, sd, z[1])
        return _stack(len(s), [buf, drw], [-1.0, 1.0])

    def stored_energy(self, s: np.ndarray, z: np.ndarray) -> np.ndarray:
        return self._buffers.stored_energy(self._c0 - s, z[0]) + self._draw.stored_energy(self._d0 + s, z[1])


@dataclass(frozen=True)
class KnuckleCoupler:
    """AAR knuckle coupler with a friction draft gear at each vehicle end (two in series per
    coupling), behind a total slack ``slack`` (m). Beyond the slack the stroke e compresses the
    draft gears in both directions (the yoke turns tension into compression):
    F = sign(e) G(|e|), G the hysteretic element of two ``draft_gear`` curves in series. One
    state: the stick force of the draft-gear element (N)."""

    draft_gear: Characteristic = field(default_factory=lambda: Characteristic(
        50.0e3, 0.0825, 2.0e6, exponent=3.0, absorbed=0.7, name="train.coupling.draft_gear"))
    slack: float = 0.025
    stick_stiffness: float = 2.0e8
    damping: float = 0.0
    n_state: int = field(default=1, init=False)

    def __post_init__(self) -> None:
        _positive("train.coupling.slack", self.slack, allow_zero=True)
        gear = FrictionElement(self.draft_gear.scaled(2, 1), self.stick_stiffness, damping=self.damping)
        object.__setattr__(self, "_gear", gear)

    def initial_state(self, n: int) -> np.ndarray:
        return np.zeros((1, n))

    def evaluate(self, s: np.ndarray, sd: np.ndarray, z: np.ndarray) -> CouplingEval:
        e, sig = _slack(s, self.slack)
        f, g, fc, fcd, fz, gc, gcd, gz, p = self._gear.evaluate(np.abs(e), sig * sd, z[0])
        return CouplingEval(sig * f, g[None], fc * sig * sig, fcd * sig * sig, (sig * fz)[None],
                            (gc * sig)[None], (gcd * sig)[None], gz[None], p)

    def stored_energy(self, s: np.ndarray, z: np.ndarray) -> np.ndarray:
        e, _ = _slack(s, self.slack)
        return self._gear.stored_energy(np.abs(e), z[0])


CouplingLaw = LinearCoupling | ScrewCoupling | KnuckleCoupler
