"""Read the service's estimate in robotpy robot code, as suppliers of the core's own types.

::

    from physics_core.adapters.client import PhysicsClient

    class Robot(wpilib.TimedRobot):
        def robotInit(self):
            self.physics = PhysicsClient()              # the default NT instance, /Catalyst/Physics
        def robotPeriodic(self):
            state = self.physics.state()                 # PhysicalRobotState, or None when lost
            if state is not None and state.quality.is_trustworthy:
                ...
            if self.physics.is_lost():                   # heartbeat stopped, or the sample too old
                wpilib.reportWarning(self.physics.lost_reason())

``state``, ``analysis``, ``health`` and ``launch_state`` are plain methods, so they pass as
suppliers (``drive.set_state_source(physics.state)``). Each returns None while the service is
lost, except ``health``, which then reports ``running=False``. A field the service does not
publish (the yaw rate, the direction of the acceleration, rotation and velocity standard
deviations, a collision's direction) is NaN: nothing that looks like data is invented.
"""

from __future__ import annotations

import math
from typing import Callable

import ntcore
from wpimath.geometry import Pose2d, Translation2d

from physics_core.core.health import DegradedInput, PhysicsHealth
from physics_core.core.types import (
    ChassisSpeeds,
    CollisionEvent,
    LaunchState,
    LocalizationQuality,
    PhysicalRobotState,
    PhysicsAnalysis,
    Pose2,
    Vector2,
)

__all__ = ["PhysicsClient"]

_NAN = math.nan
_OPTIONS = ntcore.PubSubOptions(keepDuplicates=True)
#: A sample this far ahead of the robot's now (s) is from an earlier boot, not clock-sync error.
FUTURE_SAMPLE_TOLERANCE_S = 0.1


