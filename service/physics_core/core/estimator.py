"""The complementary observer: fused field velocity, smoothed acceleration and an honest confidence.

The wheels are trusted (weight 0.98) unless the caller says they are slipping; then the estimate
rides the integrated IMU, down to a 0.005 wheel weight, for at most a 2 s slip budget, after which
it re-anchors to the wheels (an IMU integrated for long drifts worse than slipping wheels).
Confidence falls with time since an absolute fix, with slip and with wheels-vs-IMU disagreement;
the three standard deviations follow it linearly. Plain floats only; the pose passes through.
"""

from __future__ import annotations

import math

from physics_core.core.numerics import clamp01, java_format
from physics_core.core.types import (
    UNKNOWN_STATE,
    ChassisSpeeds,
    LocalizationQuality,
    PhysicalRobotState,
    Pose2,
    Vector2,
)
from physics_core.errors import ConfigurationError

#: Above this distrust the slip budget drains; at or below it the budget refills.
SLIP_DRAIN_THRESHOLD = 0.3
#: Fraction of the slip budget after which the wheel-weight floor ramps back up to full trust.
BUDGET_RAMP_START = 0.6
#: Penalty caps: staleness, slip and disagreement (they sum to 1 only when all three are maxed).
STALENESS_PENALTY = 0.40
SLIP_PENALTY = 0.35
DISAGREEMENT_PENALTY = 0.25
#: A reason is named only once its penalty reaches this.
REASON_THRESHOLD = 0.05


