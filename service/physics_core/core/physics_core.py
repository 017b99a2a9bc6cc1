"""PhysicsCore: one sample per robot loop in, the fused state, analysis and telemetry out.

The pipeline per sample: check the inputs (a bad field is dropped and named in health, a bad
pose, speeds or timestamp drops the sample), slip scoring, wheel distrust, the estimator, the
disturbance residual and collision detector, then the analysis. It reads no clock and does no
I/O: every number comes from the samples, so a replay reproduces a live run exactly.
"""

from __future__ import annotations

import enum
import math
from typing import Iterable, Sequence

from physics_core.core import health as _health
from physics_core.core.disturbance import CollisionDetector, DisturbanceEstimator
from physics_core.core.advanced import AdvancedStateEstimator
from physics_core.core.estimator import PhysicalStateEstimator
from physics_core.core.health import InputWatch, PhysicsHealth, sample_age_s
from physics_core.core.numerics import Ema
from physics_core.core.prediction import LaunchStatePredictor, StatePredictor
from physics_core.core.slip import SlipEstimator, hold_distrust
from physics_core.core.telemetry import TelemetryValue
from physics_core.core.types import (
    GRAVITY_MPS2,
    NOMINAL_ANALYSIS,
    ChassisSpeeds,
    LaunchState,
    ModuleState,
    PhysicalRobotState,
    PhysicsAnalysis,
    PhysicsSample,
    Pose2,
    PoseObservation,
    Vector2,
    VelocityObservation,
)
from physics_core.errors import ConfigurationError
from physics_core.models.robot import DrivetrainModel, RobotModel

#: Slip evidence (a fraction of the traction limit) at which the wheels are fully distrusted.
SLIP_EVIDENCE_FULL_DISTRUST = 0.5
#: Wheel-acceleration differences are trusted across at most this gap (s), as the estimator's.
MAX_DIAGNOSTICS_GAP_S = 0.25
#: Wheel-minus-fused speed (m/s) above which the wheels count as running ahead (re-sync check).
RESYNC_GAP_MPS = 0.5
#: The smallest live tipping limit (m/s^2) accepted; the mass tree uses the same floor.
MIN_TIPPING_LIMIT_MPS2 = 1e-3
#: Two samples closer than this (s) are the same loop: NT timestamps have 1 us resolution.
MIN_SAMPLE_SPACING_S = 1e-6

# Plausibility bounds: a value beyond these is a broken sensor or a bad struct, not a robot.
MAX_ABS_TIMESTAMP_S = 1e10
MAX_ABS_POSITION_M = 1e4
MAX_ABS_ANGLE_RAD = 1e6
MAX_ABS_SPEED_MPS = 1e3
MAX_ABS_TURN_RATE_RAD_PER_S = 1e3
MAX_ABS_ACCELERATION_MPS2 = 1e4
_INF = math.inf


class Profile(enum.Enum):
    """How much of the pipeline runs. ADVANCED adds the Kalman estimator (core/advanced.py);
    SYSTEMCORE behaves as BALANCED (reserved) and says so in health."""

    MINIMAL = "MINIMAL"
    BALANCED = "BALANCED"
    ADVANCED = "ADVANCED"
    SYSTEMCORE = "SYSTEMCORE"

    @property
    def slip_enabled(self) -> bool:
        return self is not Profile.MINIMAL

    @property
    def diagnostics_enabled(self) -> bool:
        return self is not Profile.MINIMAL

    @classmethod
    def parse(cls, value: Profile | str) -> Profile:
        if isinstance(value, Profile):
            return value
        try:
            return cls(str(value).upper())
        except ValueError:
            names = ", ".join(p.value for p in cls)
            raise ConfigurationError(f"profile must be one of {names}, got {value!r}") from None


