"""The values that flow through the pure core: samples in, estimates out.

Everything here is plain floats and tuples, so the core never touches a wpimath object;
conversions from and to WPILib geometry live in ``physics_core.adapters.wpimath_convert``.
Field frame and robot frame follow WPILib: +x forward, +y left, counter-clockwise positive.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import NamedTuple

from physics_core.core.numerics import java_format

GRAVITY_MPS2 = 9.80665


class Pose2(NamedTuple):
    """A field pose: metres and radians (the heading is kept exactly as given, unwrapped)."""

    x_m: float
    y_m: float
    heading_rad: float


class Vector2(NamedTuple):
    """A 2-vector in whatever frame and unit its name says (m/s, m/s^2 ...)."""

    x: float
    y: float

    def norm(self) -> float:
        return math.hypot(self.x, self.y)


class ChassisSpeeds(NamedTuple):
    """Chassis speeds; robot-relative on input, field-relative inside a state."""

    vx_mps: float
    vy_mps: float
    omega_rad_per_s: float


class ModuleState(NamedTuple):
    """One swerve module as measured: wheel speed along its direction, and that direction."""

    speed_mps: float
    angle_rad: float


ORIGIN = Pose2(0.0, 0.0, 0.0)
ZERO_SPEEDS = ChassisSpeeds(0.0, 0.0, 0.0)
ZERO_VECTOR = Vector2(0.0, 0.0)


@dataclass(frozen=True, slots=True)
class PhysicsSample:
    """One robot loop of inputs, stamped on the robot's clock.

    ``module_states``, ``robot_acceleration_mps2`` and ``yaw_rate_rad_per_s`` are optional:
    ``None`` means "this input did not arrive this loop", which the core treats as the guide's
    "every source is optional" table says. The acceleration is robot-relative with gravity removed.
    """

    timestamp_s: float
    pose: Pose2
    robot_speeds: ChassisSpeeds
    module_states: tuple[ModuleState, ...] | None = None
    robot_acceleration_mps2: Vector2 | None = None
    yaw_rate_rad_per_s: float | None = None

    def __post_init__(self) -> None:
        if self.pose is None:
            raise ValueError("PhysicsSample.pose: a pose is required, got None")
        if self.robot_speeds is None:
            raise ValueError("PhysicsSample.robot_speeds: chassis speeds are required, got None")

    @property
    def has_module_states(self) -> bool:
        return bool(self.module_states)

    @property
    def has_acceleration(self) -> bool:
        return self.robot_acceleration_mps2 is not None


class ConfidenceLevel(enum.Enum):
    """The four levels robot code switches on; thresholds from the reference."""

    HIGH = "HIGH"
    MODERATE = "MODERATE"
    LOW = "LOW"
    LOST = "LOST"

    @staticmethod
    def from_confidence(confidence: float) -> ConfidenceLevel:
        # Comparisons with NaN are false, so a NaN confidence falls through to LOST.
        if confidence >= 0.75:
            return ConfidenceLevel.HIGH
        if confidence >= 0.45:
            return ConfidenceLevel.MODERATE
        if confidence >= 0.15:
            return ConfidenceLevel.LOW
        return ConfidenceLevel.LOST


@dataclass(frozen=True, slots=True)
class LocalizationQuality:
    """How much to believe a state: a confidence in [0, 1], 1-sigma uncertainties and the reason."""

    confidence: float
    translation_std_m: float
    rotation_std_rad: float
    velocity_std_mps: float
    time_since_absolute_fix_s: float
    reason: str = ""

    @property
    def level(self) -> ConfidenceLevel:
        return ConfidenceLevel.from_confidence(self.confidence)

    @property
    def is_trustworthy(self) -> bool:
        return self.level is ConfidenceLevel.HIGH

    def describe(self) -> str:
        return (
            f"{self.level.value} ({java_format(self.confidence * 100.0, 0)}%, "
            f"+/-{java_format(self.translation_std_m, 2)} m) - {self.reason}"
        )


#: Before the first update. The reference used +inf for the three standard deviations; they are
#: the estimator's worst-case ceilings here (1 m, 20 deg, 1.5 m/s) so nothing derived from them
#: (a miss radius, a covariance) can reach the wire as infinity. No fix has happened, so the time
#: since one stays +inf, as in the reference (it is never published).
UNKNOWN_QUALITY = LocalizationQuality(
    0.0, 1.0, math.radians(20.0), 1.5, math.inf, "no estimate yet"
)


@dataclass(frozen=True, slots=True)
class PhysicalRobotState:
    """The fused estimate: the drivetrain pose passed through, plus field velocity and acceleration.

    ``field_velocity.omega_rad_per_s`` is the gyro yaw rate (0 without one).
    """

    timestamp_s: float
    pose: Pose2
    field_velocity: ChassisSpeeds
    field_acceleration_mps2: Vector2
    angular_acceleration_rad_per_s2: float
    quality: LocalizationQuality

    @property
    def speed_mps(self) -> float:
        return math.hypot(self.field_velocity.vx_mps, self.field_velocity.vy_mps)

    @property
    def acceleration_mps2(self) -> float:
        return self.field_acceleration_mps2.norm()

    @property
    def heading_of_travel_rad(self) -> float:
        if self.speed_mps < 0.01:
            return 0.0
        return math.atan2(self.field_velocity.vy_mps, self.field_velocity.vx_mps)


UNKNOWN_STATE = PhysicalRobotState(0.0, ORIGIN, ZERO_SPEEDS, ZERO_VECTOR, 0.0, UNKNOWN_QUALITY)


@dataclass(frozen=True, slots=True)
class CollisionEvent:
    """One detected hit: when, how hard (peak residual), from where (field frame) and the force."""

    timestamp_s: float
    magnitude_mps2: float
    direction_rad: float
    peak_force_n: float

    def describe(self) -> str:
        return (
            f"impact {java_format(self.magnitude_mps2, 1)} m/s^2 "
            f"({java_format(self.peak_force_n, 0)} N) from "
            f"{java_format(math.degrees(self.direction_rad), 0)} deg at "
            f"t={java_format(self.timestamp_s, 2)}"
        )


@dataclass(frozen=True, slots=True)
class PhysicsAnalysis:
    """What is going wrong physically this loop: slip, usage of the limits, pushes and hits."""

    slip_factor: float = 0.0
    peak_slip: float = 0.0
    worst_module: int = -1
    traction_usage: float = 0.0
    tipping_usage: float = 0.0
    disturbance_mps2: float = 0.0
    disturbance_fraction: float = 0.0
    disturbance_direction_rad: float = 0.0
    last_collision: CollisionEvent | None = None

    @property
    def is_slipping(self) -> bool:
        return self.peak_slip > 0.5

    @property
    def is_near_tipping(self) -> bool:
        return self.tipping_usage > 0.9

    @property
    def is_disturbed(self) -> bool:
        return self.traction_usage > 1.0 or self.is_slipping or self.disturbance_fraction > 0.5

    def describe(self) -> str:
        """The one-line ``Status`` text; the first matching condition wins."""
        if self.tipping_usage > 0.9:
            return f"tipping margin {java_format(self.tipping_usage * 100.0, 0)}% used"
        if self.peak_slip > 0.5:
            pct = java_format(self.peak_slip * 100.0, 0)
            if self.worst_module < 0:
                return f"wheel slip {pct}%"
            return f"module {self.worst_module} slipping ({pct}%)"
        if self.disturbance_mps2 > 1.0:
            return (
                f"external push {java_format(self.disturbance_mps2, 1)} m/s^2 from "
                f"{java_format(math.degrees(self.disturbance_direction_rad), 0)} deg"
            )
        return "nominal"


NOMINAL_ANALYSIS = PhysicsAnalysis()


@dataclass(frozen=True, slots=True)
class LaunchState:
    """The robot's predicted state when a shot leaves it."""

    pose: Pose2
    field_velocity: ChassisSpeeds
    timestamp_s: float
    release_delay_s: float
    quality: LocalizationQuality

    @property
    def speed_mps(self) -> float:
        return math.hypot(self.field_velocity.vx_mps, self.field_velocity.vy_mps)

    def miss_radius_m(self, time_of_flight_s: float) -> float:
        """A 1-sigma floor on the miss radius from the robot's own state error only."""
        return self.quality.translation_std_m + self.quality.velocity_std_mps * max(
            0.0, time_of_flight_s
        )

    def fits_target(self, time_of_flight_s: float, target_radius_m: float) -> bool:
        return self.miss_radius_m(time_of_flight_s) <= target_radius_m