class PhysicalStateEstimator:
    """Fuses wheel odometry with the integrated IMU; the reference's weights, budget and floor."""

    def __init__(
        self,
        kinematic_trust: float = 0.98,
        minimum_kinematic_trust: float = 0.005,
        absolute_fix_half_life_s: float = 3.0,
        residual_scale_mps: float = 1.0,
        max_sample_gap_s: float = 0.25,
        acceleration_smoothing: float = 0.25,
        translation_std_range_m: tuple[float, float] = (0.02, 1.00),
        rotation_std_range_rad: tuple[float, float] = (math.radians(1.0), math.radians(20.0)),
        velocity_std_range_mps: tuple[float, float] = (0.05, 1.50),
        velocity_process_noise_mps_per_sqrt_s: float = 0.5,
        slip_budget_s: float = 2.0,
        has_accelerometer: bool = True,
    ) -> None:
        if not (0.0 < kinematic_trust <= 1.0):
            raise ConfigurationError(
                f"PhysicalStateEstimator.kinematic_trust: must be in (0, 1], got {kinematic_trust}"
            )
        if not (0.0 < minimum_kinematic_trust <= kinematic_trust):
            raise ConfigurationError(
                "PhysicalStateEstimator.minimum_kinematic_trust: must be in (0, kinematic_trust], "
                f"got {minimum_kinematic_trust} with kinematic_trust {kinematic_trust}"
            )
        for name, value in (
            ("absolute_fix_half_life_s", absolute_fix_half_life_s),
            ("residual_scale_mps", residual_scale_mps),
            ("max_sample_gap_s", max_sample_gap_s),
            ("slip_budget_s", slip_budget_s),
        ):
            if not (value > 0.0):
                raise ConfigurationError(f"PhysicalStateEstimator.{name}: must be > 0, got {value}")
        self.kinematic_trust = kinematic_trust
        self.minimum_kinematic_trust = minimum_kinematic_trust
        self.absolute_fix_half_life_s = absolute_fix_half_life_s
        self.residual_scale_mps = residual_scale_mps
        self.max_sample_gap_s = max_sample_gap_s
        self.translation_std_range_m = translation_std_range_m
        self.rotation_std_range_rad = rotation_std_range_rad
        self.velocity_std_range_mps = velocity_std_range_mps
        self._velocity_noise_variance_rate = velocity_process_noise_mps_per_sqrt_s**2
        self.slip_budget_s = slip_budget_s
        self.has_accelerometer = has_accelerometer
        # The three acceleration EMAs (x, y, angular) share alpha and always restart together.
        self._smoothing = min(1.0, max(0.001, acceleration_smoothing))
        # Survives reset() on purpose (the reference does not clear it either).
        self.slip_spent_s = 0.0
        self.reset()

    # --- state ---------------------------------------------------------------------------

    def reset(self) -> None:
        """Back to the unknown state; the slip budget is kept, as in the reference."""
        self._state = UNKNOWN_STATE
        self.initialized = False
        self._last_t = math.nan
        self._fix_t: float | None = None
        self._last_yaw = 0.0
        self._disagreement = 0.0
        self._vx = 0.0
        self._vy = 0.0
        #: The variance left by the last velocity observation, or None once its benefit is gone.
        self._observed_variance: float | None = None
        self._smoothing_started = False
        self._ax = self._ay = self._alpha = 0.0

    @property
    def state(self) -> PhysicalRobotState:
        return self._state

    @property
    def sensor_disagreement_mps(self) -> float:
        return self._disagreement

    @property
    def slip_budget_exhaustion(self) -> float:
        return clamp01(self.slip_spent_s / self.slip_budget_s)

    def record_absolute_fix(self, timestamp_s: float) -> None:
        """An absolute observation was accepted; ``timestamp_s`` is its capture time."""
        self._fix_t = timestamp_s

    # --- fusion --------------------------------------------------------------------------

    def kinematic_weight(self, slip: float, acceleration_available: bool = True) -> float:
        """The wheel weight for this distrust: 0.98 at no slip, down to the (ramping) floor."""
        full = self.kinematic_trust
        if not (acceleration_available and self.has_accelerometer):
            return full
        # clamp01() twice, written out (this runs every loop): NaN passes through.
        s = slip if slip != slip else (0.0 if slip < 0.0 else (1.0 if slip > 1.0 else slip))
        exhaustion = self.slip_spent_s / self.slip_budget_s
        if exhaustion == exhaustion:
            exhaustion = 0.0 if exhaustion < 0.0 else (1.0 if exhaustion > 1.0 else exhaustion)
        if exhaustion <= BUDGET_RAMP_START:
            floor = self.minimum_kinematic_trust
        else:
            ramp = (exhaustion - BUDGET_RAMP_START) / (1.0 - BUDGET_RAMP_START)
            floor = self.minimum_kinematic_trust + (full - self.minimum_kinematic_trust) * ramp
        return full - s * (full - floor)

    def update(
        self,
        timestamp_s: float,
        pose: Pose2,
        robot_speeds: ChassisSpeeds,
        robot_acceleration_mps2: Vector2 | None,
        yaw_rate_rad_per_s: float,
        slip: float,
    ) -> PhysicalRobotState:
        """One step. ``slip`` is the wheel distrust in [0, 1] (values outside are clamped)."""
        heading = pose[2]
        cos_h = math.cos(heading)
        sin_h = math.sin(heading)
        rvx = robot_speeds[0]
        rvy = robot_speeds[1]
        if robot_acceleration_mps2 is not None:
            rax = robot_acceleration_mps2[0]
            ray = robot_acceleration_mps2[1]
            return self.update_field(
                timestamp_s,
                pose,
                rvx * cos_h - rvy * sin_h,
                rvx * sin_h + rvy * cos_h,
                rax * cos_h - ray * sin_h,
                rax * sin_h + ray * cos_h,
                True,
                yaw_rate_rad_per_s,
                slip,
            )
        return self.update_field(
            timestamp_s,
            pose,
            rvx * cos_h - rvy * sin_h,
            rvx * sin_h + rvy * cos_h,
            0.0,
            0.0,
            False,
            yaw_rate_rad_per_s,
            slip,
        )

    def update_field(
        self,
        timestamp_s: float,
        pose: Pose2,
        wx: float,
        wy: float,
        amx: float,
        amy: float,
        has_accel: bool,
        yaw_rate_rad_per_s: float,
        slip: float,
    ) -> PhysicalRobotState:
        """``update`` with the inputs already in the field frame: the wheel velocity (wx, wy) m/s
        and, when ``has_accel``, the IMU acceleration (amx, amy) m/s^2 (0 without one). The core
        rotates them once for the estimator and its diagnostics together."""
        initialized = self.initialized
        dt = timestamp_s - self._last_t if initialized else math.nan
        if initialized and 0.0 < dt <= self.max_sample_gap_s:
            budget = self.slip_spent_s + (dt if slip > SLIP_DRAIN_THRESHOLD else -dt)
            if budget < 0.0:
                budget = 0.0
            elif budget > self.slip_budget_s:
                budget = self.slip_budget_s
            elif budget != budget:
                budget = self.slip_spent_s
            self.slip_spent_s = budget
            prev_x = self._vx
            prev_y = self._vy
            imu_x = prev_x + amx * dt
            imu_y = prev_y + amy * dt
            w = self.kinematic_weight(slip, has_accel)
            vx = w * wx + (1.0 - w) * imu_x
            vy = w * wy + (1.0 - w) * imu_y
            self._disagreement = math.hypot(wx - imu_x, wy - imu_y)
            raw_ax = (vx - prev_x) / dt
            raw_ay = (vy - prev_y) / dt
            raw_alpha = (yaw_rate_rad_per_s - self._last_yaw) / dt
            if self._smoothing_started:
                k = self._smoothing
                keep = 1.0 - k
                ax = self._ax = k * raw_ax + keep * self._ax
                ay = self._ay = k * raw_ay + keep * self._ay
                alpha = self._alpha = k * raw_alpha + keep * self._alpha
            else:
                # An EMA's first value passes through unchanged.
                ax = self._ax = raw_ax
                ay = self._ay = raw_ay
                alpha = self._alpha = raw_alpha
                self._smoothing_started = True
            if self._observed_variance is not None:
                self._observed_variance += self._velocity_noise_variance_rate * dt
        else:
            vx = wx
            vy = wy
            ax = ay = alpha = 0.0
            self._disagreement = 0.0
            self._smoothing_started = False
            self._ax = self._ay = self._alpha = 0.0

        self._vx = vx
        self._vy = vy
        state = self._state = PhysicalRobotState(
            timestamp_s,
            pose,
            ChassisSpeeds(vx, vy, yaw_rate_rad_per_s),
            Vector2(ax, ay),
            alpha,
            self._build_quality(timestamp_s, slip),
        )
        self._last_t = timestamp_s
        self._last_yaw = yaw_rate_rad_per_s
        self.initialized = True
        return state

    # --- quality ---------------------------------------------------------------------------

    def _build_quality(self, t: float, slip: float) -> LocalizationQuality:
        if self._fix_t is None:
            staleness = math.inf
        else:
            staleness = t - self._fix_t
            if staleness < 0.0:
                staleness = 0.0
        # saturate() written out (NaN counts as fully saturated): this runs every loop.
        x = staleness / self.absolute_fix_half_life_s
        staleness_penalty = STALENESS_PENALTY * (1.0 if not x <= 1.0 else (x if x > 0.0 else 0.0))
        slip_penalty = SLIP_PENALTY * (1.0 if not slip <= 1.0 else (slip if slip > 0.0 else 0.0))
        x = self._disagreement / self.residual_scale_mps
        disagreement_penalty = DISAGREEMENT_PENALTY * (
            1.0 if not x <= 1.0 else (x if x > 0.0 else 0.0)
        )
        x = 1.0 - (staleness_penalty + slip_penalty + disagreement_penalty)
        confidence = 1.0 if x != x else (0.0 if x < 0.0 else (1.0 if x > 1.0 else x))  # saturate()
        degradation = 1.0 - confidence
        t_best, t_worst = self.translation_std_range_m
        r_best, r_worst = self.rotation_std_range_rad
        v_best, v_worst = self.velocity_std_range_mps
        velocity_std = v_best + (v_worst - v_best) * degradation
        observed = self._observed_variance
        if observed is not None:
            # The observation's benefit lasts until its grown variance reaches what the
            # estimator would claim without it (about a second at 0.5 m/s/sqrt(s)).
            if observed >= velocity_std * velocity_std:
                self._observed_variance = None
            else:
                velocity_std = math.sqrt(observed)
        worst = staleness_penalty  # max() of the three, written out (none is NaN)
        if slip_penalty > worst:
            worst = slip_penalty
        if disagreement_penalty > worst:
            worst = disagreement_penalty
        if worst < REASON_THRESHOLD:
            reason = "nominal"
        elif worst == staleness_penalty:
            if math.isinf(staleness):
                reason = "no absolute fix yet"
            else:
                reason = f"vision stale {java_format(staleness, 1)} s"
        elif worst == slip_penalty:
            reason = f"wheel slip {java_format(slip * 100.0, 0)}%"
        else:
            reason = f"wheels vs IMU disagree {java_format(self._disagreement, 2)} m/s"
        return LocalizationQuality(
            confidence,
            t_best + (t_worst - t_best) * degradation,
            r_best + (r_worst - r_best) * degradation,
            velocity_std,
            staleness,
            reason,
        )

    # --- velocity observations ---------------------------------------------------------------

    def apply_velocity_observation(self, field_velocity_mps: Vector2 | None, std_dev_mps: float) -> bool:
        """Fuse a field-frame velocity by inverse variance; False when there is nothing to fuse."""
        if not self.initialized or field_velocity_mps is None or not (std_dev_mps > 0.0):
            return False
        state = self._state
        current_std = state.quality.velocity_std_mps
        p_est = current_std * current_std
        if self._observed_variance is not None and self._observed_variance < p_est:
            p_est = self._observed_variance
        r = std_dev_mps * std_dev_mps
        gain = p_est / (p_est + r)
        vx = self._vx + gain * (field_velocity_mps[0] - self._vx)
        vy = self._vy + gain * (field_velocity_mps[1] - self._vy)
        self._vx = vx
        self._vy = vy
        posterior = p_est * r / (p_est + r)
        self._observed_variance = posterior
        q = state.quality
        velocity_std = min(q.velocity_std_mps, math.sqrt(posterior))
        self._state = PhysicalRobotState(
            state.timestamp_s,
            state.pose,
            ChassisSpeeds(vx, vy, state.field_velocity.omega_rad_per_s),
            state.field_acceleration_mps2,
            state.angular_acceleration_rad_per_s2,
            LocalizationQuality(
                q.confidence,
                q.translation_std_m,
                q.rotation_std_rad,
                velocity_std,
                q.time_since_absolute_fix_s,
                q.reason,
            ),
        )
        return True
