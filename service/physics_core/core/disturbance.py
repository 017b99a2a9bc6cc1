"""What the IMU felt that the wheels did not command: slip evidence, impact evidence, collisions.

The residual is IMU minus wheel acceleration (field frame). Slip can only make the robot
accelerate *less* than the wheels claim, and only along their direction, so the residual is split:
the shortfall along the wheel direction is slip evidence, everything left over is impact evidence.
A collision is impact evidence over 0.7 of the traction limit for two loops, then 0.5 s of quiet.
"""

from __future__ import annotations

import math

from physics_core.core.types import CollisionEvent
from physics_core.errors import ConfigurationError
from physics_core.models.robot import DrivetrainModel

#: Below this residual magnitude (m/s^2) the direction is reported as 0.
DIRECTION_FLOOR_MPS2 = 0.05


class DisturbanceEstimator:
    """The smoothed wheels-vs-IMU residual and its split into slip and impact evidence."""

    def __init__(self, drivetrain: DrivetrainModel, smoothing: float = 0.4) -> None:
        if drivetrain is None:
            raise ValueError("DisturbanceEstimator.drivetrain: a DrivetrainModel is required, got None")
        self.drivetrain = drivetrain
        # Four EMAs (residual x and y, slip and impact evidence) with one alpha, reset together.
        self.smoothing = min(1.0, max(0.001, smoothing))
        self._limit_mps2 = drivetrain.max_traction_acceleration_mps2()
        self._mass_kg = drivetrain.robot.mass_kg
        self.reset()

    def update(
        self,
        wheel_acceleration_mps2: tuple[float, float] | None,
        measured_acceleration_mps2: tuple[float, float] | None,
    ) -> None:
        """Both accelerations in the field frame, m/s^2; None counts as zero."""
        wx, wy = wheel_acceleration_mps2 if wheel_acceleration_mps2 is not None else (0.0, 0.0)
        mx, my = measured_acceleration_mps2 if measured_acceleration_mps2 is not None else (0.0, 0.0)
        self.update_xy(wx, wy, mx, my)

    def update_xy(
        self, wx: float, wy: float, mx: float, my: float, impact_possible: bool = True
    ) -> None:
        """``update`` with plain floats: wheel (wx, wy) and IMU (mx, my), field frame, m/s^2.

        ``impact_possible=False`` says the wheels cannot be compared with the IMU this loop
        (they are re-gaining grip): the residual and slip evidence update as usual, the impact
        evidence is fed zero."""
        wheel_norm = math.hypot(wx, wy)
        if wheel_norm < 1e-6:
            raw_slip = 0.0
            ux, uy = mx, my
        else:
            dx = wx / wheel_norm
            dy = wy / wheel_norm
            explained = mx * dx + my * dy
            if explained < 0.0:
                explained = 0.0
            elif explained > wheel_norm:
                explained = wheel_norm
            raw_slip = wheel_norm - explained
            ux = mx - dx * explained
            uy = my - dy * explained
        limit = self._limit_mps2
        raw_slip /= limit
        raw_impact = math.hypot(ux, uy) / limit if impact_possible else 0.0
        if self._started:
            k = self.smoothing
            keep = 1.0 - k
            rx = self._rx = k * (mx - wx) + keep * self._rx
            ry = self._ry = k * (my - wy) + keep * self._ry
            slip = self._slip = k * raw_slip + keep * self._slip
            impact = self._impact = k * raw_impact + keep * self._impact
        else:
            rx = self._rx = mx - wx
            ry = self._ry = my - wy
            slip = self._slip = raw_slip
            impact = self._impact = raw_impact
            self._started = True
        self.slip_evidence = slip if slip > 0.0 else 0.0
        self.impact_evidence = impact if impact > 0.0 else 0.0
        magnitude = self.magnitude_mps2 = math.hypot(rx, ry)
        self.direction_rad = 0.0 if magnitude < DIRECTION_FLOOR_MPS2 else math.atan2(ry, rx)

    @property
    def residual_mps2(self) -> tuple[float, float]:
        return (self._rx, self._ry)

    @property
    def normalized_magnitude(self) -> float:
        return self.magnitude_mps2 / self._limit_mps2

    @property
    def external_force_n(self) -> float:
        return self.magnitude_mps2 * self._mass_kg

    def reset(self) -> None:
        self._started = False
        self._rx = self._ry = self._slip = self._impact = 0.0
        self.slip_evidence = 0.0
        self.impact_evidence = 0.0
        self.magnitude_mps2 = 0.0
        #: Field-frame direction of the residual, 0 while it is below 0.05 m/s^2.
        self.direction_rad = 0.0


class CollisionDetector:
    """Impact evidence over a threshold for a few loops fires one event, then a refractory period."""

    def __init__(
        self,
        disturbance: DisturbanceEstimator,
        threshold: float = 0.7,
        required_loops: int = 2,
        refractory_s: float = 0.5,
    ) -> None:
        if disturbance is None:
            raise ConfigurationError("CollisionDetector.disturbance: a DisturbanceEstimator is required")
        if not (threshold > 0.0):
            raise ConfigurationError(f"CollisionDetector.threshold: must be > 0, got {threshold}")
        if not (required_loops >= 1):
            raise ConfigurationError(
                f"CollisionDetector.required_loops: must be >= 1, got {required_loops}"
            )
        if not (refractory_s >= 0.0):
            raise ConfigurationError(
                f"CollisionDetector.refractory_s: must be >= 0 s, got {refractory_s}"
            )
        self.disturbance = disturbance
        self.threshold = threshold
        self.required_loops = required_loops
        self.refractory_s = refractory_s
        self.reset()

    def update(self, timestamp_s: float) -> CollisionEvent | None:
        """Check this loop's impact evidence; returns the new event, if one fires now."""
        d = self.disturbance
        if not (d.impact_evidence >= self.threshold):
            self._count = 0
            self._peak_mps2 = 0.0
            return None
        magnitude = d.magnitude_mps2
        if magnitude > self._peak_mps2:
            self._peak_mps2 = magnitude
            self._peak_direction_rad = d.direction_rad
        self._count += 1
        in_refractory = (timestamp_s - self._last_event_t) < self.refractory_s
        if self._count < self.required_loops or in_refractory:
            return None
        event = CollisionEvent(
            timestamp_s,
            self._peak_mps2,
            self._peak_direction_rad,
            self._peak_mps2 * d.drivetrain.robot.mass_kg,
        )
        self.last_event = event
        self._last_event_t = timestamp_s
        self._count = 0
        self._peak_mps2 = 0.0
        return event

    @property
    def is_impact_in_progress(self) -> bool:
        return self._count > 0

    def seconds_since_last_event(self, timestamp_s: float) -> float:
        if self.last_event is None:
            return math.inf
        return timestamp_s - self._last_event_t

    def reset(self) -> None:
        self._count = 0
        self._peak_mps2 = 0.0
        self._peak_direction_rad = 0.0
        self.last_event: CollisionEvent | None = None
        self._last_event_t = -math.inf