# --- Observations: evidence handed to ``PhysicsCore.observe`` -------------------------------


def _check_observation(std_dev: float, kind: str) -> None:
    if not (std_dev > 0.0) or math.isinf(std_dev):
        raise ValueError(
            f"{kind}.std_dev: must be a positive, finite standard deviation, got {std_dev!r}"
        )


@dataclass(frozen=True, slots=True)
class PoseObservation:
    """An absolute pose fix (vision), stamped with its capture time."""

    timestamp_s: float
    pose: Pose2
    std_dev_m: float = 0.05
    source: str = "unknown"

    def __post_init__(self) -> None:
        if self.pose is None:
            raise ValueError("PoseObservation.pose: a pose is required, got None")
        _check_observation(self.std_dev_m, "PoseObservation")


@dataclass(frozen=True, slots=True)
class VelocityObservation:
    """A field-frame velocity measured by something other than the wheels (optical flow, vision)."""

    timestamp_s: float
    field_velocity_mps: Vector2
    std_dev_mps: float
    source: str = "unknown"

    def __post_init__(self) -> None:
        if self.field_velocity_mps is None:
            raise ValueError("VelocityObservation.field_velocity_mps: a velocity is required")
        _check_observation(self.std_dev_mps, "VelocityObservation")

    @property
    def speed_mps(self) -> float:
        return self.field_velocity_mps.norm()


