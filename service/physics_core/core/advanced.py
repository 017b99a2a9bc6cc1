"""The ADVANCED estimator: a Kalman filter over field velocity, accelerometer bias and wheel scale.

The complementary observer (BALANCED) weights the wheels 0.98 unless the slip evidence says
otherwise, and that evidence is an acceleration mismatch: wheels that spin up and then hold
their speed ahead of a chassis held back by traction look trustworthy again within a few loops.
This filter instead carries five states, ``(vx, vy)`` true field velocity, ``(bx, by)`` the
accelerometer's robot-frame bias and ``s`` the wheel scale (wheel reading / true speed), and
judges the wheels by their *velocity* innovation against the IMU-propagated velocity. A wheel
reading whose normalised innovation (NIS) leaves the chi-square gate is de-weighted for as long
as the mismatch lasts, so a lasting velocity mismatch keeps being noticed; the wheel noise also
grows with the core's slip evidence. The covariance drives the published velocity std and the
slip term of the confidence.

Units: the published velocity is ``s * v``, the units of the odometry pose the core passes
through (the robot's configured wheel radius), so ``pose + velocity * t`` stays consistent and a
wrong wheel radius is shown (health names the scale, SensorDisagreement carries the wheels'
distance from the IMU-anchored true velocity) rather than silently corrected.

BALANCED runs beside it every loop (a few microseconds): its state is published whenever the
filter has nothing to offer (no accelerometer reading), has not yet earned it after a (re)start
(the warm-up: enough accepted wheel readings, a small velocity sigma; then a 5-loop blend), or
has diverged (the wheels rejected for longer than the slip budget, the accepted innovations
inconsistent with the covariance over a window, or a non-finite number); health says so. The
state is five floats and the covariance a 5x5 numpy matrix.
"""

from __future__ import annotations

import math

import numpy as np

from physics_core.core.estimator import (
    DISAGREEMENT_PENALTY,
    REASON_THRESHOLD,
    SLIP_PENALTY,
    STALENESS_PENALTY,
    PhysicalStateEstimator,
)
from physics_core.core.numerics import Ema, java_format, saturate
from physics_core.core.slip import hold_distrust
from physics_core.core.types import (
    ChassisSpeeds,
    LocalizationQuality,
    PhysicalRobotState,
    Pose2,
    Vector2,
)

__all__ = ["AdvancedStateEstimator", "FilterTuning"]

#: Chi-square gate for the 2-dof wheel innovation (99.9 %): beyond it the wheels are de-weighted.
NIS_GATE_2DOF = 13.82
#: Beyond the gate the innovation covariance is inflated by (NIS/gate)**DEWEIGHT_POWER.
DEWEIGHT_POWER = 4
#: Loops in the innovation-consistency window.
NIS_WINDOW_LOOPS = 25
#: Mean NIS of the accepted wheel innovations over the window above which the filter is called
#: inconsistent (2 is expected; 6 means it claims about 1.7x less uncertainty than it has).
NIS_WINDOW_BOUND = 6.0
#: After a fallback, the filter must stay consistent this long before its output is used again.
RECOVERY_S = 0.5
#: How long (sample seconds) health keeps saying that a fallback happened.
FALLBACK_NOTICE_HOLD_S = 2.0
#: A learned wheel scale is named in health once this far from 1 and three sigmas clear of it.
SCALE_NOTICE_FRACTION = 0.02
#: After the wheels were last rejected, how long a fall in their speed is read as re-gaining
#: grip rather than the chassis slowing (the reference's wheels re-sync over about 0.15 s).
RESYNC_HOLD_S = 0.3
#: Bias and scale learn from the wheels only while the core's wheel distrust is below this.
LEARN_DISTRUST_MAX = 0.2
#: ... and while the bias-corrected acceleration is below this (m/s^2): in a hard speed change the
#: wheels lag the chassis by more than the lag model covers, and that gap is not scale or bias.
LEARN_ACCEL_MAX_MPS2 = 4.0
#: A state variance below this is clamped (keeps the covariance positive definite).
MIN_VARIANCE = 1e-12
#: The slip evidence's extra wheel noise grows with this power of the core's distrust: the small
#: distrust that accelerometer noise and the wheels' re-sync after a brake raise (0.02-0.3) is not
#: slip, and linearly it made right wheels weigh up to 30x less; full evidence still costs 3 m/s.
SLIP_NOISE_POWER = 3
#: Weight of this loop's acceleration in the one the wheel lag is predicted from (1: unsmoothed).
LAG_ACCEL_SMOOTHING = 0.35
#: Floor of the innovation-matched wheel noise (a fraction of wheel_noise_mps squared).
MIN_WHEEL_NOISE_FRACTION = 0.001
#: Time constant (s) of the innovation-matched wheel noise estimate.
WHEEL_NIS_TAU_S = 0.25
#: A (re)started filter has learned nothing yet: the twin is published until the filter has
#: accepted FilterTuning.warmup_readings wheel readings since the start, its published
#: velocity's 1-sigma is below this (m/s) ...
WARMUP_VELOCITY_STD_MPS = 0.05
#: ... and it accepts this loop's wheels with the mean NIS of its window within NIS_WINDOW_BOUND.
#: Then the published velocity blends from the twin's to the filter's over this many loops.
HANDOVER_LOOPS = 5


