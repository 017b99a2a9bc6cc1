"""Short-horizon prediction: where the robot will be, and how sure, a few hundred ms from now.

The acceleration is assumed to decay as ``a0 * exp(-t / tau)`` (drivers let off; controllers
settle), integrated exactly; ``tau = inf`` holds it constant. Confidence decays with an e-folding
time of 0.75 s and the uncertainties grow with the horizon.
"""

from __future__ import annotations

import math

from physics_core.core.types import (
    ChassisSpeeds,
    LaunchState,
    LocalizationQuality,
    PhysicalRobotState,
    Pose2,
    Vector2,
)
from physics_core.errors import ConfigurationError


class StatePredictor:
    """Predicts a PhysicalRobotState forward under a decaying-acceleration model."""

    def __init__(
        self,
        acceleration_time_constant_s: float = 0.30,
        max_horizon_s: float = 1.0,
        confidence_time_constant_s: float = 0.75,
        acceleration_uncertainty_fraction: float = 0.25,
        heading_drift_fraction: float = 0.05,
    ) -> None:
        if not (acceleration_time_constant_s > 0.0):
            raise ConfigurationError(
                "StatePredictor.acceleration_time_constant_s: must be > 0 s (or inf for constant "
                f"acceleration), got {acceleration_time_constant_s}"
            )
        if not (max_horizon_s > 0.0):
            raise ConfigurationError(f"StatePredictor.max_horizon_s: must be > 0 s, got {max_horizon_s}")
        if not (confidence_time_constant_s > 0.0):
            raise ConfigurationError(
                f"StatePredictor.confidence_time_constant_s: must be > 0 s, got {confidence_time_constant_s}"
            )
        self.acceleration_time_constant_s = acceleration_time_constant_s
        self.max_horizon_s = max_horizon_s
        self.confidence_time_constant_s = confidence_time_constant_s
        self.acceleration_uncertainty_fraction = acceleration_uncertainty_fraction
        self.heading_drift_fraction = heading_drift_fraction

    @classmethod
    def constant_acceleration(cls, max_horizon_s: float = 1.0) -> StatePredictor:
        return cls(acceleration_time_constant_s=math.inf, max_horizon_s=max_horizon_s)

    def clamp_horizon(self, horizon_s: float) -> float:
        # NaN-propagating like the reference's Math.max/min; the core guards NaN before this.
        # (max(0, min(max, h)) written out: it runs for every prediction, twice a daemon frame)
        h = horizon_s
        if h != h:
            return h
        limit = self.max_horizon_s
        h = h if h < limit else limit
        return h if h > 0.0 else 0.0

    def predict(self, start: PhysicalRobotState, horizon_s: float) -> PhysicalRobotState:
        """``start`` advanced by ``horizon_s`` (clamped to [0, max]); h = 0 returns ``start``."""
        advanced = self._advance(start, horizon_s)
        if advanced is None:
            return start
        timestamp_s, pose, velocity, quality, decay = advanced
        a0x, a0y = start.field_acceleration_mps2
        return PhysicalRobotState(
            timestamp_s,
            pose,
            velocity,
            Vector2(a0x * decay, a0y * decay),
            start.angular_acceleration_rad_per_s2 * decay,
            quality,
        )

    def _advance(
        self, start: PhysicalRobotState, horizon_s: float
    ) -> tuple[float, Pose2, ChassisSpeeds, LocalizationQuality, float] | None:
        """(time, pose, velocity, quality, acceleration decay) ``horizon_s`` ahead, or None for a
        zero horizon: the motion shared by ``predict`` and the launch state, which needs no
        predicted acceleration (so it builds no PhysicalRobotState)."""
        h = self.clamp_horizon(horizon_s)
        if h == 0.0:
            return None
        tau = self.acceleration_time_constant_s
        if math.isinf(tau):
            gain_v = h
            gain_p = 0.5 * h * h
            decay = 1.0
        else:
            decay = math.exp(-h / tau)
            gain_v = tau * (1.0 - decay)
            gain_p = tau * (h - gain_v)
        confidence_factor = math.exp(-h / self.confidence_time_constant_s)
        v0x, v0y, omega0 = start.field_velocity
        a0x, a0y = start.field_acceleration_mps2
        px, py, ph = start.pose
        vx = v0x + a0x * gain_v
        vy = v0y + a0y * gain_v
        x = px + v0x * h + a0x * gain_p
        y = py + v0y * h + a0y * gain_p
        alpha0 = start.angular_acceleration_rad_per_s2
        omega = omega0 + alpha0 * gain_v
        turned = ph + (omega0 * h + alpha0 * gain_p)
        # Rotation2d addition goes through cos/sin, so the predicted heading wraps to (-pi, pi].
        heading = math.atan2(math.sin(turned), math.cos(turned))
        q = start.quality
        accel_norm = math.hypot(a0x, a0y)
        reason = f"{q.reason} (predicted)" if q.reason else "predicted"
        quality = LocalizationQuality(
            q.confidence * confidence_factor,
            q.translation_std_m + q.velocity_std_mps * h,
            q.rotation_std_rad + self.heading_drift_fraction * abs(omega0) * h,
            q.velocity_std_mps + self.acceleration_uncertainty_fraction * accel_norm * h,
            q.time_since_absolute_fix_s + h,
            reason,
        )
        return (
            start.timestamp_s + h,
            Pose2(x, y, heading),
            ChassisSpeeds(vx, vy, omega),
            quality,
            decay,
        )


class LaunchStatePredictor:
    """The robot's state when a shot leaves it: the release delay ahead, constant acceleration."""

    def __init__(self, release_delay_s: float = 0.0, predictor: StatePredictor | None = None) -> None:
        if not (release_delay_s >= 0.0):
            raise ValueError(
                f"LaunchStatePredictor.release_delay_s: must be >= 0 s, got {release_delay_s}"
            )
        self.release_delay_s = release_delay_s
        self.predictor = predictor if predictor is not None else StatePredictor.constant_acceleration(0.5)

    def predict(self, current: PhysicalRobotState, extra_delay_s: float = 0.0) -> LaunchState:
        """Release at ``release_delay_s + max(0, extra_delay_s)``; the horizon is capped at 0.5 s."""
        delay = self.release_delay_s + (extra_delay_s if extra_delay_s > 0.0 else 0.0)
        advanced = self.predictor._advance(current, delay)
        if advanced is None:  # no delay: the release state is the current one
            return LaunchState(
                current.pose, current.field_velocity, current.timestamp_s, delay, current.quality
            )
        timestamp_s, pose, velocity, quality, _decay = advanced
        return LaunchState(pose, velocity, timestamp_s, delay, quality)


def pose_covariance(quality: LocalizationQuality):
    """3x3 covariance over (x, y, heading) as a numpy array: diag(st^2, st^2, sr^2), zeros elsewhere."""
    import numpy as np

    translation_var = quality.translation_std_m * quality.translation_std_m
    rotation_var = quality.rotation_std_rad * quality.rotation_std_rad
    return np.diag([translation_var, translation_var, rotation_var])
