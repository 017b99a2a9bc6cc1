"""Per-module slip scoring: each wheel's measured speed against what the chassis motion implies.

Only the component of the measured speed along the predicted module direction counts, so a module
still steering toward its setpoint is not mistaken for slip. Below 0.25 m/s of translation nothing
is scored (the scores decay instead). Per-module scoring sees only *differential* slip: four wheels
spinning alike look consistent with each other, which is why the core also distrusts the wheels by
the IMU's slip evidence.
"""

from __future__ import annotations

import math
from typing import Sequence

from physics_core.core.types import ChassisSpeeds, ModuleState
from physics_core.errors import ConfigurationError


#: Wheels at least this far (m/s) from the IMU-carried velocity keep a distrust already raised.
DISTRUST_HOLD_GAP_MPS = 0.5


def hold_distrust(distrust: float, held: float, disagreement_mps: float) -> float:
    """This loop's wheel distrust, not let fall faster than the wheels rejoin the IMU-carried velocity.

    The core's slip evidence is an acceleration shortfall: it fades once spinning wheels stop
    out-accelerating the chassis, though they still run metres per second ahead of it. Re-trusting
    them then snaps the fused velocity onto them (the reference does; a grippier robot, whose slip
    fades sooner, got 24% instead of 46% in validation scenario 1). So a distrust below last
    loop's ``held`` stays at up to ``disagreement_mps / DISTRUST_HOLD_GAP_MPS`` (wheels vs IMU,
    last estimator step). It never raises a distrust that was not already up.
    """
    if distrust < held:
        gap = disagreement_mps / DISTRUST_HOLD_GAP_MPS
        if gap < held:
            held = gap
        if distrust < held:
            return held
    return distrust


class SlipEstimator:
    """Scores in [0, 1] per module, EMA-smoothed; mean, peak and the worst module."""

    def __init__(
        self,
        module_positions_m: Sequence[tuple[float, float]] | None,
        slip_threshold_mps: float = 0.5,
        minimum_speed_mps: float = 0.25,
        smoothing: float = 0.3,
    ) -> None:
        if not module_positions_m:
            raise ConfigurationError(
                "SlipEstimator.module_positions_m: module positions are required, got none"
            )
        if not (slip_threshold_mps > 0.0):
            raise ConfigurationError(
                f"SlipEstimator.slip_threshold_mps: must be > 0 m/s, got {slip_threshold_mps}"
            )
        if not (minimum_speed_mps >= 0.0):
            raise ConfigurationError(
                f"SlipEstimator.minimum_speed_mps: must be >= 0 m/s, got {minimum_speed_mps}"
            )
        self.module_positions_m = tuple((float(x), float(y)) for x, y in module_positions_m)
        self.slip_threshold_mps = slip_threshold_mps
        self.minimum_speed_mps = minimum_speed_mps
        self.smoothing = min(1.0, max(0.001, smoothing))
        self.reset()

    @property
    def module_count(self) -> int:
        return len(self.module_positions_m)

    def update(self, measured: Sequence[ModuleState] | None, reference: ChassisSpeeds) -> float:
        """Score this loop's module states against ``reference`` (robot-relative); returns the mean."""
        positions = self.module_positions_m
        if measured is None or len(measured) != len(positions):
            got = "None" if measured is None else f"{len(measured)} states"
            raise ValueError(
                f"SlipEstimator.update: expected {len(positions)} module states, got {got}"
            )
        vx = reference[0]
        vy = reference[1]
        omega = reference[2]
        moving = math.hypot(vx, vy) >= self.minimum_speed_mps
        threshold = self.slip_threshold_mps
        alpha = self.smoothing
        keep = 1.0 - alpha
        scores = self._scores
        first = not self._initialized
        total = 0.0
        peak = 0.0
        worst = -1
        i = 0
        for mx, my in positions:
            if moving:
                px = vx - omega * my
                py = vy + omega * mx
                predicted_speed = math.hypot(px, py)
                speed, angle = measured[i]
                along_track = speed * math.cos(angle - math.atan2(py, px))
                raw = abs(along_track - predicted_speed) / threshold
                if raw > 1.0:
                    raw = 1.0
            else:
                raw = 0.0
            score = raw if first else alpha * raw + keep * scores[i]
            scores[i] = score
            total += score
            if score > peak:  # the first index holding the largest score strictly above 0
                peak = score
                worst = i
            i += 1
        self._initialized = True
        mean = total / len(scores)
        self.slip_factor = mean
        self.peak_slip = peak
        self.worst_module = worst
        return mean

    @property
    def module_scores(self) -> tuple[float, ...]:
        return tuple(self._scores)

    def reset(self) -> None:
        self._scores = [0.0] * len(self.module_positions_m)
        self._initialized = False
        #: Mean of the scores (0 with none), the largest score, and its module (-1 while all are 0).
        self.slip_factor = 0.0
        self.peak_slip = 0.0
        self.worst_module = -1
