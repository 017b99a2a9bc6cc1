"""PhysicsCore: one sample per robot loop in, the fused state, analysis and telemetry out.

The pipeline per sample: check the inputs (a bad field is dropped and named in health, a bad
pose, speeds or timestamp drops the sample), slip scoring, wheel distrust, the estimator, the
disturbance residual and collision detector, then the analysis. It reads no clock and does no
I/O: every number comes from the samples, so a replay reproduces a live run exactly.
"""

from __future__ import annotations

import enum
import math
from typing import Iterable

from physics_core.core import health as _health
from physics_core.core.disturbance import CollisionDetector, DisturbanceEstimator
from physics_core.core.advanced import AdvancedStateEstimator
from physics_core.core.estimator import PhysicalStateEstimator
from physics_core.core.health import InputWatch, PhysicsHealth, sample_age_s
from physics_core.core.numerics import Ema
from physics_core.core.prediction import LaunchStatePredictor, StatePredictor
from physics_core.core.slip import SlipEstimator
from physics_core.core.telemetry import TelemetryValue
from physics_core.core.types import (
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
#: Two samples closer than this (s) are the same loop: NT timestamps have 1 us resolution.
MIN_SAMPLE_SPACING_S = 1e-6

# Plausibility bounds: a value beyond these is a broken sensor or a bad struct, not a robot.
MAX_ABS_TIMESTAMP_S = 1e10
MAX_ABS_POSITION_M = 1e4
MAX_ABS_ANGLE_RAD = 1e6
MAX_ABS_SPEED_MPS = 1e3
MAX_ABS_TURN_RATE_RAD_PER_S = 1e3
MAX_ABS_ACCELERATION_MPS2 = 1e4

_DEG_PER_RAD = 180.0 / math.pi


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

        self._estimator: PhysicalStateEstimator | AdvancedStateEstimator = (
            AdvancedStateEstimator() if self.profile is Profile.ADVANCED else PhysicalStateEstimator()
        )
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
        self._last_sample_t: float | None = None
        self._last_diagnostics_t: float | None = None
        self._prev_kin_x = 0.0
        self._prev_kin_y = 0.0
        self._prev_wheel: tuple[float, float, float] | None = None  # (t, vx, vy) field frame

    def reset(self) -> None:
        """Back to the unknown state. The rejection count and the input history are kept."""
        self._reset_pipeline()
        self._notice_t = None

    # --- the pipeline ----------------------------------------------------------------------

    def update(self, sample: PhysicsSample) -> PhysicalRobotState:
        """Run one loop; a bad sample is dropped (and named in health), never raised."""
        watch = self._watch
        t = _bounded(getattr(sample, "timestamp_s", None), MAX_ABS_TIMESTAMP_S)
        if t is None:
            return self._drop(None, "timestamp")
        pose = self._check_pose(getattr(sample, "pose", None))
        if pose is None:
            return self._drop(t, "pose")
        speeds = self._check_speeds(getattr(sample, "robot_speeds", None))
        if speeds is None:
            return self._drop(t, "chassis speeds")
        last_t = self._last_sample_t
        if last_t is not None:
            gap = t - last_t
            if gap < 0.0:
                self._restart_after_clock_reset(t)
            elif gap < MIN_SAMPLE_SPACING_S:
                # The same loop delivered twice: not a restart, just dropped and counted.
                self.dropped_sample_count += 1
                return self._estimator.state
        if watch.problems:
            watch.sample_accepted()

        heading = pose[2]
        cos_h = math.cos(heading)
        sin_h = math.sin(heading)
        rvx, rvy, romega = speeds
        kin_x = rvx * cos_h - rvy * sin_h
        kin_y = rvx * sin_h + rvy * cos_h
        prev = self._prev_wheel
        wheel_accel_mps2 = 0.0
        if prev is not None:
            dt = t - prev[0]
            if 0.0 < dt <= MAX_DIAGNOSTICS_GAP_S:
                wheel_accel_mps2 = math.hypot(kin_x - prev[1], kin_y - prev[2]) / dt
        self._prev_wheel = (t, kin_x, kin_y)

        modules = self._check_modules(getattr(sample, "module_states", None), t)
        accel = self._check_acceleration(getattr(sample, "robot_acceleration_mps2", None), t)
        if accel is not None and watch.check_accelerometer_frozen(
            accel[0] == 0.0 and accel[1] == 0.0, wheel_accel_mps2
        ):
            accel = None  # a frozen accelerometer would hold the estimate still: ignore it
        yaw = self._check_yaw_rate(getattr(sample, "yaw_rate_rad_per_s", None), t)
        if yaw is None:
            yaw = 0.0
        elif watch.check_yaw_rate_frozen(yaw == 0.0, romega):
            yaw = romega  # the wheels' turn rate is a better guess than a stuck gyro

        # Slip stage: scored against the raw sample speeds, as the reference does.
        slip = self._slip
        if slip is not None and modules is not None:
            slip_factor = slip.update(modules, speeds)
        else:
            slip_factor = 0.0
        disturbance = self._disturbance
        if disturbance is None:
            distrust = slip_factor
        else:
            evidence = disturbance.slip_evidence / SLIP_EVIDENCE_FULL_DISTRUST
            if evidence > 1.0:
                evidence = 1.0
            distrust = slip_factor if slip_factor >= evidence else evidence

        state = self._estimator.update(t, pose, speeds, accel, yaw, distrust)

        event = None
        if disturbance is not None and accel is not None:
            last_diag = self._last_diagnostics_t
            has_history = False
            if last_diag is not None:
                dt = t - last_diag
                if 0.0 < dt <= MAX_DIAGNOSTICS_GAP_S:
                    wheel_ax = self._wheel_ax.update((kin_x - self._prev_kin_x) / dt)
                    wheel_ay = self._wheel_ay.update((kin_y - self._prev_kin_y) / dt)
                    has_history = True
            if not has_history:
                self._wheel_ax.reset()
                self._wheel_ay.reset()
            self._prev_kin_x = kin_x
            self._prev_kin_y = kin_y
            self._last_diagnostics_t = t
            rax, ray = accel
            measured = (rax * cos_h - ray * sin_h, rax * sin_h + ray * cos_h)
            if has_history:
                disturbance.update((wheel_ax, wheel_ay), measured)
            else:
                # No wheel history (first IMU sample, or after a gap): nothing to compare the
                # IMU against, so it is taken to agree with the wheels for this one loop. The
                # reference compared it with zero, which reported a launch from rest as a hit.
                disturbance.update(measured, measured)
            event = self._collisions.update(t)  # type: ignore[union-attr]

        accel_vec = state.field_acceleration_mps2
        accel_norm = math.hypot(accel_vec[0], accel_vec[1])
        if slip is not None:
            peak = slip.peak_slip
            worst = slip.worst_module
        else:
            peak = 0.0
            worst = -1
        if disturbance is not None:
            magnitude = disturbance.magnitude_mps2
            direction = disturbance.direction_rad
            last_collision = event if event is not None else self._collisions.last_event  # type: ignore[union-attr]
        else:
            magnitude = 0.0
            direction = 0.0
            last_collision = None
        self._analysis = PhysicsAnalysis(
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
        self._slip_factor = slip_factor
        self._last_sample_t = t
        return state

    # --- input checks (each drops only its own field) ---------------------------------------

    def _drop(self, t: float | None, name: str) -> PhysicalRobotState:
        self.dropped_sample_count += 1
        self._watch.rejected(name, "invalid")
        return self._estimator.state

    @staticmethod
    def _check_pose(pose: object) -> Pose2 | None:
        try:
            x, y, heading = pose  # type: ignore[misc]
        except (TypeError, ValueError):
            return None
        x = _bounded(x, MAX_ABS_POSITION_M)
        y = _bounded(y, MAX_ABS_POSITION_M)
        heading = _bounded(heading, MAX_ABS_ANGLE_RAD)
        if x is None or y is None or heading is None:
            return None
        return pose if type(pose) is Pose2 else Pose2(x, y, heading)  # type: ignore[return-value]

    @staticmethod
    def _check_speeds(speeds: object) -> ChassisSpeeds | None:
        try:
            vx, vy, omega = speeds  # type: ignore[misc]
        except (TypeError, ValueError):
            return None
        vx = _bounded(vx, MAX_ABS_SPEED_MPS)
        vy = _bounded(vy, MAX_ABS_SPEED_MPS)
        omega = _bounded(omega, MAX_ABS_TURN_RATE_RAD_PER_S)
        if vx is None or vy is None or omega is None:
            return None
        if type(speeds) is ChassisSpeeds:
            return speeds  # type: ignore[return-value]
        return ChassisSpeeds(vx, vy, omega)

    def _check_modules(self, modules: object, t: float) -> tuple[ModuleState, ...] | None:
        if not modules:
            return None
        watch = self._watch
        try:
            count = len(modules)  # type: ignore[arg-type]
            checked = []
            for module in modules:  # type: ignore[union-attr]
                speed, angle = module
                speed = _bounded(speed, MAX_ABS_SPEED_MPS)
                angle = _bounded(angle, MAX_ABS_ANGLE_RAD)
                if speed is None or angle is None:
                    watch.rejected(_health.MODULE_STATES, "invalid")
                    return None
                checked.append(module if type(module) is ModuleState else ModuleState(speed, angle))
        except (TypeError, ValueError):
            watch.rejected(_health.MODULE_STATES, "invalid")
            return None
        if self._module_count and count != self._module_count:
            watch.rejected(_health.MODULE_STATES, "wrong count")
            return None
        watch.arrived(_health.MODULE_STATES, t)
        return tuple(checked)

    def _check_acceleration(self, accel: object, t: float) -> Vector2 | None:
        if accel is None:
            return None
        try:
            ax, ay = accel  # type: ignore[misc]
        except (TypeError, ValueError):
            ax = ay = None
        ax = _bounded(ax, MAX_ABS_ACCELERATION_MPS2)
        ay = _bounded(ay, MAX_ABS_ACCELERATION_MPS2)
        if ax is None or ay is None:
            self._watch.rejected(_health.ACCELEROMETER, "invalid")
            return None
        self._watch.arrived(_health.ACCELEROMETER, t)
        return accel if type(accel) is Vector2 else Vector2(ax, ay)  # type: ignore[return-value]

    def _check_yaw_rate(self, yaw: object, t: float) -> float | None:
        if yaw is None:
            return None
        value = _bounded(yaw, MAX_ABS_TURN_RATE_RAD_PER_S)
        if value is None:
            self._watch.rejected(_health.YAW_RATE, "invalid")
            return None
        self._watch.arrived(_health.YAW_RATE, t)
        return value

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
            pose = self._check_pose(observation.pose)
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
        extra = _bounded(extra_delay_s, math.inf)
        if extra is None:
            extra = math.inf if extra_delay_s == math.inf else 0.0
        return self._launch_predictor.predict(self._estimator.state, extra)

    def health(self, now_s: float) -> PhysicsHealth:
        """``now_s`` is the robot clock (the same time base as the samples)."""
        last_t = self._last_sample_t
        notice = None
        if self._notice_t is not None and last_t is not None:
            if last_t - self._notice_t < _health.NOTICE_HOLD_S:
                notice = _health.CLOCK_WENT_BACK
        now = _bounded(now_s, math.inf)
        if isinstance(self._estimator, AdvancedStateEstimator):
            profile, detail = self._estimator.health_profile()
        else:
            # SYSTEMCORE is reserved and runs BALANCED: health names what actually runs.
            if self.profile is Profile.SYSTEMCORE:
                profile, detail = Profile.BALANCED.value, ", SYSTEMCORE is reserved"
            else:
                profile, detail = self.profile.value, ""
        return PhysicsHealth(
            running=self._estimator.initialized,
            sample_age_s=sample_age_s(now if now is not None else math.nan, last_t),
            profile=profile,
            profile_detail=detail,
            degraded_inputs=self._watch.degraded(last_t),
            notice=notice,
            dropped_samples=self.dropped_sample_count,
        )

    def drivetrain_model(self) -> DrivetrainModel:
        return self._drivetrain

    def set_tipping_limit_mps2(self, limit_mps2: float | None) -> None:
        """The live tipping limit from the mass tree; None, or a value that is not a positive
        finite number, means the static DrivetrainModel limit."""
        value = _bounded(limit_mps2, math.inf) if limit_mps2 is not None else None
        if value is None or not (value > 0.0) or math.isinf(value):
            self._tipping_limit_mps2 = self._static_tipping_limit_mps2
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
        out = [
            TelemetryValue("Pose", "struct:Pose2d", (pose[0], pose[1], pose[2])),
            TelemetryValue("PoseArray", "double[]", (pose[0], pose[1], pose[2])),
            TelemetryValue("Velocity/X", "double", velocity[0], "mps"),
            TelemetryValue("Velocity/Y", "double", velocity[1], "mps"),
            TelemetryValue("Speed", "double", state.speed_mps, "mps"),
            TelemetryValue("Acceleration", "double", state.acceleration_mps2, "mps2"),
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
        out.extend(
            (
                TelemetryValue("TractionUsage", "double", analysis.traction_usage),
                TelemetryValue("TippingUsage", "double", analysis.tipping_usage),
                TelemetryValue("Disturbance/MpsSq", "double", analysis.disturbance_mps2, "mps2"),
                TelemetryValue("Disturbance/Fraction", "double", analysis.disturbance_fraction),
                TelemetryValue(
                    "Disturbance/Degrees",
                    "double",
                    analysis.disturbance_direction_rad * _DEG_PER_RAD,
                ),
                TelemetryValue(
                    "SensorDisagreement", "double", estimator.sensor_disagreement_mps, "mps"
                ),
                TelemetryValue("Status", "string", analysis.describe()),
            )
        )
        collision = self._collisions.last_event if self._collisions is not None else None
        if collision is not None:
            out.extend(
                (
                    TelemetryValue("Collision/Timestamp", "double", collision.timestamp_s, "s"),
                    TelemetryValue("Collision/MpsSq", "double", collision.magnitude_mps2, "mps2"),
                    TelemetryValue("Collision/Newtons", "double", collision.peak_force_n),
                )
            )
        if self._last_rejection_m is not None:
            out.append(
                TelemetryValue("RejectedObservations", "int", self.rejected_observation_count)
            )
            out.append(TelemetryValue("LastRejectionMeters", "double", self._last_rejection_m, "m"))
        return out