class FilterTuning:
    """The filter's noise model; every figure is a 1-sigma, in SI units."""

    def __init__(
        self,
        wheel_noise_mps: float = 0.03,
        wheel_lag_s: float = 0.02,
        slip_wheel_noise_mps: float = 3.0,
        lag_accel_floor_mps2: float = 0.75,
        accel_noise_mps2: float = 0.6,
        accel_scale_error: float = 0.05,
        bias_walk_mps2_per_sqrt_s: float = 0.005,
        scale_walk_per_sqrt_s: float = 0.002,
        initial_bias_mps2: float = 0.15,
        initial_scale: float = 0.05,
        anchor_velocity_mps: float = 0.3,
        budget_s: float = 2.0,
        warmup_readings: int = 25,
    ) -> None:
        for name, value in (
            ("wheel_noise_mps", wheel_noise_mps),
            ("accel_noise_mps2", accel_noise_mps2),
            ("initial_bias_mps2", initial_bias_mps2),
            ("initial_scale", initial_scale),
            ("anchor_velocity_mps", anchor_velocity_mps),
            ("budget_s", budget_s),
        ):
            if not (value > 0.0) or math.isinf(value):
                raise ValueError(f"FilterTuning.{name}: must be a positive finite number, got {value!r}")
        for name, value in (
            ("wheel_lag_s", wheel_lag_s),
            ("slip_wheel_noise_mps", slip_wheel_noise_mps),
            ("lag_accel_floor_mps2", lag_accel_floor_mps2),
            ("accel_scale_error", accel_scale_error),
            ("bias_walk_mps2_per_sqrt_s", bias_walk_mps2_per_sqrt_s),
            ("scale_walk_per_sqrt_s", scale_walk_per_sqrt_s),
        ):
            if not (value >= 0.0) or math.isinf(value):
                raise ValueError(f"FilterTuning.{name}: must be a finite number >= 0, got {value!r}")
        if not isinstance(warmup_readings, int) or warmup_readings < 0:
            raise ValueError(f"FilterTuning.warmup_readings: must be a whole number >= 0, got {warmup_readings!r}")
        #: Encoder noise plus unmodelled wheel behaviour at a steady speed: the most the wheels
        #: are assumed to have; it falls (to a tenth) while their innovations show them quieter.
        self.wheel_noise_mps = wheel_noise_mps
        #: Wheels vs IMU timing mismatch: adds lag * |acceleration| to the wheel noise.
        self.wheel_lag_s = wheel_lag_s
        #: Extra wheel noise at full slip evidence (scaled by the core's distrust cubed).
        self.slip_wheel_noise_mps = slip_wheel_noise_mps
        #: The lag is predicted from the acceleration beyond this: below it the accelerometer
        #: reads mostly its own noise, and a lag predicted from noise is noise in the output.
        self.lag_accel_floor_mps2 = lag_accel_floor_mps2
        #: White accelerometer noise per sample, plus tilt and vibration.
        self.accel_noise_mps2 = accel_noise_mps2
        #: Fractional error of the accelerometer's own scale (grows the noise with |a|).
        self.accel_scale_error = accel_scale_error
        self.bias_walk_mps2_per_sqrt_s = bias_walk_mps2_per_sqrt_s
        self.scale_walk_per_sqrt_s = scale_walk_per_sqrt_s
        #: Prior sigmas: a typical MEMS bias, and how far a wheel radius is usually off.
        self.initial_bias_mps2 = initial_bias_mps2
        self.initial_scale = initial_scale
        #: Velocity sigma when the filter (re)starts from the wheels.
        self.anchor_velocity_mps = anchor_velocity_mps
        #: Longest stretch the wheels may be rejected before the filter is called diverged.
        self.budget_s = budget_s
        #: Accepted wheel readings a (re)started filter needs before it is published (0: no warm-up).
        self.warmup_readings = warmup_readings