class PhysicsClient:
    """Subscribes to the service's topics under ``root``; lost after ``lost_after_s`` without a
    new heartbeat, or when the sample is older than ``max_sample_age_s`` on the robot clock."""

    def __init__(
        self,
        inst: ntcore.NetworkTableInstance | None = None,
        root: str = "/Catalyst/Physics",
        *,
        lost_after_s: float = 0.5,
        max_sample_age_s: float = 0.5,
        now_us: Callable[[], int] = ntcore._now,
    ) -> None:
        if not (lost_after_s > 0 and max_sample_age_s > 0):
            raise ValueError(
                f"PhysicsClient: lost_after_s and max_sample_age_s must be > 0, got {lost_after_s}, {max_sample_age_s}"
            )
        self.inst = inst or ntcore.NetworkTableInstance.getDefault()
        self.root = root
        self.lost_after_s = lost_after_s
        self.max_sample_age_s = max_sample_age_s
        self._now_us = now_us
        t = self.inst
        d = lambda name, default=0.0: t.getDoubleTopic(f"{root}/{name}").subscribe(default, _OPTIONS)  # noqa: E731
        s = lambda name: t.getStringTopic(f"{root}/{name}").subscribe("", _OPTIONS)  # noqa: E731
        self._heartbeat = t.getIntegerTopic(f"{root}/Heartbeat").subscribe(0, _OPTIONS)
        self._sample_t = d("SampleTimestamp")
        self._pose = t.getStructTopic(f"{root}/Pose", Pose2d).subscribe(Pose2d(), _OPTIONS)
        self._vx, self._vy = d("Velocity/X"), d("Velocity/Y")
        self._accel = d("Acceleration")
        self._confidence = d("Quality/Confidence")
        self._std = d("Quality/TranslationStdDev", _NAN)
        self._reason = s("Quality/Reason")
        self._slip_factor, self._slip_peak = d("Slip/Factor"), d("Slip/Peak")
        self._worst = t.getIntegerTopic(f"{root}/Slip/WorstModule").subscribe(-1, _OPTIONS)
        self._traction, self._tipping = d("TractionUsage"), d("TippingUsage")
        self._dist, self._dist_frac, self._dist_deg = d("Disturbance/MpsSq"), d("Disturbance/Fraction"), d("Disturbance/Degrees")
        self._hit_t, self._hit_mps2, self._hit_n = d("Collision/Timestamp"), d("Collision/MpsSq"), d("Collision/Newtons")
        self._healthy = t.getBooleanTopic(f"{root}/Health/Healthy").subscribe(False, _OPTIONS)
        self._status = s("Health/Status")
        self._degraded = t.getStringArrayTopic(f"{root}/Health/DegradedInputs").subscribe([], _OPTIONS)
        self._profile = s("Health/Profile")
        self._launch_pose = t.getStructTopic(f"{root}/Launch/Pose", Pose2d).subscribe(Pose2d(), _OPTIONS)
        self._launch_v = t.getStructTopic(f"{root}/Launch/Velocity", Translation2d).subscribe(Translation2d(), _OPTIONS)
        self._launch_delay, self._launch_conf = d("Launch/DelaySeconds"), d("Launch/Confidence")
        self._miss = d("Launch/MissRadiusMeters", _NAN)

    # --- liveness ------------------------------------------------------------------------------

    def robot_now_s(self) -> float | None:
        """Now on the robot clock (the NT server's), or None when not connected."""
        offset = self.inst.getServerTimeOffset()
        if offset is None:
            return None
        return (self._now_us() + offset) / 1e6

    def lost_reason(self) -> str | None:
        """Why the service counts as lost (one line), or None while it is alive and fresh."""
        beat = self._heartbeat.getAtomic()
        if beat.time == 0:
            return "lost - no heartbeat from the Physics Core service"
        silent_s = (self._now_us() - beat.time) / 1e6
        if silent_s > self.lost_after_s:
            return f"lost - no heartbeat for {silent_s:.1f} s"
        sample = self._sample_t.getAtomic()
        if sample.time == 0:
            return "lost - no sample published yet"
        now_s = self.robot_now_s()
        if now_s is None:
            return "lost - not connected"
        age_s = now_s - sample.value
        if age_s > self.max_sample_age_s:
            return f"lost - sample {age_s:.1f} s old"
        if age_s < -FUTURE_SAMPLE_TOLERANCE_S:
            # After a reboot the service's last values from the old boot are re-sent on
            # reconnect: a sample stamped ahead of this clock belongs to another boot.
            return "lost - sample from before the robot clock restarted"
        return None

    def is_lost(self) -> bool:
        return self.lost_reason() is not None

    def sample_age_s(self) -> float:
        """Robot-clock age of the estimate (s); +inf when there is none."""
        sample = self._sample_t.getAtomic()
        now_s = self.robot_now_s()
        if sample.time == 0 or now_s is None:
            return math.inf
        return now_s - sample.value

    # --- suppliers -------------------------------------------------------------------------------

    def state(self) -> PhysicalRobotState | None:
        if self.is_lost():
            return None
        pose = self._pose.get()
        confidence = self._confidence.get()
        quality = LocalizationQuality(confidence, self._std.get(), _NAN, _NAN, _NAN, self._reason.get())
        return PhysicalRobotState(
            timestamp_s=self._sample_t.get(),
            pose=Pose2(pose.X(), pose.Y(), pose.rotation().radians()),
            field_velocity=ChassisSpeeds(self._vx.get(), self._vy.get(), _NAN),
            field_acceleration_mps2=Vector2(_NAN, _NAN),
            angular_acceleration_rad_per_s2=_NAN,
            quality=quality,
        )

    def acceleration_mps2(self) -> float | None:
        """The magnitude of the fused acceleration (its direction is not published)."""
        return None if self.is_lost() else self._accel.get()

    def analysis(self) -> PhysicsAnalysis | None:
        if self.is_lost():
            return None
        collision = None
        if self._hit_t.getAtomic().time != 0:
            collision = CollisionEvent(self._hit_t.get(), self._hit_mps2.get(), _NAN, self._hit_n.get())
        return PhysicsAnalysis(
            slip_factor=self._slip_factor.get(),
            peak_slip=self._slip_peak.get(),
            worst_module=int(self._worst.get()),
            traction_usage=self._traction.get(),
            tipping_usage=self._tipping.get(),
            disturbance_mps2=self._dist.get(),
            disturbance_fraction=self._dist_frac.get(),
            disturbance_direction_rad=math.radians(self._dist_deg.get()),
            last_collision=collision,
        )

    def health(self) -> PhysicsHealth:
        """The service's health; ``running`` is False while it is lost."""
        lost = self.is_lost()
        return PhysicsHealth(
            running=not lost and self._status.getAtomic().time != 0,
            sample_age_s=self.sample_age_s(),
            profile=self._profile.get(),
            degraded=tuple(DegradedInput.from_text(text) for text in self._degraded.get()),
        )

    def healthy(self) -> bool:
        """``Health/Healthy`` as the service published it, and False while lost."""
        return not self.is_lost() and self._healthy.get()

    def status(self) -> str:
        """``Health/Status``, or the reason the service counts as lost."""
        return self.lost_reason() or self._status.get()

    def launch_state(self) -> LaunchState | None:
        if self.is_lost() or self._launch_pose.getAtomic().time == 0:
            return None
        pose = self._launch_pose.get()
        velocity = self._launch_v.get()
        delay = self._launch_delay.get()
        quality = LocalizationQuality(self._launch_conf.get(), _NAN, _NAN, _NAN, _NAN, "")
        return LaunchState(
            pose=Pose2(pose.X(), pose.Y(), pose.rotation().radians()),
            field_velocity=ChassisSpeeds(velocity.X(), velocity.Y(), _NAN),
            timestamp_s=self._sample_t.get() + delay,
            release_delay_s=delay,
            quality=quality,
        )

    def miss_radius_m(self) -> float | None:
        """``Launch/MissRadiusMeters``; None when lost or not published (no flight time set)."""
        if self.is_lost() or self._miss.getAtomic().time == 0:
            return None
        return self._miss.get()

    def close(self) -> None:
        for value in list(vars(self).values()):
            if hasattr(value, "close") and value is not self.inst:
                value.close()
