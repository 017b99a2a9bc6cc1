"""Stability from the live centre of mass: zero-moment point, tip margin, limits and wheel loads.

Gravity plus the robot's own acceleration give a resultant; where it meets the carpet is the ZMP,
``zmp = (cx, cy) - (cz / g) (ax, ay)``. Inside the wheel rectangle every wheel carries load; at its
edge the inside wheels have unloaded. With the centre of mass centred and fixed this is exactly
``DrivetrainModel.max_tipping_acceleration_mps2()``. Accelerations are robot frame, m/s^2, as
``(ax, ay)`` tuples; ``None`` means zero.
"""

from __future__ import annotations

import math
from typing import Sequence

from physics_core.core.numerics import clamp, java_format
from physics_core.core.types import GRAVITY_MPS2
from physics_core.models.mass_tree import ArticulatedRobotModel
from physics_core.models.robot import RobotModel

__all__ = ["StabilityModel", "to_robot_frame"]

_ZERO_DIRECTION = 1e-9
_ZERO_HEIGHT_M = 1e-9
_AXIS_EPSILON = 1e-12
_AXIS_DIRECTIONS = ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0))


def to_robot_frame(field_vector: Sequence[float] | None, heading_rad: float) -> tuple[float, float]:
    """Rotate a field-frame 2-vector into the robot frame (by minus the heading); None -> zero."""
    if field_vector is None:
        return (0.0, 0.0)
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    x, y = field_vector[0], field_vector[1]
    return (c * x + s * y, -s * x + c * y)


def _ray_to_edge(ox: float, oy: float, dx: float, dy: float, a: float, b: float) -> float:
    """Distance from (ox, oy) along unit (dx, dy) to the edge of the rectangle |x|<=a, |y|<=b;
    -1 when the origin is already outside."""
    if abs(ox) > a or abs(oy) > b:
        return -1.0
    t = math.inf
    if abs(dx) >= _AXIS_EPSILON:
        t = min(t, ((a if dx > 0.0 else -a) - ox) / dx)
    if abs(dy) >= _AXIS_EPSILON:
        t = min(t, ((b if dy > 0.0 else -b) - oy) / dy)
    return t