class AdvancedStateEstimator:
    """Same interface and outputs as :class:`PhysicalStateEstimator`; see the module docstring."""

    def __init__(
        self,
        tuning: FilterTuning | None = None,
        balanced: PhysicalStateEstimator | None = None,
        acceleration_smoothing: float = 0.25,
    ) -> None:
        self.tuning = tuning or FilterTuning()
        self._balanced = balanced or PhysicalStateEstimator()
        self._ax = Ema(acceleration_smoothing)
        self._ay = Ema(acceleration_smoothing)
        self._alpha = Ema(acceleration_smoothing)
        self._nis_window = [0.0] * NIS_WINDOW_LOOPS
        #: Seconds spent fallen back in total, and how many separate stretches (for logs/tests).
        self.fallback_total_s = 0.0
        self.fallback_count = 0
        self.reset()

    # --- state ---------------------------------------------------------------------------

    def reset(self) -> None:
        """Back to the unknown state: the filter forgets velocity, bias and scale."""
        self._balanced.reset()
        self._twin_distrust = 0.0
        t = self.tuning
        self._x = [0.0, 0.0, 0.0, 0.0, 1.0]
        self._p = np.diag([0.0, 0.0, t.initial_bias_mps2 ** 2, t.initial_bias_mps2 ** 2, t.initial_scale ** 2])
        # The transition and the wheels' measurement matrices; each step writes the entries that vary.
        self._f = np.eye(5)
        self._h = np.zeros((2, 5))
        self._live = False
        self._last_t = math.nan
        self._last_yaw = 0.0
        self._state = self._balanced.state
        self._fix_t: float | None = None
        self._disagreement = 0.0
        self._unexplained_mps = 0.0
        self._distrust = 0.0
        self._rejected_s = 0.0
        self._nis_window[:] = [0.0] * NIS_WINDOW_LOOPS
        self._nis_sum = 0.0
        self._nis_count = 0
        self._nis_index = 0
        self._wheel_var = self.tuning.wheel_noise_mps ** 2
        self._hph = 0.0
        self._lag_ax = 0.0
        self._lag_ay = 0.0
        self._fallback = False
        self._fallback_reason = ""
        self._fallback_started_t = math.nan
        self._consistent_since_t = math.nan
        self._fallback_ended_t = math.nan
        self._last_fallback_s = 0.0
        self._using_filter = False
        self._out_vx = 0.0
        self._out_vy = 0.0
        self._last_rejected_t = -math.inf
        self._slip_dir_x = 0.0
        self._slip_dir_y = 0.0
        self._imu_ax = 0.0
        self._imu_ay = 0.0
        self._start_warmup()
        self._ax.reset()
        self._ay.reset()
        self._alpha.reset()

    @property
    def state(self) -> PhysicalRobotState:
        return self._state

    @property
    def initialized(self) -> bool:
        return self._balanced.initialized

    @property
    def sensor_disagreement_mps(self) -> float:
        """|wheels - IMU-anchored true velocity| while the filter runs (a wrong radius shows here)."""
        return self._disagreement if self._using_filter else self._balanced.sensor_disagreement_mps

    @property
    def wheel_scale(self) -> float:
        """Learned wheel reading / true speed (1.06: the wheels read 6 % fast)."""
        return self._x[4]

    @property
    def wheel_scale_std(self) -> float:
        return math.sqrt(self._p[4, 4])

    @property
    def accelerometer_bias_mps2(self) -> Vector2:
        """Learned accelerometer bias, robot frame."""
        return Vector2(self._x[2], self._x[3])

    @property
    def using_filter(self) -> bool:
        """True when the last published state is the filter's (not BALANCED's)."""
        return self._using_filter

    @property
    def fallen_back(self) -> bool:
        return self._fallback

    @property
    def fallback_reason(self) -> str:
        return self._fallback_reason

    def record_absolute_fix(self, timestamp_s: float) -> None:
        self._fix_t = timestamp_s
        self._balanced.record_absolute_fix(timestamp_s)

    @property
    def warming_up(self) -> bool:
        """True while a (re)started filter has not yet earned publication (the twin is published)."""
        return self._warming

    def _start_warmup(self) -> None:
        self._warming = self.tuning.warmup_readings > 0
        self._warm_accepted = 0
        self._handover_left = 0

    def _warmup_earned(self) -> bool:
        """Enough accepted wheel readings, a small enough velocity sigma, and consistent innovations."""
        count = self._nis_count
        return (
            self._warm_accepted >= self.tuning.warmup_readings
            and self._rejected_s == 0.0
            and count > 0
            and self._nis_sum / count <= NIS_WINDOW_BOUND
            and self._velocity_std() <= WARMUP_VELOCITY_STD_MPS
        )

    def health_profile(self) -> tuple[str, str]:
        """(the profile whose output is published, the detail for ``healthy (...)``)."""
        t = self._last_t
        if self._fallback:
            since = t - self._fallback_started_t
            return "BALANCED", (
                f": ADVANCED fell back {java_format(since, 1)} s ago ({self._fallback_reason})"
            )
        if not self._live:
            return "BALANCED", ": ADVANCED needs an accelerometer reading"
        if self._warming:
            return "BALANCED", (
                f": ADVANCED warming up ({self._warm_accepted} of {self.tuning.warmup_readings} "
                f"wheel readings, velocity sigma {java_format(self._velocity_std(), 3)} m/s)"
            )
        if not self._using_filter:
            return "BALANCED", ": ADVANCED needs an accelerometer reading"
        detail = ""
        if t - self._fallback_ended_t < FALLBACK_NOTICE_HOLD_S:
            detail = f", fell back to BALANCED for {java_format(self._last_fallback_s, 1)} s"
        off = self._x[4] - 1.0
        if abs(off) >= SCALE_NOTICE_FRACTION and abs(off) > 3.0 * self.wheel_scale_std:
            way = "fast" if off > 0.0 else "slow"
            detail += f", wheels read {java_format(abs(off) * 100.0, 0)}% {way}"
        return "ADVANCED", detail

    # --- the filter ----------------------------------------------------------------------

    def _anchor(self, zx: float, zy: float) -> None:
        """(Re)start the velocity from the wheels; bias and scale keep what they learned."""
        x = self._x
        p = self._p
        s = x[4]
        x[0] = zx / s
        x[1] = zy / s
        p[0:2, :] = 0.0
        p[:, 0:2] = 0.0
        p[0, 0] = p[1, 1] = self.tuning.anchor_velocity_mps ** 2
        self._live = True
        # Restarted wheels earn their weight again from the full wheel noise.
        self._wheel_var = self.tuning.wheel_noise_mps ** 2

    def _restart_filter(self, zx: float, zy: float) -> None:
        """After a divergence: forget the bias (the likely culprit) and start from the wheels."""
        t = self.tuning
        p = self._p
        self._x[2] = self._x[3] = 0.0
        p[2:4, :] = 0.0
        p[:, 2:4] = 0.0
        p[2, 2] = p[3, 3] = t.initial_bias_mps2 ** 2
        s = self._x[4]
        if not (0.5 < s < 2.0) or not (p[4, 4] > 0.0) or not math.isfinite(p[4, 4]):
            self._x[4] = 1.0
            p[4, :] = 0.0
            p[:, 4] = 0.0
            p[4, 4] = t.initial_scale ** 2
        self._anchor(zx, zy)

    def _predict(self, dt: float, ax_f: float, ay_f: float, cos_h: float, sin_h: float) -> None:
        """v += R(h) (a_m - b) dt; P = F P F' + Q, where F is the identity but for dv/db = -R(h) dt."""
        x = self._x
        x[0] += ax_f * dt
        x[1] += ay_f * dt
        f = self._f
        f[0, 2] = f[1, 3] = -cos_h * dt
        f[0, 3] = sin_h * dt
        f[1, 2] = -f[0, 3]
        p = self._p = f.dot(self._p).dot(f.T)
        t = self.tuning
        q_v = (t.accel_noise_mps2 ** 2 + t.accel_scale_error ** 2 * (ax_f * ax_f + ay_f * ay_f)) * dt * dt
        q_b = t.bias_walk_mps2_per_sqrt_s ** 2 * dt
        p.ravel()[::6] += (q_v, q_v, q_b, q_b, t.scale_walk_per_sqrt_s ** 2 * dt)  # the diagonal

    def _wheel_update(
        self, zx: float, zy: float, r: float, r_slip: float, learn: bool = True,
        lag_x: float = 0.0, lag_y: float = 0.0,
    ) -> tuple[float, float]:
        """Fuse z = s (v - lag) with noise variance ``r + r_slip`` per axis, de-weighted beyond the gate.

        ``lag`` (m/s, field frame) is the speed change the wheels have not yet shown: they read
        the chassis of about ``wheel_lag_s`` ago, so in a hard speed change they trail it.

        The gate is judged on the nominal noise ``r`` alone, so a mismatch is noticed whatever
        the slip evidence says. Returns (that NIS, the inflation factor on the innovation
        covariance, 1 inside the gate). Bias and scale learn only from a reading inside the
        gate and with ``learn`` set (the caller's judgement that the wheels grip).
        """
        x = self._x
        s = x[4]
        vx = x[0] - lag_x
        vy = x[1] - lag_y
        nux = zx - s * vx
        nuy = zy - s * vy
        h = self._h  # d(wheel reading)/dx: [[s, 0, 0, 0, vx], [0, s, 0, 0, vy]]
        h[0, 0] = h[1, 1] = s
        h[0, 4] = vx
        h[1, 4] = vy
        pht = self._p.dot(h.T)
        (u0, w0), (u1, w1), _, _, (u4, w4) = pht.tolist()
        s00 = s * u0 + vx * u4 + r  # S = H P H' + R
        s01 = s * w0 + vx * w4
        s11 = s * w1 + vy * w4 + r
        det = s00 * s11 - s01 * s01
        if not (det > 0.0):
            return math.inf, math.inf
        # The filter's own share of the innovation variance, per axis (for the wheel noise).
        self._hph = 0.5 * (s00 + s11) - r
        nis = (s11 * nux * nux - 2.0 * s01 * nux * nuy + s00 * nuy * nuy) / det
        factor = 1.0
        s00 += r_slip
        s11 += r_slip
        if nis > NIS_GATE_2DOF:
            # Beyond the gate the whole innovation covariance is inflated by (NIS/gate)^4: the
            # reading's pull on every state then shrinks as the mismatch grows, instead of
            # growing with it.
            factor = (nis / NIS_GATE_2DOF) ** DEWEIGHT_POWER
            s00 *= factor
            s01 *= factor
            s11 *= factor
        det = s00 * s11 - s01 * s01
        learn = learn and factor == 1.0
        # A warming filter learns neither bias nor scale: its velocity, anchored from the wheels
        # 0.3 m/s loose, cannot tell them from the first loops' slip or lag yet.
        learn = learn and not self._warming
        self._rank2_update(pht, s00, s01, s11, det, nux, nuy, 5 if learn else 2)
        return nis, factor

    def _rank2_update(self, pht: np.ndarray, s00: float, s01: float, s11: float, det: float,
                      nux: float, nuy: float, rows: int = 5) -> None:
        """x += K nu, P -= K (H P) with K = P H' S^-1 (``pht`` = P H', S = [[s00, s01], [s01, s11]]).

        ``rows`` = 2 is the Schmidt ("consider") update: only the velocity gains are applied,
        so a reading that is not clean grip corrects the velocity but teaches the bias and the
        scale nothing; their variances and their covariance with each other stay as they were.
        """
        gain = pht[:rows].dot(np.array([[s11 / det, -s01 / det], [-s01 / det, s00 / det]]))
        x = self._x
        for i, (k0, k1) in enumerate(gain.tolist()):
            x[i] += k0 * nux + k1 * nuy
        p = self._p
        p[:rows] -= gain.dot(pht.T)
        p[rows:, :rows] = p[:rows, rows:].T  # the rows left alone mirror the ones updated ...
        p = self._p = p + p.T  # ... and the whole is symmetric again (the triangles round apart)
        p *= 0.5
        for i in range(rows):
            if p[i, i] < MIN_VARIANCE:
                p[i, i] = MIN_VARIANCE

    def _finite(self) -> bool:
        x = self._x
        total = x[0] + x[1] + x[2] + x[3] + x[4] + self._p.trace()
        return math.isfinite(total) and 0.2 < x[4] < 5.0

    def _push_nis(self, nis: float, accepted: bool) -> None:
        """Window of accepted innovations: rejected ones are slip, not inconsistency."""
        i = self._nis_index
        old = self._nis_window[i]
        value = nis if accepted else 0.0
        self._nis_window[i] = value
        self._nis_sum += value - old
        self._nis_index = (i + 1) % NIS_WINDOW_LOOPS
        if self._nis_count < NIS_WINDOW_LOOPS:
            self._nis_count += 1

    def _window_inconsistent(self) -> bool:
        return (
            self._nis_count >= NIS_WINDOW_LOOPS
            and self._nis_sum / NIS_WINDOW_LOOPS > NIS_WINDOW_BOUND
        )

    def _enter_fallback(self, t: float, reason: str, zx: float, zy: float) -> None:
        if not self._fallback:
            self._fallback = True
            self._fallback_started_t = t
            self.fallback_count += 1
        self._fallback_reason = reason
        self._consistent_since_t = math.nan
        self._rejected_s = 0.0
        self._nis_window[:] = [0.0] * NIS_WINDOW_LOOPS
        self._nis_sum = 0.0
        self._nis_count = 0
        self._restart_filter(zx, zy)

    # --- one step -----------------------------------------------------------------------

    def update(
        self,
        timestamp_s: float,
        pose: Pose2,
        robot_speeds: ChassisSpeeds,
        robot_acceleration_mps2: Vector2 | None,
        yaw_rate_rad_per_s: float,
        slip: float,
    ) -> PhysicalRobotState:
        """One step; ``slip`` is the core's wheel distrust in [0, 1] (NaN counts as full)."""
        if slip >= 0.0:
            distrust = 1.0 if slip > 1.0 else slip
        else:
            distrust = 0.0 if slip < 0.0 else 1.0  # NaN: trust the wheels least
        balanced = self._twin_update(timestamp_s, pose, robot_speeds, robot_acceleration_mps2, yaw_rate_rad_per_s,
                                     distrust)
        heading = pose[2]
        cos_h = math.cos(heading)
        sin_h = math.sin(heading)
        rvx = robot_speeds[0]
        rvy = robot_speeds[1]
        zx = rvx * cos_h - rvy * sin_h  # the wheels' velocity, field frame
        zy = rvx * sin_h + rvy * cos_h
        was_live = self._live
        dt = timestamp_s - self._last_t
        continuous = was_live and 0.0 < dt <= self._balanced.max_sample_gap_s
        if self._fallback:
            self.fallback_total_s += dt if dt > 0.0 else 0.0
        self._last_t = timestamp_s

        if robot_acceleration_mps2 is None:
            # Nothing to propagate with: publish BALANCED and restart from the wheels next time.
            self._live = False
            self._rejected_s = 0.0
            self._last_rejected_t = -math.inf
            self._publish_balanced(balanced, yaw_rate_rad_per_s)
            return self._state

        if not continuous:
            self._anchor(zx, zy)
            self._start_warmup()
            self._rejected_s = 0.0
            self._last_rejected_t = -math.inf
            rejection = 0.0
            self._unexplained_mps = 0.0
        else:
            rejection = self._step(timestamp_s, dt, robot_acceleration_mps2, cos_h, sin_h, zx, zy, distrust)
        if self._fallback:
            self._track_recovery(timestamp_s)

        x = self._x
        self._disagreement = math.hypot(zx - x[0], zy - x[1]) if continuous else 0.0
        self._distrust = distrust if distrust > rejection else rejection

        if self._fallback:
            self._publish_balanced(balanced, yaw_rate_rad_per_s)
            return self._state
        if self._warming:
            if not self._warmup_earned():
                self._publish_balanced(balanced, yaw_rate_rad_per_s)
                return self._state
            self._warming = False
            self._handover_left = HANDOVER_LOOPS
        self._publish_filter(timestamp_s, pose, yaw_rate_rad_per_s, balanced, dt, continuous, was_live)
        return self._state

    def _twin_update(self, timestamp_s: float, pose: Pose2, robot_speeds: ChassisSpeeds,
                     robot_acceleration_mps2: Vector2 | None, yaw_rate_rad_per_s: float,
                     distrust: float) -> PhysicalRobotState:
        """Step the BALANCED twin with what BALANCED would get: the distrust held while its wheels
        stay away from its IMU-carried velocity (core/slip.py); the filter judges that itself."""
        twin_slip = self._twin_distrust = hold_distrust(
            distrust, self._twin_distrust, self._balanced.sensor_disagreement_mps
        )
        return self._balanced.update(
            timestamp_s, pose, robot_speeds, robot_acceleration_mps2, yaw_rate_rad_per_s, twin_slip
        )

    def _step(self, timestamp_s: float, dt: float, accel: Vector2, cos_h: float, sin_h: float,
              zx: float, zy: float, distrust: float) -> float:
        """Propagate with the IMU, fuse the wheels ``(zx, zy)`` (field frame), learn their noise
        and check for divergence; the wheels' rejection (0-1) this loop."""
        x = self._x
        rax = accel[0] - x[2]
        ray = accel[1] - x[3]
        ax_f = rax * cos_h - ray * sin_h
        ay_f = rax * sin_h + ray * cos_h
        self._predict(dt, ax_f, ay_f, cos_h, sin_h)
        t = self.tuning
        lag, lag_x, lag_y = self._wheel_lag(ax_f, ay_f)
        slip_sigma = distrust ** SLIP_NOISE_POWER * t.slip_wheel_noise_mps
        # The wheel noise is matched to the accepted innovations: their variance per axis less
        # what the filter's own uncertainty explains (H P H'), between a floor and the full
        # wheel_noise_mps. (Scaling by the mean NIS could not get there: with quiet wheels the
        # NIS is mostly the IMU's share, whatever the wheel noise.)
        r = self._wheel_var + lag * lag
        nux = zx - x[4] * (x[0] - lag_x)
        nuy = zy - x[4] * (x[1] - lag_y)
        innovation = math.hypot(nux, nuy)
        grip = (
            distrust < LEARN_DISTRUST_MAX
            and ax_f * ax_f + ay_f * ay_f < LEARN_ACCEL_MAX_MPS2 * LEARN_ACCEL_MAX_MPS2
            and timestamp_s - self._last_rejected_t > RESYNC_HOLD_S
        )
        nis, factor = self._wheel_update(zx, zy, r, slip_sigma * slip_sigma, grip, lag_x, lag_y)
        # The part of the innovation beyond its own 1-sigma (NIS 2 for 2 dof) is what the
        # filter cannot explain: that, not the raw gap, is what the confidence doubts.
        if nis > 2.0:
            self._unexplained_mps = innovation * (1.0 - math.sqrt(2.0 / nis))
        else:
            self._unexplained_mps = 0.0
        accepted = nis <= NIS_GATE_2DOF
        if not accepted and innovation > 0.0:
            # Remember which way the wheels ran ahead (see diagnostic_wheel_acceleration).
            self._slip_dir_x = nux / innovation
            self._slip_dir_y = nuy / innovation
            self._last_rejected_t = timestamp_s
        s_now = x[4]
        self._imu_ax = s_now * ax_f
        self._imu_ay = s_now * ay_f
        rejection = 1.0 - 1.0 / factor if factor > 1.0 else 0.0
        if self._warming and not self._fallback:
            if accepted:
                self._warm_accepted += 1
            elif nis < math.inf:
                # A filter that has learned nothing has not earned the right to reject the
                # wheels: a launch from rest anchors it to wheels already ahead of the chassis,
                # and the IMU then carried it past the (right) wheels for a second.
                self._anchor(zx, zy)
                nis = 0.0
                accepted = True
                rejection = 0.0
                self._unexplained_mps = 0.0
                self._last_rejected_t = -math.inf
        self._push_nis(nis, accepted)
        if nis == nis:
            self._match_wheel_noise(dt, innovation, nis, accepted)
        self._rejected_s = 0.0 if accepted else self._rejected_s + dt
        self._check_divergence(timestamp_s, zx, zy)
        return rejection

    def _wheel_lag(self, ax_f: float, ay_f: float) -> tuple[float, float, float]:
        """(|lag|, lag x, lag y) in m/s, field frame: the wheels trail the chassis by wheel_lag_s
        of the acceleration beyond the accelerometer's noise floor (the magnitude shrunk by it,
        the direction kept)."""
        t = self.tuning
        lag_ax = self._lag_ax = self._lag_ax + LAG_ACCEL_SMOOTHING * (ax_f - self._lag_ax)
        lag_ay = self._lag_ay = self._lag_ay + LAG_ACCEL_SMOOTHING * (ay_f - self._lag_ay)
        a_norm = math.hypot(lag_ax, lag_ay)
        beyond = a_norm - t.lag_accel_floor_mps2
        if beyond > 0.0:
            lag = t.wheel_lag_s * beyond
            return lag, lag * lag_ax / a_norm, lag * lag_ay / a_norm
        return 0.0, 0.0, 0.0

    def _match_wheel_noise(self, dt: float, innovation: float, nis: float, accepted: bool) -> None:
        """Move the wheel noise toward the innovations' spread less the filter's own share. Every
        reading counts, a rejected one as if on the gate: leaving them out let an underestimate
        reject the wheels' own noise and feed on itself."""
        t = self.tuning
        gain = dt / WHEEL_NIS_TAU_S
        spread = 0.5 * innovation * innovation
        if not accepted:
            spread *= NIS_GATE_2DOF / nis
        excess = spread - self._hph
        wheel_var = self._wheel_var + (gain if gain < 1.0 else 1.0) * (excess - self._wheel_var)
        full = t.wheel_noise_mps * t.wheel_noise_mps
        if wheel_var > full:
            wheel_var = full
        elif not (wheel_var >= MIN_WHEEL_NOISE_FRACTION * full):
            wheel_var = MIN_WHEEL_NOISE_FRACTION * full
        self._wheel_var = wheel_var

    def _check_divergence(self, timestamp_s: float, zx: float, zy: float) -> None:
        """Fall back to BALANCED (and restart the filter) when it went non-finite, rejected the
        wheels past the slip budget, or its innovations disagree with its covariance."""
        if not self._finite():
            self._enter_fallback(timestamp_s, "filter went non-finite", zx, zy)
        elif self._rejected_s > self.tuning.budget_s:
            self._enter_fallback(timestamp_s, "wheels and IMU disagreed past the slip budget", zx, zy)
        elif self._window_inconsistent():
            self._enter_fallback(timestamp_s, "innovations inconsistent with the covariance", zx, zy)

    def _track_recovery(self, timestamp_s: float) -> None:
        """While fallen back: the filter is used again once consistent for RECOVERY_S."""
        if self._rejected_s == 0.0 and not self._window_inconsistent():
            if self._consistent_since_t != self._consistent_since_t:
                self._consistent_since_t = timestamp_s
            elif timestamp_s - self._consistent_since_t >= RECOVERY_S:
                self._fallback = False
                self._fallback_ended_t = timestamp_s
                self._last_fallback_s = timestamp_s - self._fallback_started_t
        else:
            self._consistent_since_t = math.nan

    def _publish_filter(self, timestamp_s: float, pose: Pose2, yaw_rate_rad_per_s: float,
                        balanced: PhysicalRobotState, dt: float, continuous: bool, was_live: bool) -> None:
        """Publish the filter's velocity ``s * v`` (blended from the twin's during a hand-over)
        with smoothed accelerations and its quality."""
        x = self._x
        s = x[4]
        out_vx = s * x[0]
        out_vy = s * x[1]
        if self._handover_left > 0:
            # Blend from the twin's velocity to the filter's, so the hand-over is not a jump.
            self._handover_left -= 1
            keep = self._handover_left / HANDOVER_LOOPS
            twin_v = balanced.field_velocity
            out_vx += keep * (twin_v[0] - out_vx)
            out_vy += keep * (twin_v[1] - out_vy)
        if continuous and self._using_filter:
            ax = self._ax.update((out_vx - self._out_vx) / dt)
            ay = self._ay.update((out_vy - self._out_vy) / dt)
            alpha = self._alpha.update((yaw_rate_rad_per_s - self._last_yaw) / dt)
        elif self._using_filter is False and was_live and continuous:
            # Back from BALANCED: carry its smoothed accelerations on.
            acc = self._state.field_acceleration_mps2
            ax, ay = acc[0], acc[1]
            alpha = self._state.angular_acceleration_rad_per_s2
        else:
            ax = ay = alpha = 0.0
            self._ax.reset()
            self._ay.reset()
            self._alpha.reset()
        self._out_vx = out_vx
        self._out_vy = out_vy
        self._last_yaw = yaw_rate_rad_per_s
        self._using_filter = True
        self._state = PhysicalRobotState(
            timestamp_s,
            pose,
            ChassisSpeeds(out_vx, out_vy, yaw_rate_rad_per_s),
            Vector2(ax, ay),
            alpha,
            self._quality(timestamp_s),
        )

    def _publish_balanced(self, balanced: PhysicalRobotState, yaw: float) -> None:
        self._state = balanced
        v = balanced.field_velocity
        self._out_vx = v[0]
        self._out_vy = v[1]
        self._last_yaw = yaw
        self._using_filter = False
        acc = balanced.field_acceleration_mps2
        # Seed the filter's smoothing with BALANCED's, so a hand-back is not a jump to zero.
        self._ax.reset()
        self._ay.reset()
        self._alpha.reset()
        self._ax.update(acc[0])
        self._ay.update(acc[1])
        self._alpha.update(balanced.angular_acceleration_rad_per_s2)

    def diagnostic_wheel_acceleration(self, wheel_ax_mps2: float, wheel_ay_mps2: float) -> tuple[float, float]:
        """The wheel acceleration (field frame) the disturbance residual should compare the IMU with.

        Normally the wheels' own. Within ``RESYNC_HOLD_S`` of the wheels being rejected for
        running ahead, wheels that fall back (accelerate less than the IMU along the way they
        ran ahead) are re-gaining grip: their fall in speed is the wheel catching the ground, not
        the chassis slowing, and the IMU's forward acceleration against it is what made BALANCED
        report a collision at the end of a hard launch. Then the filter's own (IMU-propagated,
        bias-corrected) acceleration stands in. A hit from behind inside that window is masked
        the same way; a hit from the front (against the way the wheels ran) is not.
        """
        if self._using_filter and self._last_t - self._last_rejected_t <= RESYNC_HOLD_S:
            dx = self._slip_dir_x
            dy = self._slip_dir_y
            if wheel_ax_mps2 * dx + wheel_ay_mps2 * dy < self._imu_ax * dx + self._imu_ay * dy:
                return self._imu_ax, self._imu_ay
        return wheel_ax_mps2, wheel_ay_mps2

    # --- quality --------------------------------------------------------------------------

    def _velocity_std(self) -> float:
        """1-sigma per axis of the published velocity s*v, from the covariance."""
        x = self._x
        p = self._p
        s = x[4]
        vx = x[0]
        vy = x[1]
        p00, p11, p44, p04, p14 = p[0, 0], p[1, 1], p[4, 4], p[0, 4], p[1, 4]
        var_x = float(s * s * p00 + vx * vx * p44 + 2.0 * s * vx * p04)
        var_y = float(s * s * p11 + vy * vy * p44 + 2.0 * s * vy * p14)
        var = 0.5 * (var_x + var_y)
        worst = self._balanced.velocity_std_range_mps[1]
        if not (var > 0.0):
            return worst if var != var else 0.0
        std = math.sqrt(var)
        return std if std < worst else worst

    def _quality(self, t: float) -> LocalizationQuality:
        """BALANCED's penalties, with the filter's distrust and disagreement and its covariance."""
        base = self._balanced
        if self._fix_t is None:
            staleness = math.inf
        else:
            staleness = t - self._fix_t
            if staleness < 0.0:
                staleness = 0.0
        staleness_penalty = STALENESS_PENALTY * saturate(staleness / base.absolute_fix_half_life_s)
        slip_penalty = SLIP_PENALTY * saturate(self._distrust)
        # The wheels' distance from what the filter predicted they would read (its innovation):
        # a wheel scale or a lag it has learned and predicts is not a reason to doubt the
        # velocity; SensorDisagreement (the raw gap) still shows the scale.
        unexplained = self._unexplained_mps
        disagreement_penalty = DISAGREEMENT_PENALTY * saturate(unexplained / base.residual_scale_mps)
        confidence = saturate(1.0 - (staleness_penalty + slip_penalty + disagreement_penalty))
        degradation = 1.0 - confidence
        t_best, t_worst = base.translation_std_range_m
        r_best, r_worst = base.rotation_std_range_rad
        worst = max(staleness_penalty, slip_penalty, disagreement_penalty)
        if worst < REASON_THRESHOLD:
            reason = "nominal"
        elif worst == staleness_penalty:
            if math.isinf(staleness):
                reason = "no absolute fix yet"
            else:
                reason = f"vision stale {java_format(staleness, 1)} s"
        elif worst == slip_penalty:
            reason = f"wheel slip {java_format(self._distrust * 100.0, 0)}%"
        else:
            reason = f"wheels vs IMU disagree {java_format(unexplained, 2)} m/s"
        return LocalizationQuality(
            confidence,
            t_best + (t_worst - t_best) * degradation,
            r_best + (r_worst - r_best) * degradation,
            self._velocity_std(),
            staleness,
            reason,
        )

    # --- velocity observations ------------------------------------------------------------

    def apply_velocity_observation(self, field_velocity_mps: Vector2 | None, std_dev_mps: float) -> bool:
        """Fuse a field-frame true velocity (m/s, 1-sigma ``std_dev_mps``) into both estimators."""
        applied = self._balanced.apply_velocity_observation(field_velocity_mps, std_dev_mps)
        if not applied:
            return False
        warming = self._warming and not self._fallback
        if not (self._live and (self._using_filter or warming)):
            self._state = self._balanced.state
            return True
        x = self._x
        p = self._p
        r = std_dev_mps * std_dev_mps
        nux = field_velocity_mps[0] - x[0]
        nuy = field_velocity_mps[1] - x[1]
        pht = p[:, 0:2].copy()  # H = [I 0]: the velocity columns
        s00 = float(p[0, 0]) + r
        s01 = float(p[0, 1])
        s11 = float(p[1, 1]) + r
        det = s00 * s11 - s01 * s01
        if not (det > 0.0):
            return True
        self._rank2_update(pht, s00, s01, s11, det, nux, nuy)
        if not self._finite():
            self._enter_fallback(self._last_t, "filter went non-finite", self._out_vx, self._out_vy)
            self._state = self._balanced.state
            self._using_filter = False
            return True
        if warming:
            # The filter learns from it; the twin is still what is published.
            self._state = self._balanced.state
            return True
        state = self._state
        s = x[4]
        out_vx = s * x[0]
        out_vy = s * x[1]
        if self._handover_left > 0:
            keep = self._handover_left / HANDOVER_LOOPS
            twin_v = self._balanced.state.field_velocity
            out_vx += keep * (twin_v[0] - out_vx)
            out_vy += keep * (twin_v[1] - out_vy)
        self._out_vx = out_vx
        self._out_vy = out_vy
        q = state.quality
        self._state = PhysicalRobotState(
            state.timestamp_s,
            state.pose,
            ChassisSpeeds(out_vx, out_vy, state.field_velocity.omega_rad_per_s),
            state.field_acceleration_mps2,
            state.angular_acceleration_rad_per_s2,
            LocalizationQuality(
                q.confidence,
                q.translation_std_m,
                q.rotation_std_rad,
                self._velocity_std(),
                q.time_since_absolute_fix_s,
                q.reason,
            ),
        )
        return True