@dataclass(frozen=True, slots=True)
class RangeObservation:
    """A measured distance to a known field point; resets staleness, never moves the pose."""

    timestamp_s: float
    anchor_point_m: Vector2
    distance_m: float
    std_dev_m: float
    source: str = "unknown"

    def __post_init__(self) -> None:
        if self.anchor_point_m is None:
            raise ValueError("RangeObservation.anchor_point_m: an anchor is required")
        if not (self.distance_m >= 0.0):
            raise ValueError(
                f"RangeObservation.distance_m: must be >= 0, got {self.distance_m!r}"
            )
        _check_observation(self.std_dev_m, "RangeObservation")

    def residual_m(self, estimate: Pose2) -> float:
        return self.distance_m - math.hypot(
            estimate.x_m - self.anchor_point_m.x, estimate.y_m - self.anchor_point_m.y
        )


@dataclass(frozen=True, slots=True)
class BearingObservation:
    """A measured field bearing to a known point; resets staleness, never moves the pose."""

    timestamp_s: float
    target_point_m: Vector2
    field_bearing_rad: float
    std_dev_rad: float
    source: str = "unknown"

    def __post_init__(self) -> None:
        if self.target_point_m is None:
            raise ValueError("BearingObservation.target_point_m: a target is required")
        _check_observation(self.std_dev_rad, "BearingObservation")

    def residual_rad(self, estimate: Pose2) -> float:
        dx = self.target_point_m.x - estimate.x_m
        dy = self.target_point_m.y - estimate.y_m
        if math.hypot(dx, dy) < 1e-6:
            return 0.0
        error = self.field_bearing_rad - math.atan2(dy, dx)
        return math.atan2(math.sin(error), math.cos(error))


@dataclass(frozen=True, slots=True)
class ContactObservation:
    """The robot touching a known surface (a wall along ``surface_normal_rad``)."""

    timestamp_s: float
    constraint_coordinate_m: float
    surface_normal_rad: float
    standoff_m: float
    std_dev_m: float
    source: str = "unknown"

    def __post_init__(self) -> None:
        if not (self.standoff_m >= 0.0):
            raise ValueError(
                f"ContactObservation.standoff_m: must be >= 0, got {self.standoff_m!r}"
            )
        _check_observation(self.std_dev_m, "ContactObservation")

    @property
    def implied_coordinate_m(self) -> float:
        return self.constraint_coordinate_m + self.standoff_m

    def residual_m(self, estimate: Pose2) -> float:
        along_normal = estimate.x_m * math.cos(self.surface_normal_rad) + estimate.y_m * math.sin(
            self.surface_normal_rad
        )
        return along_normal - self.implied_coordinate_m


Observation = (
    PoseObservation | VelocityObservation | RangeObservation | BearingObservation | ContactObservation
)
