"""The track under a vehicle, one object for the wagon, its kernels, the tank kinematics and the
train (docs/model.md, "Gradient and running resistance"; docs/train.md, "A gradient profile").

A ``Track`` is the gradient against distance along the track as seen from a vehicle's start:
either constant (``gradient``, per mille) or a profile of points (distance m, gradient per
mille), linear between them and held beyond the ends, with the running resistance
A + B v + C v^2 of a vehicle on it. The gradient angle is gamma = atan(i / 1000), positive
uphill in the running direction. Curvature and cant will be further columns here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Track:
    """Gradient (per mille, constant or ``profile`` (2, K): distance m, gradient per mille) and
    running resistance (A N, B N s/m, C N s^2/m^2)."""

    gradient: float = 0.0
    profile: np.ndarray = field(default_factory=lambda: np.zeros((2, 0)))
    resistance: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @classmethod
    def of(cls, track) -> Track:
        """The track of a [track] record (attributes ``gradient``, ``profile``, ``resistance_a``
        .. ``_c``; duck-typed), a ``Track`` as it is, or level track without resistance (None)."""
        if track is None or isinstance(track, Track):
            return track or cls()
        prof = getattr(track, "profile", None)
        arr = np.ascontiguousarray(np.asarray(prof, float).T) if prof else np.zeros((2, 0))
        return cls(float(track.gradient), arr,
                   (float(track.resistance_a), float(track.resistance_b), float(track.resistance_c)))

    @property
    def has_profile(self) -> bool:
        return bool(self.profile.shape[1])

    @property
    def angle(self) -> float:
        """The constant gradient's angle, rad."""
        return math.atan(self.gradient / 1000.0)

    def angle_at(self, x: float) -> float:
        """Gradient angle (rad) at distance x (m from the start)."""
        if not self.has_profile:
            return self.angle
        return math.atan(float(np.interp(x, self.profile[0], self.profile[1])) / 1000.0)

    def angles(self, x: np.ndarray) -> np.ndarray:
        """Gradient angles (rad) at distances x (m), vectorised."""
        if not self.has_profile:
            return np.full(np.shape(x), self.angle)
        return np.arctan(np.interp(x, self.profile[0], self.profile[1]) / 1000.0)

    def steepest(self) -> float:
        """The constant gradient, or the steepest point of the profile, per mille."""
        if self.has_profile:
            g = self.profile[1]
            return float(g[np.argmax(np.abs(g))])
        return self.gradient

    def shifted(self, offset: float) -> Track:
        """The same track seen from ``offset`` m behind this one's start (a vehicle further back
        in a train): the profile's distances + offset."""
        if not self.has_profile or offset == 0.0:
            return self
        prof = self.profile.copy()
        prof[0] = prof[0] + offset
        return Track(self.gradient, prof, self.resistance)
