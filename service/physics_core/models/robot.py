"""The static chassis facts and the closed-form limits that follow from them."""

from __future__ import annotations

import math
from dataclasses import dataclass

from physics_core.core.numerics import clamp, java_format
from physics_core.core.types import GRAVITY_MPS2, Vector2
from physics_core.errors import ConfigurationError

INCH_M = 0.0254
POUND_KG = 0.453592


def estimate_moment_of_inertia(mass_kg: float, track_m: float, wheelbase_m: float) -> float:
    """Yaw inertia of a uniform slab, the reference's fallback when none is measured."""
    return mass_kg * (track_m * track_m + wheelbase_m * wheelbase_m) / 12.0


def _check_positive(name: str, value: float, hint: str) -> None:
    if value != value:
        raise ConfigurationError(f"{name} is required - {hint}")
    if not (value > 0.0) or math.isinf(value):
        raise ConfigurationError(
            f"{name} must be a positive, finite number (got {value}) - {hint}"
        )


@dataclass(frozen=True, slots=True)
class RobotModel:
    """Mass, footprint, wheel radius, centre-of-mass height and friction, as measured in the pit.

    Mass barely matters (it cancels out of the traction limit); friction and CoM height do.
    """

    mass_kg: float
    track_width_m: float = 0.6
    wheelbase_m: float = 0.6
    wheel_radius_m: float = 2.0 * INCH_M
    com_height_m: float = 0.20
    friction_coefficient: float = 0.9
    moment_of_inertia_kg_m2: float = 0.0

    def __post_init__(self) -> None:
        _check_positive("massKg", self.mass_kg, "weigh the robot with battery and bumpers")
        _check_positive("trackWidth", self.track_width_m, "measure between contact patches")
        _check_positive("wheelBase", self.wheelbase_m, "measure between contact patches")
        _check_positive("wheelRadius", self.wheel_radius_m, "measure the tread, or use 2 in")
        _check_positive(
            "centerOfMassHeight", self.com_height_m, "measure it, or use a quarter of robot height"
        )
        _check_positive(
            "coefficientOfFriction", self.friction_coefficient, "0.9 is a conservative default"
        )
        if not (self.moment_of_inertia_kg_m2 > 0.0) or math.isinf(self.moment_of_inertia_kg_m2):
            object.__setattr__(
                self,
                "moment_of_inertia_kg_m2",
                estimate_moment_of_inertia(self.mass_kg, self.track_width_m, self.wheelbase_m),
            )

    @property
    def tipping_half_width_m(self) -> float:
        return min(self.track_width_m, self.wheelbase_m) / 2.0

    def describe(self) -> str:
        return (
            f"RobotModel[{java_format(self.mass_kg, 1)} kg, "
            f"{java_format(self.track_width_m, 2)}x{java_format(self.wheelbase_m, 2)} m, "
            f"wheel r={java_format(self.wheel_radius_m, 3)} m, "
            f"CoM h={java_format(self.com_height_m, 2)} m, "
            f"mu={java_format(self.friction_coefficient, 2)}, "
            f"I={java_format(self.moment_of_inertia_kg_m2, 2)} kg*m^2]"
        )


class DrivetrainModel:
    """Traction and tipping limits, stopping distance and the speed that still stops in time."""

    def __init__(self, robot: RobotModel) -> None:
        if robot is None:
            raise ValueError("DrivetrainModel.robot: a RobotModel is required, got None")
        self.robot = robot
        self._traction_mps2 = robot.friction_coefficient * GRAVITY_MPS2
        self._tipping_mps2 = GRAVITY_MPS2 * robot.tipping_half_width_m / robot.com_height_m

    def max_traction_acceleration_mps2(self) -> float:
        return self._traction_mps2

    def max_traction_force_n(self) -> float:
        return self.robot.friction_coefficient * self.robot.mass_kg * GRAVITY_MPS2

    def max_tipping_acceleration_mps2(self) -> float:
        return self._tipping_mps2

    def is_tipping_limited(self) -> bool:
        return self._tipping_mps2 < self._traction_mps2

    def max_safe_acceleration_mps2(self, fraction: float = 1.0) -> float:
        return min(self._traction_mps2, self._tipping_mps2) * clamp(fraction, 0.0, 1.0)

    def stopping_distance_m(self, speed_mps: float, fraction: float = 1.0) -> float:
        deceleration = self.max_safe_acceleration_mps2(fraction)
        if not (deceleration > 0.0):
            return math.inf
        return speed_mps * speed_mps / (2.0 * deceleration)

    def max_speed_for_stopping_distance(self, distance_m: float) -> float:
        if not (distance_m > 0.0):
            return 0.0
        return math.sqrt(2.0 * self.max_safe_acceleration_mps2() * distance_m)

    def traction_usage(self, acceleration_mps2: Vector2 | None) -> float:
        if acceleration_mps2 is None:
            return 0.0
        return math.hypot(acceleration_mps2[0], acceleration_mps2[1]) / self._traction_mps2

    def tipping_usage(self, acceleration_mps2: Vector2 | None) -> float:
        if acceleration_mps2 is None:
            return 0.0
        return math.hypot(acceleration_mps2[0], acceleration_mps2[1]) / self._tipping_mps2

    def max_angular_acceleration_rad_per_s2(self) -> float:
        lever_m = math.hypot(self.robot.wheelbase_m / 2.0, self.robot.track_width_m / 2.0)
        return self.max_traction_force_n() * lever_m / self.robot.moment_of_inertia_kg_m2

    def wheel_force_from_torque_n(self, torque_nm: float, wheel_count: int) -> float:
        if wheel_count < 1:
            return 0.0
        return torque_nm * wheel_count / self.robot.wheel_radius_m

    def acceleration_from_force_mps2(self, force_n: float) -> float:
        return clamp(force_n / self.robot.mass_kg, -self._traction_mps2, self._traction_mps2)

    def describe(self) -> str:
        limited = "tipping" if self.is_tipping_limited() else "traction"
        return (
            f"DrivetrainModel[traction {java_format(self._traction_mps2, 1)} m/s^2, "
            f"tipping {java_format(self._tipping_mps2, 1)} m/s^2, limited by {limited}]"
        )
