"""Advisory limits for the driver code: a speed scale and acceleration caps, each with a reason.

Nothing here is applied automatically: there is no install and no periodic hook; robot code reads
``speed_scale()`` and applies it on a line it wrote. Four independent limits, tightest wins:

* traction and tipping, from the live centre of mass when a stability model is given (so the cap
  tightens on its own when the elevator goes up);
* confidence: HIGH 1.0, MODERATE 0.75, LOW 0.45, LOST the minimum scale;
* wheel slip above 20%: ``1 - 0.5 slip``;
* electrical headroom: 0.6 when the battery is already below its floor, and (when given an amps per
  m/s^2 figure) an acceleration cap from the headroom left.

``explain()`` names every limit that binds. The speed scale never reaches zero unless the estimate is
lost (and then only if the minimum scale is set to zero): a robot frozen mid-match because a
camera blinked is worse than one moving cautiously. Bad numbers (NaN slip, NaN headroom) are skipped,
never passed on.
"""

from __future__ import annotations

import math
from typing import Sequence

from physics_core.core.numerics import clamp, java_format
from physics_core.core.types import ConfidenceLevel
from physics_core.errors import ConfigurationError
from physics_core.models.stability import to_robot_frame
from physics_core.planning._protocols import PhysicsSource, StabilityLike
from physics_core.planning.power import PowerPredictor

__all__ = ["PhysicsConstraints"]

_LADDER = {ConfidenceLevel.HIGH: 1.0, ConfidenceLevel.MODERATE: 0.75, ConfidenceLevel.LOW: 0.45}
_SLIP_THRESHOLD = 0.2
_OVERDRAWN_SCALE = 0.6
_CAUTION_BELOW = 0.95
_TIP_RISK_M = 0.05
_TIP_EXPLAIN_M = 0.12


def check_speed_and_fraction(owner: str, max_speed_mps: float, fraction_name: str, fraction: float) -> None:
    """What both planners take and check alike: a finite top speed above 0 and the share of the
    traction limit planned with, in (0, 1]."""
    if not (max_speed_mps > 0.0) or math.isinf(max_speed_mps):
        raise ConfigurationError(f"{owner}.max_speed_mps: must be > 0, got {max_speed_mps!r}")
    if not (0.0 < fraction <= 1.0):
        raise ConfigurationError(f"{owner}.{fraction_name}: must be in (0, 1], got {fraction!r}")


