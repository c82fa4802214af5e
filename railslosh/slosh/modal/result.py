"""Results of the modal analysis: :class:`Mode`, :class:`ModalResult`, :func:`modes_table`."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Mode:
    """One sloshing mode as an equivalent spring-mass (tank frame, z down).

    frequency_hz: natural frequency; lam: omega^2/g, 1/m; modal_mass_kg: m_n;
    height_m: height of the mass above the lowest point of the tank; z_m: its tank-frame z
    (down); offset_m: its other horizontal coordinate (y for a longitudinal mode, x for a
    transverse one); wall_factor: int_wall |grad_t phi|^2 dS / int_V |grad phi|^2 dV, 1/m
    (see :meth:`damping_ratio`); converged: the Lanczos residual met its tolerance.
    """

    frequency_hz: float
    modal_mass_kg: float
    height_m: float
    z_m: float
    offset_m: float
    lam: float
    wall_factor: float
    converged: bool = True

    @property
    def omega(self) -> float:
        """Angular frequency, rad/s."""
        return 2.0 * math.pi * self.frequency_hz

    def damping_ratio(self, kinematic_viscosity: float) -> float:
        """Laminar wall boundary-layer damping ratio zeta = 1/2 sqrt(nu/(2 omega)) * wall_factor."""
        return 0.5 * math.sqrt(kinematic_viscosity / (2.0 * self.omega)) * self.wall_factor


@dataclass
class ModalResult:
    """Sloshing modes for longitudinal (x) and transverse (y) excitation.

    ``fixed_mass_kg`` / ``fixed_height_m`` belong to the longitudinal model
    (``fixed_mass_transverse_kg`` / ``fixed_height_transverse_m`` to the transverse one):
    m_0 = m - sum m_n over the modes listed, at the height giving the exact static moment.
    ``surface_moment[direction]``: int_S (e.r - mean)^2 dS of the free surface, m^4 (the
    static tilt moment of linear theory; sum over all modes of m_n / (rho lam_n)).
    ``surface_reach[direction]``: per compartment (rear to front), the largest distance from a
    surface point to its liquid volume's surface mean, m: a tilt of slope s rises s times it.
    """

    fill: float
    density: float
    gravity: float
    liquid_mass_kg: float
    level_z: float
    depth_m: float
    centroid: np.ndarray
    bottom_z: float
    longitudinal: list[Mode]
    transverse: list[Mode]
    grid_shape: tuple[int, int, int]
    unknowns: int
    surface_moment: dict[str, float] = field(default_factory=dict)
    surface_reach: dict[str, list[float]] = field(default_factory=dict)
    extra: dict[str, float] = field(default_factory=dict)

    def _fixed(self, modes: list[Mode]) -> tuple[float, float]:
        m0 = self.liquid_mass_kg - sum(md.modal_mass_kg for md in modes)
        zc = float(self.centroid[2])
        z0 = (self.liquid_mass_kg * zc - sum(md.modal_mass_kg * md.z_m for md in modes)) / m0
        return m0, self.bottom_z - z0

    @property
    def fixed_mass_kg(self) -> float:
        return self._fixed(self.longitudinal)[0]

    @property
    def fixed_height_m(self) -> float:
        return self._fixed(self.longitudinal)[1]

    @property
    def fixed_mass_transverse_kg(self) -> float:
        return self._fixed(self.transverse)[0]

    @property
    def fixed_height_transverse_m(self) -> float:
        return self._fixed(self.transverse)[1]

    def modes(self, direction: str) -> list[Mode]:
        """'longitudinal' / 'x' or 'transverse' / 'y'."""
        if direction in ("longitudinal", "x"):
            return self.longitudinal
        if direction in ("transverse", "y"):
            return self.transverse
        raise ValueError(f"direction {direction!r}: expected 'longitudinal' or 'transverse'")

    def to_dict(self) -> dict:
        def mlist(ms: list[Mode]) -> list[dict]:
            return [
                {
                    "frequency_hz": m.frequency_hz,
                    "modal_mass_kg": m.modal_mass_kg,
                    "height_m": m.height_m,
                    "z_m": m.z_m,
                    "offset_m": m.offset_m,
                    "wall_factor_per_m": m.wall_factor,
                }
                for m in ms
            ]

        return {
            "liquid_mass_kg": self.liquid_mass_kg,
            "fill": self.fill,
            "depth_m": self.depth_m,
            "longitudinal": mlist(self.longitudinal),
            "transverse": mlist(self.transverse),
            "fixed": {
                "longitudinal": {"mass_kg": self.fixed_mass_kg, "height_m": self.fixed_height_m},
                "transverse": {
                    "mass_kg": self.fixed_mass_transverse_kg,
                    "height_m": self.fixed_height_transverse_m,
                },
            },
            "grid": {"shape": list(self.grid_shape), "unknowns": self.unknowns},
        }

    def to_json(self, indent: int | None = 2) -> str:
        """JSON: liquid_mass_kg, fill, longitudinal / transverse lists of
        {frequency_hz, modal_mass_kg, height_m, ...}, fixed masses, grid."""
        return json.dumps(self.to_dict(), indent=indent)


def modes_table(result: ModalResult) -> str:
    """Plain-text table of the modes (what ``railslosh modes`` prints)."""
    lines = [
        f"liquid mass {result.liquid_mass_kg:.1f} kg, fill {result.fill:.3f}, "
        f"depth {result.depth_m:.4f} m, grid {result.grid_shape} ({result.unknowns} unknowns)",
    ]
    for name in ("longitudinal", "transverse"):
        modes = result.modes(name)
        m0, h0 = result._fixed(modes)
        lines.append("")
        lines.append(f"{name} (excitation along {'x' if name == 'longitudinal' else 'y'}):")
        head = f"  {'n':>2}  {'f [Hz]':>10}  {'m_n [kg]':>12}  {'m_n/m':>7}  {'height [m]':>10}"
        lines.append(head)
        for i, md in enumerate(modes, 1):
            lines.append(
                f"  {i:>2}  {md.frequency_hz:10.5f}  {md.modal_mass_kg:12.2f}  "
                f"{md.modal_mass_kg / result.liquid_mass_kg:7.4f}  {md.height_m:10.4f}"
            )
        lines.append(
            f"  fixed      {'':10}  {m0:12.2f}  {m0 / result.liquid_mass_kg:7.4f}  {h0:10.4f}"
        )
    lines.append("")
    lines.append("heights above the lowest point of the tank; fixed mass = m - sum m_n")
    return "\n".join(lines)