class StabilityModel:
    """ZMP, tip margin, direction-dependent tipping limits and bilinear wheel loads.

    Every call reads the tree's live centre of mass as of its last ``update()``.
    """

    def __init__(self, tree: ArticulatedRobotModel | None) -> None:
        if tree is None:
            raise ValueError("StabilityModel.tree: an ArticulatedRobotModel is required, got None")
        self.tree = tree
        self._half_length_m = tree.chassis.wheelbase_m / 2.0
        self._half_width_m = tree.chassis.track_width_m / 2.0
        self._weight_n = tree.total_mass_kg() * GRAVITY_MPS2

    @staticmethod
    def of_chassis_only(robot: RobotModel) -> StabilityModel:
        return StabilityModel(ArticulatedRobotModel.of_chassis_only(robot))

    def half_length_m(self) -> float:
        """Half the wheelbase: the support rectangle's extent along x."""
        return self._half_length_m

    def half_width_m(self) -> float:
        """Half the track width: the support rectangle's extent along y."""
        return self._half_width_m

    def zero_moment_point(self, acceleration_mps2: Sequence[float] | None = None) -> tuple[float, float]:
        """Where the resultant of gravity and the robot's acceleration meets the carpet (robot
        frame, m). Accelerating forward moves it backward."""
        cx, cy, cz = self.tree.center_of_mass_m()
        if acceleration_mps2 is None:
            return (cx, cy)
        lever = cz / GRAVITY_MPS2
        return (cx - lever * acceleration_mps2[0], cy - lever * acceleration_mps2[1])

    def tip_margin_m(self, acceleration_mps2: Sequence[float] | None = None) -> float:
        """Distance from the ZMP to the nearest support edge: positive = planted with that much
        room, 0 = inside wheels just unloaded, negative = past tipping."""
        zx, zy = self.zero_moment_point(acceleration_mps2)
        return min(self._half_length_m - abs(zx), self._half_width_m - abs(zy))

    def tip_margin_field_m(self, field_acceleration_mps2: Sequence[float] | None, heading_rad: float) -> float:
        """The tip margin for a field-frame acceleration at a heading (radians)."""
        return self.tip_margin_m(to_robot_frame(field_acceleration_mps2, heading_rad))

    def is_tipping(self, acceleration_mps2: Sequence[float] | None = None) -> bool:
        return self.tip_margin_m(acceleration_mps2) <= 0.0

    def max_acceleration_mps2(self, direction: Sequence[float] | None) -> float:
        """The hardest acceleration along ``direction`` (robot frame; magnitude ignored) that keeps
        every wheel loaded: 0 for no direction or a CoM outside the footprint, inf for a CoM on
        the carpet."""
        if direction is None:
            return 0.0
        dx, dy = direction[0], direction[1]
        norm = math.hypot(dx, dy)
        if not (norm >= _ZERO_DIRECTION):
            return 0.0
        cx, cy, cz = self.tree.center_of_mass_m()
        if cz <= _ZERO_HEIGHT_M:
            return math.inf
        # The ZMP moves against the acceleration, so it runs from the CoM along -direction.
        distance = _ray_to_edge(cx, cy, -dx / norm, -dy / norm, self._half_length_m, self._half_width_m)
        if distance <= 0.0:
            return 0.0
        return distance * GRAVITY_MPS2 / cz

    def worst_case_acceleration_mps2(self) -> float:
        """The lowest tipping limit over all directions (the four axis directions realise it for
        a point inside a rectangle).

        Twice a frame on the daemon's loop, so a finite centre of mass takes the closed form of the
        four axis rays: the same floats as ``min`` over ``max_acceleration_mps2`` (each ray's
        distance is exactly ``a -/+ cx`` or ``b -/+ cy``, and scaling by g / cz keeps the order)."""
        cx, cy, cz = self.tree.center_of_mass_m()
        if not (math.isfinite(cx) and math.isfinite(cy) and math.isfinite(cz)):
            return min(self.max_acceleration_mps2(d) for d in _AXIS_DIRECTIONS)
        if cz <= _ZERO_HEIGHT_M:
            return math.inf
        a, b = self._half_length_m, self._half_width_m
        if abs(cx) > a or abs(cy) > b:
            return 0.0
        distance = min(a + cx, a - cx, b + cy, b - cy)
        if distance <= 0.0:
            return 0.0
        return distance * GRAVITY_MPS2 / cz

    def wheel_loads_n(self, acceleration_mps2: Sequence[float] | None = None) -> tuple[float, float, float, float]:
        """Normal load on each wheel (FL, FR, BL, BR), N, by the bilinear split of the weight
        about the ZMP; a lifted wheel reads 0 (so the sum is then no longer the weight)."""
        return self._loads_about(*self.zero_moment_point(acceleration_mps2))

    def tip_margin_and_wheel_loads(
        self, acceleration_mps2: Sequence[float] | None = None
    ) -> tuple[float, tuple[float, float, float, float]]:
        """``(tip_margin_m(a), wheel_loads_n(a))`` from one zero-moment point: the mass tree
        publishes both every frame."""
        zx, zy = self.zero_moment_point(acceleration_mps2)
        return min(self._half_length_m - abs(zx), self._half_width_m - abs(zy)), self._loads_about(zx, zy)

    def _loads_about(self, zx: float, zy: float) -> tuple[float, float, float, float]:
        px = zx / self._half_length_m if self._half_length_m > 0.0 else 0.0
        py = zy / self._half_width_m if self._half_width_m > 0.0 else 0.0
        quarter = self._weight_n / 4.0
        return (
            max(0.0, quarter * (1.0 + px) * (1.0 + py)),
            max(0.0, quarter * (1.0 + px) * (1.0 - py)),
            max(0.0, quarter * (1.0 - px) * (1.0 + py)),
            max(0.0, quarter * (1.0 - px) * (1.0 - py)),
        )

    def load_balance(self, acceleration_mps2: Sequence[float] | None = None) -> float:
        """The lightest wheel's share of an even quarter: 1 = perfectly even, 0 = a wheel is off."""
        loads = self.wheel_loads_n(acceleration_mps2)
        return clamp(min(loads) / (self._weight_n / 4.0), 0.0, 1.0)

    def describe(self) -> str:
        return (
            f"StabilityModel[CoM h={java_format(self.tree.center_of_mass_height_m(), 3)} m, "
            f"worst-case tip limit {java_format(self.worst_case_acceleration_mps2(), 1)} m/s^2, "
            f"margin at rest {java_format(self.tip_margin_m(None), 3)} m]"
        )
