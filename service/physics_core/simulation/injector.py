"""Deliberate sample corruption, so a detector can be exercised a hundred times in a unit test.

``DisturbanceInjector.apply(sample)`` is a pure transform: it returns a new sample and never
changes the one it was given. Faults:

- module slip: one module reads fast (module states only; the chassis speeds are unchanged);
- uniform slip: every module and the chassis vx read fast, as when all four wheels break loose
  (forward kinematics reads exactly as fast, so per-module scoring cannot see it);
- impact: an acceleration added to the robot-relative IMU reading (or becoming it, when the
  sample had none).

Pose, timestamp and yaw rate always pass through untouched; module angles are preserved.
"""

from __future__ import annotations

import math

from physics_core.core.types import ChassisSpeeds, ModuleState, PhysicsSample, Vector2

__all__ = ["DisturbanceInjector"]


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"DisturbanceInjector.{name}: must be a finite number, got {value!r}")
    return value


class DisturbanceInjector:
    """A configurable set of faults applied to samples; an empty injector changes nothing."""

    def __init__(self) -> None:
        self._module_bias: dict[int, float] = {}
        self._wheel_bias_mps = 0.0
        self._impact: Vector2 | None = None
        self._enabled = True

    # --- configuration -----------------------------------------------------------------------

    def slip_module(self, index: int, extra_mps: float) -> DisturbanceInjector:
        """Module ``index`` reads ``extra_mps`` fast; repeated calls for one module add up.

        An index past the sample's module count is ignored when applied.
        """
        if index < 0:
            raise ValueError(f"DisturbanceInjector.slip_module: index must be >= 0, got {index}")
        self._module_bias[index] = self._module_bias.get(index, 0.0) + _finite("slip_module", extra_mps)
        return self

    def slip_all_wheels(self, extra_mps: float) -> DisturbanceInjector:
        """Every module and the chassis vx read ``extra_mps`` fast (adds to any earlier bias)."""
        self._wheel_bias_mps += _finite("slip_all_wheels", extra_mps)
        return self

    def set_wheel_speed_bias(self, extra_mps: float) -> DisturbanceInjector:
        """Replace the uniform-slip bias (0 clears it)."""
        self._wheel_bias_mps = _finite("set_wheel_speed_bias", extra_mps)
        return self

    def impact(self, robot_x_mps2: float, robot_y_mps2: float) -> DisturbanceInjector:
        """Add a robot-relative acceleration to every sample's IMU reading."""
        self._impact = Vector2(_finite("impact", robot_x_mps2), _finite("impact", robot_y_mps2))
        return self

    def set_impact(self, impact: Vector2 | tuple[float, float] | None) -> DisturbanceInjector:
        """Replace the impact; ``None`` clears it."""
        if impact is None:
            self._impact = None
            return self
        return self.impact(impact[0], impact[1])

    def set_enabled(self, enabled: bool) -> DisturbanceInjector:
        """Switch every fault off or on again, keeping the configuration."""
        self._enabled = bool(enabled)
        return self

    @property
    def is_enabled(self) -> bool:
        return self._enabled

    def clear(self) -> DisturbanceInjector:
        """Remove every fault; the enabled flag is unchanged."""
        self._module_bias.clear()
        self._wheel_bias_mps = 0.0
        self._impact = None
        return self

    @property
    def has_faults(self) -> bool:
        return bool(self._module_bias) or self._wheel_bias_mps != 0.0 or self._impact is not None

    # --- the transform -----------------------------------------------------------------------

    def apply(self, sample: PhysicsSample) -> PhysicsSample:
        """The sample with the configured faults; the same object when disabled or empty."""
        if not self._enabled or not self.has_faults:
            return sample
        uniform = self._wheel_bias_mps
        modules = sample.module_states
        if modules is not None and (self._module_bias or uniform != 0.0):
            bias = self._module_bias
            modules = tuple(
                ModuleState(m.speed_mps + uniform + bias.get(i, 0.0), m.angle_rad)
                for i, m in enumerate(modules)
            )
        speeds = sample.robot_speeds
        if uniform != 0.0:
            speeds = ChassisSpeeds(speeds.vx_mps + uniform, speeds.vy_mps, speeds.omega_rad_per_s)
        acceleration = sample.robot_acceleration_mps2
        if self._impact is not None:
            if acceleration is None:
                acceleration = self._impact
            else:
                acceleration = Vector2(acceleration.x + self._impact.x, acceleration.y + self._impact.y)
        return PhysicsSample(
            timestamp_s=sample.timestamp_s,
            pose=sample.pose,
            robot_speeds=speeds,
            module_states=modules,
            robot_acceleration_mps2=acceleration,
            yaw_rate_rad_per_s=sample.yaw_rate_rad_per_s,
        )

    def __call__(self, sample: PhysicsSample) -> PhysicsSample:
        return self.apply(sample)
