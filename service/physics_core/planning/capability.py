"""Decide before committing: can the robot make this move, how long will it take, what will it cost.

Every figure has a derivation: the time from an exact trapezoidal profile under the acceleration and
speed limits in force, the position error from the estimate's own uncertainty compounded over that
time, the tip margin from the live centre of mass at the acceleration the move needs, the voltage
from a ``PowerPredictor``. A figure whose input is not configured is absent, not invented: with no
power predictor there is no voltage line; with no stability model the tip margin is NaN and its line
is left out.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Sequence

from physics_core.core.numerics import java_format
from physics_core.core.types import PhysicalRobotState
from physics_core.errors import ConfigurationError
from physics_core.models.robot import DrivetrainModel
from physics_core.models.stability import to_robot_frame
from physics_core.planning._protocols import StabilityLike
from physics_core.planning.constraints import check_speed_and_fraction
from physics_core.planning.power import PowerPredictor

__all__ = ["Capability", "CapabilityEvaluator", "Risk", "time_to_travel_s"]

_ALREADY_THERE_M = 1e-6
_TIP_HIGH_M = 0.05
_TIP_MODERATE_M = 0.12
_VOLTS_HIGH_MARGIN_V = 0.5
_POSITION_MODERATE_M = 0.15


class Risk(enum.Enum):
    LOW = "LOW"
    MODERATE = "MODERATE"
    HIGH = "HIGH"
    INFEASIBLE = "INFEASIBLE"


def time_to_travel_s(distance_m: float, start_speed_mps: float, max_speed_mps: float, accel_mps2: float) -> float | None:
    """Time to cover ``distance_m`` and stop, accelerating and braking at ``accel_mps2`` under
    ``max_speed_mps``; ``None`` when no profile exists (no acceleration, no speed, or too fast to
    stop in the distance). Already over the cap, the robot cruises at its speed, never faster."""
    if distance_m <= 0.0:
        return 0.0
    if not (accel_mps2 > 0.0) or not (max_speed_mps > 0.0):
        return None
    v0 = max(0.0, start_speed_mps)
    cap = max(max_speed_mps, v0)
    if v0 * v0 / (2.0 * accel_mps2) > distance_m:
        return None
    peak = math.sqrt((v0 * v0 + 2.0 * accel_mps2 * distance_m) / 2.0)
    if peak <= cap:
        return (peak - v0) / accel_mps2 + peak / accel_mps2
    accelerating_m = (cap * cap - v0 * v0) / (2.0 * accel_mps2)
    braking_m = cap * cap / (2.0 * accel_mps2)
    cruise_m = distance_m - accelerating_m - braking_m
    return (cap - v0) / accel_mps2 + cruise_m / cap + cap / accel_mps2


@dataclass(frozen=True, slots=True)
class Capability:
    """The answer: feasible or not, and each figure that could be derived (None/NaN when not)."""

    feasible: bool
    seconds: float | None
    position_error_m: float
    tip_margin_m: float  # NaN without a stability model
    minimum_voltage_v: float | None  # None without a power predictor
    required_acceleration_mps2: float
    risk: Risk
    limiting_factor: str

    def is_reliable(self) -> bool:
        return self.feasible and self.risk is Risk.LOW

    def is_acceptable(self) -> bool:
        return self.feasible and self.risk is not Risk.HIGH

    def describe(self) -> str:
        lines = [f"Feasible: {'yes' if self.feasible else 'no'}"]
        if self.seconds is not None and math.isfinite(self.seconds):
            lines.append(f"Predicted completion: {java_format(self.seconds, 2)} s")
        if self.minimum_voltage_v is not None:
            lines.append(f"Predicted minimum voltage: {java_format(self.minimum_voltage_v, 1)} V")
        error_cm = self.position_error_m * 100.0  # a finite error past 1.8e306 m overflows here
        if math.isfinite(error_cm):
            lines.append(f"Predicted position error: {java_format(error_cm, 1)} cm")
        if math.isfinite(self.tip_margin_m):
            lines.append(f"Tip margin: {java_format(self.tip_margin_m * 100.0, 1)} cm")
        risk = f"Risk: {self.risk.value.lower()}"
        if self.limiting_factor != "nominal":
            risk += f" ({self.limiting_factor})"
        lines.append(risk)
        return "\n".join(lines)


class CapabilityEvaluator:
    """Evaluates drives and actions against the drivetrain's limits (and, when given, the live
    centre of mass and the battery). ``usable_traction_fraction`` of the limit is planned with."""

    def __init__(
        self,
        drivetrain: DrivetrainModel,
        stability: StabilityLike | None = None,
        power: PowerPredictor | None = None,
        max_speed_mps: float = 4.5,
        usable_traction_fraction: float = 0.8,
    ) -> None:
        if drivetrain is None:
            raise ConfigurationError("CapabilityEvaluator.drivetrain: a DrivetrainModel is required")
        check_speed_and_fraction(
            "CapabilityEvaluator", max_speed_mps, "usable_traction_fraction", usable_traction_fraction
        )
        self._drivetrain = drivetrain
        self._stability = stability
        self._power = power
        self._max_speed_mps = float(max_speed_mps)
        self._fraction = float(usable_traction_fraction)

    time_to_travel_s = staticmethod(time_to_travel_s)

    def acceleration_limit_mps2(self, field_direction: Sequence[float], heading_rad: float) -> float:
        """The planned acceleration along a field direction: traction and static tipping, then the
        live centre of mass's limit in that direction when a stability model is given."""
        limit = self._drivetrain.max_safe_acceleration_mps2(self._fraction)
        if self._stability is not None:
            along = self._stability.max_acceleration_mps2(to_robot_frame(field_direction, heading_rad))
            limit = min(limit, along * self._fraction)
        return limit

    def _tip_margin_m(self, field_acceleration: Sequence[float], heading_rad: float) -> float:
        if self._stability is None:
            return math.nan
        return self._stability.tip_margin_m(to_robot_frame(field_acceleration, heading_rad))

    def _volts(self, expected_amps: float) -> float | None:
        """The predicted bus voltage, or None without a power predictor or a finite reading."""
        if self._power is None:
            return None
        volts = self._power.predicted_voltage_v(expected_amps)
        return volts if math.isfinite(volts) else None

    def evaluate_drive_to(
        self, state: PhysicalRobotState, target_xy_m: Sequence[float], expected_amps: float
    ) -> Capability:
        """Drive from the state's pose to a field point (m) and stop, drawing ``expected_amps`` more."""
        quality = state.quality
        dx = target_xy_m[0] - state.pose.x_m
        dy = target_xy_m[1] - state.pose.y_m
        distance = math.hypot(dx, dy)
        heading = state.pose.heading_rad
        if distance < _ALREADY_THERE_M:
            return Capability(
                True, 0.0, quality.translation_std_m, self._tip_margin_m((0.0, 0.0), heading),
                self._volts(expected_amps), 0.0, Risk.LOW, "already there",
            )
        ux, uy = dx / distance, dy / distance
        approach = state.field_velocity.vx_mps * ux + state.field_velocity.vy_mps * uy
        accel = self.acceleration_limit_mps2((ux, uy), heading)
        seconds = time_to_travel_s(distance, max(0.0, approach), self._max_speed_mps, accel)
        margin = self._tip_margin_m((ux * accel, uy * accel), heading)
        error = math.inf if seconds is None else quality.translation_std_m + quality.velocity_std_mps * seconds
        return self._verdict(seconds, error, margin, self._volts(expected_amps), accel, distance, approach)

    def evaluate_action(self, state: PhysicalRobotState, seconds: float, expected_amps: float) -> Capability:
        """An action in place lasting ``seconds`` and drawing ``expected_amps`` more."""
        quality = state.quality
        duration = max(0.0, seconds)
        error = quality.translation_std_m + quality.velocity_std_mps * duration
        accel = state.field_acceleration_mps2
        margin = self._tip_margin_m((accel.x, accel.y), state.pose.heading_rad)
        return self._verdict(duration, error, margin, self._volts(expected_amps), 0.0, 0.0, 0.0)

    def _verdict(
        self,
        seconds: float | None,
        error_m: float,
        margin_m: float,
        volts: float | None,
        accel: float,
        distance_m: float,
        approach_mps: float,
    ) -> Capability:
        def answer(feasible: bool, risk: Risk, reason: str) -> Capability:
            return Capability(feasible, seconds, error_m, margin_m, volts, accel, risk, reason)

        if seconds is None:
            if 0.0 < distance_m < math.inf:
                reason = (
                    f"cannot stop in {java_format(distance_m, 2)} m from {java_format(approach_mps, 1)} m/s "
                    f"at {java_format(accel, 1)} m/s^2"
                )
            else:
                reason = "no feasible motion profile"
            return answer(False, Risk.INFEASIBLE, reason)
        if not math.isnan(margin_m) and margin_m <= 0.0:
            return answer(False, Risk.INFEASIBLE, "would tip: no margin at the required acceleration")
        floor = None if self._power is None else self._power.minimum_voltage_v()
        if floor is not None and volts is not None and not (volts >= floor):
            return answer(
                False, Risk.INFEASIBLE,
                f"would brown out: {java_format(volts, 1)} V predicted, floor is {java_format(floor, 1)} V",
            )
        if margin_m < _TIP_HIGH_M:
            return answer(True, Risk.HIGH, f"tip margin only {java_format(margin_m * 1000.0, 0)} mm")
        if floor is not None and volts is not None and volts < floor + _VOLTS_HIGH_MARGIN_V:
            return answer(True, Risk.HIGH, f"voltage close to the floor ({java_format(volts, 1)} V)")
        if error_m > _POSITION_MODERATE_M:
            error_cm = error_m * 100.0
            if not math.isfinite(error_cm):
                return answer(True, Risk.MODERATE, "position uncertain on arrival")
            return answer(True, Risk.MODERATE, f"position uncertain to {java_format(error_cm, 0)} cm on arrival")
        if margin_m < _TIP_MODERATE_M:
            return answer(True, Risk.MODERATE, f"tip margin {java_format(margin_m * 1000.0, 0)} mm")
        return answer(True, Risk.LOW, "nominal")
