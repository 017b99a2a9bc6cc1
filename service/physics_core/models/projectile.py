"""Closed-form ballistics: time of flight and launch angles without a magic constant.

Two exact models, no integration: ``no_drag()`` (the parabola) and ``with_linear_drag(k)``
(``dv/dt = -k v - g z``, k in 1/s). Angles are elevations above horizontal in radians; heights are
metres relative to the launch point; distances are horizontal metres.

Stated limits: quadratic drag and spin (Magnus lift) are deliberately absent. Neither has a closed
form and both need coefficients you can only get by measuring, at which point a measured table is
the better model. Use this for timing and clearance, not to replace a characterisation sweep.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from physics_core.core.numerics import java_format
from physics_core.core.types import GRAVITY_MPS2

__all__ = ["NEGLIGIBLE_DRAG_PER_S", "LaunchAngles", "NoClosedFormError", "ProjectileModel"]

#: Below this drag coefficient (1/s) every method takes the exact no-drag path: the drag
#: formulas lose precision as k -> 0.
NEGLIGIBLE_DRAG_PER_S = 1e-3
_MIN_HORIZONTAL_SPEED_MPS = 1e-9
_MAX_RANGE_TIE_RAD = 1e-6


class NoClosedFormError(Exception):
    """The question has no closed-form answer under this model (launch angles with drag)."""


class LaunchAngles(NamedTuple):
    """The two elevations (radians) that reach a target: the flat one is less sensitive to speed
    error, the lobbed one drops in more steeply."""

    flat_rad: float
    lobbed_rad: float

    @property
    def at_max_range(self) -> bool:
        """True when the two solutions meet: the target is at the edge of what is reachable."""
        return abs(self.flat_rad - self.lobbed_rad) < _MAX_RANGE_TIE_RAD


class ProjectileModel:
    """A point projectile with no drag or with linear drag, answered in closed form."""

    def __init__(self, drag_per_s: float) -> None:
        if not (drag_per_s >= 0.0) or math.isinf(drag_per_s):
            raise ValueError(
                f"ProjectileModel.drag_per_s: must be a finite number >= 0 (1/s), got {drag_per_s!r}"
            )
        self.drag_per_s = float(drag_per_s)

    @staticmethod
    def no_drag() -> ProjectileModel:
        return ProjectileModel(0.0)

    @staticmethod
    def with_linear_drag(drag_per_s: float) -> ProjectileModel:
        """``dv/dt = -k v - g z``; k (1/s) below 1e-3 behaves exactly as no drag."""
        return ProjectileModel(drag_per_s)

    def has_drag(self) -> bool:
        return self.drag_per_s >= NEGLIGIBLE_DRAG_PER_S

    def time_of_flight_s(self, distance_m: float, speed_mps: float, elevation_rad: float) -> float | None:
        """Seconds to cover ``distance_m`` horizontally; None when the shot never gets there
        (no speed, vertical or backwards, or past the drag-limited reach ``vx / k``)."""
        if distance_m <= 0.0:
            return 0.0
        if not (speed_mps > 0.0):
            return None
        vx = speed_mps * math.cos(elevation_rad)
        if vx <= _MIN_HORIZONTAL_SPEED_MPS:
            return None
        if not self.has_drag():
            return distance_m / vx
        k = self.drag_per_s
        if distance_m >= vx / k:
            return None
        return -math.log(1.0 - distance_m * k / vx) / k

    def height_at_time_m(self, time_s: float, speed_mps: float, elevation_rad: float) -> float:
        """Height above the launch point after ``time_s`` seconds (negative times count as 0)."""
        t = max(0.0, time_s)
        vy = speed_mps * math.sin(elevation_rad)
        if not self.has_drag():
            return vy * t - 0.5 * GRAVITY_MPS2 * t * t
        k = self.drag_per_s
        return (vy + GRAVITY_MPS2 / k) * (1.0 - math.exp(-k * t)) / k - GRAVITY_MPS2 * t / k

    def height_at_distance_m(self, distance_m: float, speed_mps: float, elevation_rad: float) -> float | None:
        """Height when the shot has covered ``distance_m``; None if it never gets there."""
        t = self.time_of_flight_s(distance_m, speed_mps, elevation_rad)
        if t is None:
            return None
        return self.height_at_time_m(t, speed_mps, elevation_rad)

    def _require_no_drag(self, what: str) -> None:
        if self.has_drag():
            raise NoClosedFormError(
                f"ProjectileModel.{what}: no closed form with linear drag "
                f"(k={java_format(self.drag_per_s, 3)} /s); use no_drag() or a measured table"
            )

    def launch_angles_for(self, distance_m: float, height_m: float, speed_mps: float) -> LaunchAngles | None:
        """The flat and lobbed elevations that put the shot at ``height_m`` after ``distance_m``
        (no drag only); None when the target is out of reach."""
        self._require_no_drag("launch_angles_for")
        if not (speed_mps > 0.0) or distance_m <= 0.0:
            return None
        g = GRAVITY_MPS2
        v2 = speed_mps * speed_mps
        disc = v2 * v2 - g * (g * distance_m * distance_m + 2.0 * height_m * v2)
        if disc < 0.0:
            return None
        root = math.sqrt(disc)
        return LaunchAngles(
            math.atan((v2 - root) / (g * distance_m)), math.atan((v2 + root) / (g * distance_m))
        )

    def max_range_m(self, height_m: float, speed_mps: float) -> float | None:
        """The farthest horizontal distance at which a target ``height_m`` up is reachable
        (no drag only); None when no elevation gets that high."""
        self._require_no_drag("max_range_m")
        if not (speed_mps > 0.0):
            return None
        v2 = speed_mps * speed_mps
        inner = v2 * v2 - 2.0 * GRAVITY_MPS2 * height_m * v2
        if inner < 0.0:
            return None
        return math.sqrt(inner) / GRAVITY_MPS2

    def apex_height_m(self, speed_mps: float, elevation_rad: float) -> float:
        """The highest point above the launch (0 for a shot aimed level or down)."""
        vy = speed_mps * math.sin(elevation_rad)
        if vy <= 0.0:
            return 0.0
        if not self.has_drag():
            return vy * vy / (2.0 * GRAVITY_MPS2)
        k = self.drag_per_s
        t_apex = math.log(1.0 + k * vy / GRAVITY_MPS2) / k
        return self.height_at_time_m(t_apex, speed_mps, elevation_rad)

    def describe(self) -> str:
        if self.has_drag():
            return f"ProjectileModel[linear drag k={java_format(self.drag_per_s, 3)} /s]"
        return "ProjectileModel[no drag]"