def _bounded(value: object, limit: float) -> float | None:
    """``value`` as a float when it is a finite number within +-limit, else None."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    if -limit <= x <= limit:  # False for NaN
        return x
    return None


def _check_pose(pose: object) -> Pose2 | None:
    """The pose when it is three finite, plausible numbers; None otherwise."""
    try:
        x, y, heading = pose  # type: ignore[misc]
        if (
            -MAX_ABS_POSITION_M <= x <= MAX_ABS_POSITION_M
            and -MAX_ABS_POSITION_M <= y <= MAX_ABS_POSITION_M
            and -MAX_ABS_ANGLE_RAD <= heading <= MAX_ABS_ANGLE_RAD
        ):
            if type(pose) is Pose2:
                return pose
            return Pose2(float(x), float(y), float(heading))
    except (TypeError, ValueError):
        pass
    return None


def _check_speeds(speeds: object) -> ChassisSpeeds | None:
    """The chassis speeds when they are three finite, plausible numbers; None otherwise."""
    try:
        vx, vy, omega = speeds  # type: ignore[misc]
        if (
            -MAX_ABS_SPEED_MPS <= vx <= MAX_ABS_SPEED_MPS
            and -MAX_ABS_SPEED_MPS <= vy <= MAX_ABS_SPEED_MPS
            and -MAX_ABS_TURN_RATE_RAD_PER_S <= omega <= MAX_ABS_TURN_RATE_RAD_PER_S
        ):
            if type(speeds) is ChassisSpeeds:
                return speeds
            return ChassisSpeeds(float(vx), float(vy), float(omega))
    except (TypeError, ValueError):
        pass
    return None


def _check_acceleration(accel: object) -> Vector2 | None:
    try:
        ax, ay = accel  # type: ignore[misc]
        if (
            -MAX_ABS_ACCELERATION_MPS2 <= ax <= MAX_ABS_ACCELERATION_MPS2
            and -MAX_ABS_ACCELERATION_MPS2 <= ay <= MAX_ABS_ACCELERATION_MPS2
        ):
            if type(accel) is Vector2:
                return accel
            return Vector2(float(ax), float(ay))
    except (TypeError, ValueError):
        pass
    return None


def _check_modules(modules: object, expected_count: int) -> Sequence[ModuleState] | str | None:
    """The module states, None for an empty array, or why they cannot be used ("invalid",
    "wrong count"). Each state only has to unpack to (speed m/s, angle rad)."""
    try:
        count = 0
        for speed, angle in modules:  # type: ignore[union-attr, misc]
            if not (
                -MAX_ABS_SPEED_MPS <= speed <= MAX_ABS_SPEED_MPS
                and -MAX_ABS_ANGLE_RAD <= angle <= MAX_ABS_ANGLE_RAD
            ):
                return "invalid"
            count += 1
    except (TypeError, ValueError):
        return "invalid"
    if count == 0:
        return None
    if expected_count and count != expected_count:
        return "wrong count"
    return modules if type(modules) is tuple else tuple(modules)  # type: ignore[arg-type]


class PhysicsCore:
    """The pure Physics Core pipeline; see ``docs/core.md`` for what each output means."""

    def __init__(
        self,
        robot: RobotModel,
        module_positions_m: Iterable[tuple[float, float]] | None = None,
        profile: Profile | str = Profile.BALANCED,
        release_delay_s: float = 0.0,
        pose_outlier_gate_m: float = 1.0,
        expected_inputs: Iterable[str] = frozenset(),
    ) -> None:
        if robot is None:
            raise ConfigurationError(
                "PhysicsCore.robot: a RobotModel is required - build one from the [robot] table"
            )
        if not (release_delay_s >= 0.0) or math.isinf(release_delay_s):
            raise ConfigurationError(
                f"PhysicsCore.release_delay_s: must be a finite number >= 0 s, got {release_delay_s}"
            )
        if not (pose_outlier_gate_m > 0.0):
            raise ConfigurationError(
                f"PhysicsCore.pose_outlier_gate_m: must be > 0 m, got {pose_outlier_gate_m}"
            )
        expected = frozenset(expected_inputs)
        unknown = sorted(expected - set(_health.OPTIONAL_INPUTS))
        if unknown:
            raise ConfigurationError(
                f"PhysicsCore.expected_inputs: unknown input(s) {', '.join(unknown)}; expected "
                f"a subset of {', '.join(_health.OPTIONAL_INPUTS)}"
            )
        positions: tuple[tuple[float, float], ...] | None = None
        if module_positions_m is not None:
            positions = tuple(tuple(p) for p in module_positions_m)  # type: ignore[misc]
            for i, p in enumerate(positions):
                if len(p) != 2 or not all(math.isfinite(float(c)) for c in p):
                    raise ConfigurationError(
                        f"PhysicsCore.module_positions_m[{i}]: expected a finite (x, y) in metres, "
                        f"got {p!r}"
                    )
            positions = tuple((float(x), float(y)) for x, y in positions) or None
        self.robot_model = robot
        self.profile = Profile.parse(profile)
        self.release_delay_s = float(release_delay_s)
        self.pose_outlier_gate_m = float(pose_outlier_gate_m)
        self.module_positions_m = positions
        self._drivetrain = DrivetrainModel(robot)
        self._traction_limit_mps2 = self._drivetrain.max_traction_acceleration_mps2()
        self._static_tipping_limit_mps2 = self._drivetrain.max_tipping_acceleration_mps2()
        self._tipping_limit_mps2 = self._static_tipping_limit_mps2
        # Slip evidence is a fraction of mu*g. An unexplained shortfall of half a g is conclusive
        # on any robot (the IMU's noise is a fraction of that), so a robot gripping better than
        # mu 1 is not made to show more before its wheels are distrusted: at mu 1.3 the reference
        # never fully distrusted them in validation scenario 1 (5%). Exactly 1/0.5 for mu <= 1.
        limit = self._traction_limit_mps2
        self._evidence_to_distrust = (
            limit / (limit if limit <= GRAVITY_MPS2 else GRAVITY_MPS2)
        ) / SLIP_EVIDENCE_FULL_DISTRUST

        self._estimator: PhysicalStateEstimator | AdvancedStateEstimator = (
            AdvancedStateEstimator() if self.profile is Profile.ADVANCED else PhysicalStateEstimator()
        )
        self._advanced = isinstance(self._estimator, AdvancedStateEstimator)
        self._predictor = StatePredictor()
        self._launch_predictor = LaunchStatePredictor(self.release_delay_s)
        self._slip = (
            SlipEstimator(positions) if self.profile.slip_enabled and positions else None
        )
        self._module_count = len(positions) if positions else 0
        if self.profile.diagnostics_enabled:
            self._disturbance: DisturbanceEstimator | None = DisturbanceEstimator(
                self._drivetrain, smoothing=0.4
            )
            self._collisions: CollisionDetector | None = CollisionDetector(self._disturbance)
        else:
            self._disturbance = None
            self._collisions = None
        self._wheel_ax = Ema(0.25)
        self._wheel_ay = Ema(0.25)

        self._watch = InputWatch(expected)
        self.rejected_observation_count = 0
        self._last_rejection_m: float | None = None
        self.dropped_sample_count = 0
        self.clock_reset_count = 0
        self._notice_t: float | None = None
        self._reset_pipeline()

    # --- lifecycle -------------------------------------------------------------------------

    def _reset_pipeline(self) -> None:
        self._estimator.reset()
        if self._slip is not None:
            self._slip.reset()
        if self._disturbance is not None:
            self._disturbance.reset()
        if self._collisions is not None:
            self._collisions.reset()
        self._wheel_ax.reset()
        self._wheel_ay.reset()
        self._analysis = NOMINAL_ANALYSIS
        self._slip_factor = 0.0
        self._held_distrust = 0.0
        self._last_sample_t: float | None = None
        self._last_diagnostics_t: float | None = None
        self._prev_kin_x = 0.0
        self._prev_kin_y = 0.0
        self._last_kin_x = 0.0  # the last sample's wheel velocity, field frame, m/s
        self._last_kin_y = 0.0

    def reset(self) -> None:
        """Back to the unknown state. The rejection count and the input history are kept."""
        self._reset_pipeline()
        self._notice_t = None

    # --- the pipeline ----------------------------------------------------------------------

    def update(self, sample: PhysicsSample) -> PhysicalRobotState:
        """Run one loop; a bad sample is dropped (and named in health), never raised."""
        checked = self._check_sample(sample)
        if checked is None:
            return self._estimator.state
        t, pose, speeds, raw_modules, raw_accel, raw_yaw, last_t = checked
        problems = self._watch.problems  # (read live below: the checks may add and clear entries)
        if problems:
            self._watch.sample_accepted()

        heading = pose[2]
        cos_h = math.cos(heading)
        sin_h = math.sin(heading)
        rvx, rvy, romega = speeds
        kin_x = rvx * cos_h - rvy * sin_h  # the wheels' velocity, field frame
        kin_y = rvx * sin_h + rvy * cos_h
        wheel_dvx = kin_x - self._last_kin_x
        wheel_dvy = kin_y - self._last_kin_y
        self._last_kin_x = kin_x
        self._last_kin_y = kin_y

        modules = self._check_module_states(raw_modules, t, problems)
        accel = self._check_accelerometer(raw_accel, t, last_t, wheel_dvx, wheel_dvy, problems)
        yaw = self._check_yaw_rate(raw_yaw, t, romega, problems)

        # Slip stage: scored against the raw sample speeds, as the reference does.
        slip = self._slip
        slip_factor = slip.update(modules, speeds) if slip is not None and modules is not None else 0.0
        distrust = self._wheel_distrust(slip_factor)

        # The IMU acceleration in the field frame, rotated once for the estimator and the diagnostics.
        if accel is not None:
            rax, ray = accel
            mx = rax * cos_h - ray * sin_h
            my = rax * sin_h + ray * cos_h
        else:
            mx = my = 0.0
        if self._advanced:
            state = self._estimator.update(t, pose, speeds, accel, yaw, distrust)
        else:
            state = self._estimator.update_field(  # type: ignore[union-attr]
                t, pose, kin_x, kin_y, mx, my, accel is not None, yaw, distrust
            )

        event = None
        if self._disturbance is not None and accel is not None:
            event = self._update_diagnostics(t, kin_x, kin_y, mx, my, state)
        self._analysis = self._analysis_of(state, slip_factor, event)
        self._slip_factor = slip_factor
        self._last_sample_t = t
        return state

    def _check_sample(self, sample: PhysicsSample) -> tuple | None:
        """(time, pose, speeds, the three optional inputs unchecked, the last sample's time) of a
        usable sample; None for one dropped (a bad time, pose or speeds, named in health) or
        repeated. A robot clock that went back restarts the pipeline here."""
        try:
            t = sample.timestamp_s
            raw_pose = sample.pose
            raw_speeds = sample.robot_speeds
            optional = (sample.module_states, sample.robot_acceleration_mps2, sample.yaw_rate_rad_per_s)
        except AttributeError:
            return self._drop(_health.TIMESTAMP)
        try:
            if not (-MAX_ABS_TIMESTAMP_S <= t <= MAX_ABS_TIMESTAMP_S):  # False for NaN
                return self._drop(_health.TIMESTAMP)
        except (TypeError, ValueError):
            return self._drop(_health.TIMESTAMP)
        t = float(t)
        pose = _check_pose(raw_pose)
        if pose is None:
            return self._drop(_health.POSE)
        speeds = _check_speeds(raw_speeds)
        if speeds is None:
            return self._drop(_health.CHASSIS_SPEEDS)
        last_t = self._last_sample_t
        if last_t is not None:
            gap = t - last_t
            if gap < 0.0:
                self._restart_after_clock_reset(t)
            elif gap < MIN_SAMPLE_SPACING_S:
                # The same loop delivered twice: not a restart, just dropped and counted.
                self.dropped_sample_count += 1
                return None
        return (t, pose, speeds, *optional, last_t)

    def _check_module_states(self, raw: object, t: float, problems: dict) -> Sequence[ModuleState] | None:
        """This loop's module states, or None (absent, empty or unusable: named in health)."""
        if raw is None:
            return None
        watch = self._watch
        modules = _check_modules(raw, self._module_count)
        if modules is None:
            return None  # an empty array: no module states this loop
        if type(modules) is str:
            watch.rejected(_health.MODULE_STATES, modules)
            return None
        watch.last_seen_s[_health.MODULE_STATES] = t
        if problems:
            watch.arrived(_health.MODULE_STATES, t)
        return modules

    def _check_accelerometer(self, raw: object, t: float, last_t: float | None, wheel_dvx: float,
                             wheel_dvy: float, problems: dict) -> Vector2 | None:
        """This loop's IMU acceleration (robot frame), or None (absent, invalid or frozen: named
        in health). ``wheel_dv*`` is the wheels' velocity change since ``last_t``, field frame."""
        if raw is None:
            return None
        watch = self._watch
        accel = _check_acceleration(raw)
        if accel is None:
            watch.rejected(_health.ACCELEROMETER, "invalid")
            return None
        watch.last_seen_s[_health.ACCELEROMETER] = t
        if problems:
            watch.arrived(_health.ACCELEROMETER, t)
        exactly_zero = accel[0] == 0.0 and accel[1] == 0.0
        if exactly_zero or problems:
            # The wheels' raw acceleration, for the frozen-input check only (the diagnostics
            # smooth their own).
            wheel_accel_mps2 = 0.0
            if last_t is not None:
                dt = t - last_t
                if 0.0 < dt <= MAX_DIAGNOSTICS_GAP_S:
                    wheel_accel_mps2 = math.hypot(wheel_dvx, wheel_dvy) / dt
            if watch.check_accelerometer_frozen(exactly_zero, wheel_accel_mps2):
                return None  # a frozen accelerometer would hold the estimate still
        return accel

    def _check_yaw_rate(self, raw: object, t: float, wheel_turn_rate_rad_per_s: float, problems: dict) -> float:
        """This loop's yaw rate (rad/s): the gyro's, the wheels' turn rate while the gyro is
        frozen, 0 when absent or invalid (named in health)."""
        if raw is None:
            return 0.0
        watch = self._watch
        try:
            valid = -MAX_ABS_TURN_RATE_RAD_PER_S <= raw <= MAX_ABS_TURN_RATE_RAD_PER_S  # type: ignore[operator]
        except (TypeError, ValueError):
            valid = False
        if not valid:
            watch.rejected(_health.YAW_RATE, "invalid")
            return 0.0
        yaw = float(raw)  # type: ignore[arg-type]
        watch.last_seen_s[_health.YAW_RATE] = t
        if problems:
            watch.arrived(_health.YAW_RATE, t)
        exactly_zero = yaw == 0.0
        if (exactly_zero or problems) and watch.check_yaw_rate_frozen(exactly_zero, wheel_turn_rate_rad_per_s):
            return wheel_turn_rate_rad_per_s  # the wheels' turn rate is a better guess than a stuck gyro
        return yaw

    def _wheel_distrust(self, slip_factor: float) -> float:
        """How far (0-1) the estimator should distrust the wheels: the slip score or the
        disturbance split's slip evidence, whichever is larger, re-trusted only as they rejoin."""
        disturbance = self._disturbance
        if disturbance is None:
            return slip_factor
        evidence = disturbance.slip_evidence * self._evidence_to_distrust
        if evidence > 1.0:
            evidence = 1.0
        distrust = slip_factor if slip_factor >= evidence else evidence
        held = self._held_distrust
        if distrust < held and not self._advanced:
            # Re-trust slipping wheels only as they rejoin the IMU (core/slip.py); ADVANCED
            # judges the velocity mismatch itself and holds its BALANCED twin's distrust.
            distrust = hold_distrust(distrust, held, self._estimator.sensor_disagreement_mps)
        self._held_distrust = distrust
        return distrust

    def _update_diagnostics(self, t: float, kin_x: float, kin_y: float, mx: float, my: float,
                            state: PhysicalRobotState) -> object:
        """Feed the disturbance split the wheels' and the IMU's field accelerations; the
        collision detector's new event, if any."""
        disturbance = self._disturbance
        last_diag = self._last_diagnostics_t
        has_history = False
        if last_diag is not None:
            dt = t - last_diag
            if 0.0 < dt <= MAX_DIAGNOSTICS_GAP_S:
                raw_ax = (kin_x - self._prev_kin_x) / dt
                raw_ay = (kin_y - self._prev_kin_y) / dt
                if self._advanced:
                    # ADVANCED knows when slipping wheels are re-gaining grip (core/advanced.py).
                    raw_ax, raw_ay = self._estimator.diagnostic_wheel_acceleration(raw_ax, raw_ay)  # type: ignore[union-attr]
                wheel_ax = self._wheel_ax.update(raw_ax)
                wheel_ay = self._wheel_ay.update(raw_ay)
                has_history = True
        if not has_history:
            self._wheel_ax.reset()
            self._wheel_ay.reset()
        self._prev_kin_x = kin_x
        self._prev_kin_y = kin_y
        self._last_diagnostics_t = t
        if has_history:
            # Wheels running ahead of the fused velocity that now fall back toward it faster
            # than the IMU says the chassis moves that way are re-gaining grip: their drop in
            # speed is the tread catching the carpet, not the chassis braking, so the IMU's
            # acceleration against it is no evidence of a hit. The reference counted it as
            # impact evidence and reported a collision at the end of every hard launch.
            gap_x = kin_x - state.field_velocity[0]
            gap_y = kin_y - state.field_velocity[1]
            resync = (
                gap_x * gap_x + gap_y * gap_y > RESYNC_GAP_MPS * RESYNC_GAP_MPS
                and wheel_ax * gap_x + wheel_ay * gap_y < mx * gap_x + my * gap_y
            )
            disturbance.update_xy(wheel_ax, wheel_ay, mx, my, not resync)  # type: ignore[union-attr]
        else:
            # No wheel history (first IMU sample, or after a gap): nothing to compare the
            # IMU against, so it is taken to agree with the wheels for this one loop. The
            # reference compared it with zero, which reported a launch from rest as a hit.
            disturbance.update_xy(mx, my, mx, my)  # type: ignore[union-attr]
        return self._collisions.update(t)  # type: ignore[union-attr]

    def _analysis_of(self, state: PhysicalRobotState, slip_factor: float, event: object) -> PhysicsAnalysis:
        """This loop's analysis: slip, the use of the traction and tipping limits, the push, the hit."""
        accel_vec = state.field_acceleration_mps2
        accel_norm = math.hypot(accel_vec[0], accel_vec[1])
        slip = self._slip
        peak, worst = (slip.peak_slip, slip.worst_module) if slip is not None else (0.0, -1)
        disturbance = self._disturbance
        if disturbance is not None:
            magnitude = disturbance.magnitude_mps2
            direction = disturbance.direction_rad
            last_collision = event if event is not None else self._collisions.last_event  # type: ignore[union-attr]
        else:
            magnitude = 0.0
            direction = 0.0
            last_collision = None
        return PhysicsAnalysis(
            slip_factor,
            peak,
            worst,
            accel_norm / self._traction_limit_mps2,
            accel_norm / self._tipping_limit_mps2,
            magnitude,
            magnitude / self._traction_limit_mps2,
            direction,
            last_collision,
        )

    # --- input checks (each drops only its own field) ---------------------------------------

    def _drop(self, name: str) -> None:
        """Count a dropped sample and name its bad part in health."""
        self.dropped_sample_count += 1
        self._watch.rejected(name, "invalid")

    def _restart_after_clock_reset(self, t: float) -> None:
        """The robot clock went backwards (a reboot): start over from this sample, and say so."""
        self._reset_pipeline()
        self._watch.clock_restarted(t)
        self.clock_reset_count += 1
        self._notice_t = t

    # --- observations ----------------------------------------------------------------------

    def observe(self, observation: object) -> bool:
        """Hand the core a piece of evidence; True when it was used. Bad values return False."""
        if observation is None:
            return False
        stamp = _bounded(getattr(observation, "timestamp_s", None), MAX_ABS_TIMESTAMP_S)
        if stamp is None:
            return False
        estimator = self._estimator
        if isinstance(observation, VelocityObservation):
            velocity = observation.field_velocity_mps
            try:
                vx = _bounded(velocity[0], MAX_ABS_SPEED_MPS)
                vy = _bounded(velocity[1], MAX_ABS_SPEED_MPS)
            except (TypeError, IndexError):
                return False
            std = _bounded(observation.std_dev_mps, MAX_ABS_SPEED_MPS)
            if vx is None or vy is None or std is None:
                return False
            return estimator.apply_velocity_observation(Vector2(vx, vy), std)
        if isinstance(observation, PoseObservation):
            pose = _check_pose(observation.pose)
            if pose is None:
                return False
            self._watch.arrived(_health.VISION, stamp)
            if estimator.initialized:
                current = estimator.state.pose
                distance = math.hypot(pose[0] - current[0], pose[1] - current[1])
                if distance > self.pose_outlier_gate_m:
                    self.rejected_observation_count += 1
                    self._last_rejection_m = distance
                    return False
            estimator.record_absolute_fix(stamp)
            return True
        # Range, bearing, contact or a caller-defined observation: an absolute fix, ungated.
        self._watch.arrived(_health.VISION, stamp)
        estimator.record_absolute_fix(stamp)
        return True

    # --- questions -------------------------------------------------------------------------

    def state(self) -> PhysicalRobotState:
        return self._estimator.state

    def analyze(self) -> PhysicsAnalysis:
        return self._analysis

    def predict(self, horizon_s: float) -> PhysicalRobotState:
        """The state ``horizon_s`` after the last sample (clamped to [0, 1] s; NaN means 0)."""
        h = _bounded(horizon_s, math.inf)
        if h is None:
            h = math.inf if horizon_s == math.inf else 0.0
        return self._predictor.predict(self._estimator.state, h)

    def predict_launch_state(self, extra_delay_s: float = 0.0) -> LaunchState:
        """The state at release: the configured delay plus ``extra_delay_s`` (NaN means 0)."""
        extra = _bounded(extra_delay_s, _INF)
        if extra is None:
            extra = _INF if extra_delay_s == _INF else 0.0
        return self._launch_predictor.predict(self._estimator.state, extra)

    def health(self, now_s: float) -> PhysicsHealth:
        """``now_s`` is the robot clock (the same time base as the samples)."""
        last_t = self._last_sample_t
        notice = None
        if self._notice_t is not None and last_t is not None:
            if last_t - self._notice_t < _health.NOTICE_HOLD_S:
                notice = _health.CLOCK_WENT_BACK
        now = _bounded(now_s, _INF)
        age = sample_age_s(math.nan if now is None else now, last_t)
        if self._advanced:
            profile, detail = self._estimator.health_profile()
        elif self.profile is Profile.SYSTEMCORE:  # reserved, runs BALANCED: health names what runs
            profile, detail = Profile.BALANCED.value, ", SYSTEMCORE is reserved"
        else:
            profile, detail = self.profile.value, ""
        return PhysicsHealth(
            self._estimator.initialized,
            age,
            profile,
            self._watch.degraded(last_t),
            notice,
            self.dropped_sample_count,
            detail,
        )

    def drivetrain_model(self) -> DrivetrainModel:
        return self._drivetrain

    def set_tipping_limit_mps2(self, limit_mps2: float | None) -> None:
        """The live tipping limit (m/s^2) from the mass tree, used from the next update on.

        None, NaN or infinity means the static DrivetrainModel limit. A finite limit below
        1e-3 m/s^2 (the centre of mass at or past the support edge) is raised to 1e-3, so any
        acceleration reads as far over the limit while TippingUsage stays finite."""
        value = _bounded(limit_mps2, math.inf) if limit_mps2 is not None else None
        if value is None or math.isinf(value):
            self._tipping_limit_mps2 = self._static_tipping_limit_mps2
        elif value < MIN_TIPPING_LIMIT_MPS2:
            self._tipping_limit_mps2 = MIN_TIPPING_LIMIT_MPS2
        else:
            self._tipping_limit_mps2 = value

    @property
    def tipping_limit_mps2(self) -> float:
        return self._tipping_limit_mps2

    @property
    def sensor_disagreement_mps(self) -> float:
        return self._estimator.sensor_disagreement_mps

    # --- telemetry -------------------------------------------------------------------------

    def telemetry(self) -> list[TelemetryValue]:
        """This frame's topics (CONTRACT 4.1), suffixes relative to the output root.

        Empty until the first update after construction or reset, as the reference publishes
        nothing before then; every value is finite.
        """
        estimator = self._estimator
        if not estimator.initialized:
            return []
        state = estimator.state
        quality = state.quality
        analysis = self._analysis
        pose = state.pose
        velocity = state.field_velocity
        vx = velocity[0]
        vy = velocity[1]
        accel = state.field_acceleration_mps2
        pose_value = (pose[0], pose[1], pose[2])
        out = [
            TelemetryValue("Pose", "struct:Pose2d", pose_value),
            TelemetryValue("PoseArray", "double[]", pose_value),
            TelemetryValue("Velocity/X", "double", vx, "mps"),
            TelemetryValue("Velocity/Y", "double", vy, "mps"),
            TelemetryValue("Speed", "double", math.hypot(vx, vy), "mps"),
            TelemetryValue("Acceleration", "double", math.hypot(accel[0], accel[1]), "mps2"),
            TelemetryValue("Quality/Confidence", "double", quality.confidence),
            TelemetryValue("Quality/Level", "string", quality.level.value),
            TelemetryValue("Quality/TranslationStdDev", "double", quality.translation_std_m, "m"),
            TelemetryValue("Quality/Reason", "string", quality.reason),
            TelemetryValue("Slip/Factor", "double", self._slip_factor),
            TelemetryValue("Slip/Peak", "double", analysis.peak_slip),
            TelemetryValue("Slip/WorstModule", "int", analysis.worst_module),
        ]
        if self._slip is not None:
            out.append(TelemetryValue("Slip/ModuleScores", "double[]", self._slip.module_scores))
        out += [
            TelemetryValue("TractionUsage", "double", analysis.traction_usage),
            TelemetryValue("TippingUsage", "double", analysis.tipping_usage),
            TelemetryValue("Disturbance/MpsSq", "double", analysis.disturbance_mps2, "mps2"),
            TelemetryValue("Disturbance/Fraction", "double", analysis.disturbance_fraction),
            TelemetryValue("Disturbance/Degrees", "double", math.degrees(analysis.disturbance_direction_rad)),
            TelemetryValue("SensorDisagreement", "double", estimator.sensor_disagreement_mps, "mps"),
            TelemetryValue("Status", "string", analysis.describe()),
        ]
        collision = self._collisions.last_event if self._collisions is not None else None
        if collision is not None:
            out += [
                TelemetryValue("Collision/Timestamp", "double", collision.timestamp_s, "s"),
                TelemetryValue("Collision/MpsSq", "double", collision.magnitude_mps2, "mps2"),
                TelemetryValue("Collision/Newtons", "double", collision.peak_force_n),
            ]
        if self._last_rejection_m is not None:
            out += [
                TelemetryValue("RejectedObservations", "int", self.rejected_observation_count),
                TelemetryValue("LastRejectionMeters", "double", self._last_rejection_m, "m"),
            ]
        return out