class PhysicsConstraints:
    """Computes the limits from a running core; see the module docstring for the four limits."""

    def __init__(
        self,
        physics: PhysicsSource,
        stability: StabilityLike | None = None,
        power: PowerPredictor | None = None,
        max_speed_mps: float = 4.5,
        usable_fraction: float = 0.85,
        minimum_speed_scale: float = 0.25,
        acceleration_current_a_per_mps2: float = 0.0,
        confidence_scaling: bool = True,
    ) -> None:
        if physics is None:
            raise ConfigurationError("PhysicsConstraints.physics: a running PhysicsCore is required")
        check_speed_and_fraction("PhysicsConstraints", max_speed_mps, "usable_fraction", usable_fraction)
        if not (0.0 <= minimum_speed_scale <= 1.0):
            raise ConfigurationError(
                f"PhysicsConstraints.minimum_speed_scale: must be in [0, 1], got {minimum_speed_scale!r}"
            )
        if not (acceleration_current_a_per_mps2 >= 0.0) or math.isinf(acceleration_current_a_per_mps2):
            raise ConfigurationError(
                "PhysicsConstraints.acceleration_current_a_per_mps2: must be >= 0, "
                f"got {acceleration_current_a_per_mps2!r}"
            )
        self._physics = physics
        self._stability = stability
        self._power = power
        self._max_speed_mps = float(max_speed_mps)
        self._fraction = float(usable_fraction)
        self._minimum_scale = float(minimum_speed_scale)
        self._amps_per_accel = float(acceleration_current_a_per_mps2)
        self._confidence_scaling = bool(confidence_scaling)
        #: (drivetrain model, its max safe acceleration at the usable fraction): fixed for a model
        self._static_cap: tuple[object, float] | None = None
        #: (scale, cap, reasons) -> the sentence last built from them: the words change far less
        #: often than the frames (the demo robot's read the same for seconds at a time)
        self._last_sentence: tuple[tuple, str] | None = None

    # --- the inputs, each read defensively ---------------------------------------------------

    def _level(self) -> ConfidenceLevel:
        confidence = self._physics.state().quality.confidence
        return ConfidenceLevel.from_confidence(clamp(confidence, 0.0, 1.0))

    def _slip(self) -> float:
        slip = self._physics.analyze().slip_factor
        return slip if math.isfinite(slip) else 0.0

    def _headroom_a(self) -> float | None:
        if self._power is None:
            return None
        headroom = self._power.headroom_a()
        # NaN (no reading) or infinite (an absurd reading) headroom is unknown, not a limit.
        return headroom if math.isfinite(headroom) else None

    def _tip_margin_now_m(self) -> float | None:
        if self._stability is None:
            return None
        state = self._physics.state()
        accel = state.field_acceleration_mps2
        margin = self._stability.tip_margin_m(to_robot_frame((accel.x, accel.y), state.pose.heading_rad))
        return margin if math.isfinite(margin) else None

    # --- the limits ---------------------------------------------------------------------------

    def max_acceleration_mps2(self, field_direction: Sequence[float] | None = None) -> float:
        """The acceleration cap (m/s^2); along a field direction when one is given (then a zero
        direction gives 0, because it has no tipping limit to read)."""
        return self._cap(self._headroom_a(), field_direction)

    def _cap(self, headroom: float | None, field_direction: Sequence[float] | None) -> float:
        drivetrain = self._physics.drivetrain_model()
        static = self._static_cap
        if static is None or static[0] is not drivetrain:
            static = self._static_cap = (drivetrain, drivetrain.max_safe_acceleration_mps2(self._fraction))
        limit = static[1]
        if self._stability is not None:
            worst = self._stability.worst_case_acceleration_mps2() * self._fraction
            if not math.isnan(worst):
                limit = min(limit, worst)
        if headroom is not None and self._amps_per_accel > 0.0:
            limit = min(limit, max(0.0, headroom) / self._amps_per_accel)
        if field_direction is not None and self._stability is not None:
            heading = self._physics.state().pose.heading_rad
            along = self._stability.max_acceleration_mps2(to_robot_frame(field_direction, heading)) * self._fraction
            if not math.isnan(along):
                limit = min(limit, along)
        return max(0.0, limit) if not math.isnan(limit) else 0.0

    def speed_scale(self) -> float:
        level = self._level() if self._confidence_scaling else None
        return self._scale(level, self._slip(), self._headroom_a())

    def _scale(self, level: ConfidenceLevel | None, slip: float, headroom: float | None) -> float:
        scale = 1.0
        if level is not None:
            scale = _LADDER.get(level, self._minimum_scale)
        if slip > _SLIP_THRESHOLD:
            scale = min(scale, 1.0 - 0.5 * min(1.0, slip))
        if headroom is not None and headroom < 0.0:
            scale = min(scale, _OVERDRAWN_SCALE)
        return clamp(scale, self._minimum_scale, 1.0)

    def max_speed_mps(self) -> float:
        return self._max_speed_mps * self.speed_scale()

    def is_caution_advised(self) -> bool:
        return self.speed_scale() < _CAUTION_BELOW

    def is_localization_lost(self) -> bool:
        return self._level() is ConfidenceLevel.LOST

    def is_tip_risk_high(self) -> bool:
        margin = self._tip_margin_now_m()
        return margin is not None and margin < _TIP_RISK_M

    def explain(self) -> str:
        """One sentence naming every binding limit, or that none binds."""
        return self.evaluate()[2]

    def evaluate(self) -> tuple[float, float, str]:
        """``(speed_scale(), max_acceleration_mps2(), explain())``, each computed once, from one
        reading of each input (the daemon calls this every frame)."""
        level = self._level() if self._confidence_scaling else None
        slip = self._slip()
        headroom = self._headroom_a()
        scale = self._scale(level, slip, headroom)
        cap = self._cap(headroom, None)
        return scale, cap, self._sentence(scale, cap, level, slip, headroom)

    def _sentence(self, scale: float, cap: float, level: ConfidenceLevel | None, slip: float,
                  headroom: float | None) -> str:
        reasons = []
        if level is not None and level is not ConfidenceLevel.HIGH:
            reasons.append(f"confidence {level.value} ({self._physics.state().quality.reason})")
        if slip > _SLIP_THRESHOLD:
            reasons.append(f"wheel slip {java_format(slip * 100.0, 0)}%")
        if headroom is not None and headroom < 0.0:
            reasons.append(f"over the current budget by {java_format(-headroom, 0)} A")
        margin = self._tip_margin_now_m()
        if margin is not None and margin < _TIP_EXPLAIN_M:
            reasons.append(f"tip margin {java_format(margin * 1000.0, 0)} mm")
        if not reasons:
            return "no limit binding - full speed and acceleration available"
        key = (scale, math.copysign(1.0, scale), cap, reasons)  # -0.0 == 0.0, but reads "-0%"
        last = self._last_sentence
        if last is not None and last[0] == key:
            return last[1]
        sentence = (
            f"speed scaled to {java_format(scale * 100.0, 0)}%, accel capped at "
            f"{java_format(cap, 1)} m/s^2: " + "; ".join(reasons)
        )
        self._last_sentence = (key, sentence)
        return sentence
