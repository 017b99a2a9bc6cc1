"""The hot path's shortcuts build exactly what the plain code would, and never go stale."""

from __future__ import annotations

import math

import pytest

from physics_core.core.estimator import PhysicalStateEstimator
from physics_core.core.types import ChassisSpeeds, LocalizationQuality, Pose2, Vector2

def test_reason_follows_a_changing_slip_loop_by_loop():
    est = PhysicalStateEstimator()
    pose = Pose2(0.0, 0.0, 0.0)
    reasons = []
    for i, slip in enumerate((0.0, 0.6, 0.6, 0.8, 0.2)):
        est.record_absolute_fix(i * 0.02)
        state = est.update(i * 0.02, pose, ChassisSpeeds(1.0, 0.0, 0.0), Vector2(0.0, 0.0), 0.0, slip)
        reasons.append(state.quality.reason)
    assert reasons == ["nominal", "wheel slip 60%", "wheel slip 60%", "wheel slip 80%", "wheel slip 20%"]


def _core():
    from physics_core.core.physics_core import PhysicsCore
    from physics_core.models.robot import RobotModel

    modules = ((0.37, 0.37), (0.37, -0.37), (-0.37, 0.37), (-0.37, -0.37))
    return PhysicsCore(RobotModel(mass_kg=54.4, track_width_m=0.74, wheelbase_m=0.74), modules)


def _sample(t, ax, vx=1.0):
    from physics_core.core.types import ModuleState, PhysicsSample

    modules = tuple(ModuleState(vx, 0.0) for _ in range(4))
    return PhysicsSample(t, Pose2(vx * t, 0.0, 0.0), ChassisSpeeds(vx, 0.0, 0.0), modules,
                         Vector2(ax, 0.0), 0.0)


def test_reused_telemetry_strings_follow_every_change():
    """Status, Level and Reason are reused only while their text holds; a hit's topics appear."""
    core = _core()
    seen_status, seen_collision = [], []
    for i in range(60):
        ax = -40.0 if 20 <= i < 24 else 0.0  # a hard hit from the front
        core.update(_sample(i * 0.02, ax))
        values = {v.suffix: v.value for v in core.telemetry()}
        assert values["Status"] == core.analyze().describe()
        assert values["Quality/Level"] == core.state().quality.level.value
        assert values["Quality/Reason"] == core.state().quality.reason
        seen_status.append(values["Status"])
        seen_collision.append(values.get("Collision/Timestamp"))
    assert "nominal" in seen_status and any(s.startswith("external push") for s in seen_status)
    event = core.analyze().last_collision
    assert event is not None and seen_collision[-1] == event.timestamp_s
    core.reset()
    assert core.telemetry() == []
    core.update(_sample(5.0, 0.0))
    values = {v.suffix: v.value for v in core.telemetry()}
    assert values["Status"] == "nominal" and "Collision/Timestamp" not in values


@pytest.mark.parametrize("now", [1.5, 1, True, math.inf, -math.inf, math.nan, None, "1.5"])
def test_health_age_fast_path_matches_the_rule(now):
    """Age = now - last sample for a finite number, +inf for anything else (never raises)."""
    core = _core()
    assert core.health(1.0).sample_age_s == math.inf  # no sample yet
    core.update(_sample(1.0, 0.0))
    age = core.health(now).sample_age_s
    try:
        expected = float(now) - 1.0 if math.isfinite(float(now)) else math.inf
    except (TypeError, ValueError):
        expected = math.inf
    assert age == expected


@pytest.mark.parametrize("extra, delay", [(0.05, 0.17), (0, 0.12), (-1.0, 0.12), (math.nan, 0.12),
                                          ("x", 0.12), (math.inf, math.inf)])
def test_launch_extra_delay_fast_path_matches_the_rule(extra, delay):
    core = _core()
    core.release_delay_s = 0.12
    from physics_core.core.prediction import LaunchStatePredictor

    core._launch_predictor = LaunchStatePredictor(0.12)
    core.update(_sample(1.0, 0.0))
    launch = core.predict_launch_state(extra)
    assert launch.release_delay_s == pytest.approx(delay)
    assert launch.quality.reason.endswith("(predicted)")


@pytest.mark.parametrize(
    "pose, speeds, part",
    [
        (Pose2("a", 0.0, 0.0), ChassisSpeeds(1.0, 0.0, 0.0), "pose (invalid)"),
        (Pose2(0.0, math.nan, 0.0), ChassisSpeeds(1.0, 0.0, 0.0), "pose (invalid)"),
        (Pose2(0.0, 0.0, 2e6), ChassisSpeeds(1.0, 0.0, 0.0), "pose (invalid)"),
        (Pose2(0.0, 0.0, 0.0), ChassisSpeeds(None, 0.0, 0.0), "chassis speeds (invalid)"),
        (Pose2(0.0, 0.0, 0.0), ChassisSpeeds(1.0, 0.0, math.inf), "chassis speeds (invalid)"),
        (Pose2(0.0, 0.0, 0.0), ChassisSpeeds(1.0, 1e4, 0.0), "chassis speeds (invalid)"),
    ],
)
def test_a_bad_pose_or_speeds_of_the_exact_type_is_dropped(pose, speeds, part):
    """A Pose2 or ChassisSpeeds holding a bad field is checked as strictly as any other value, and never raises."""
    from physics_core.core.types import PhysicsSample

    core = _core()
    core.update(_sample(1.0, 0.0))
    before = core.state()
    assert core.update(PhysicsSample(1.02, pose, speeds)) is before
    assert core.dropped_sample_count == 1
    assert part in core.health(1.02).degraded_inputs


@pytest.mark.parametrize("accel", [Vector2("x", 0.0), Vector2(0.0, math.nan), Vector2(2e4, 0.0)])
def test_a_bad_acceleration_of_the_exact_type_is_rejected(accel):
    from physics_core.core.types import ModuleState, PhysicsSample

    core = _core()
    core.update(_sample(1.0, 0.0))
    modules = tuple(ModuleState(1.0, 0.0) for _ in range(4))
    state = core.update(PhysicsSample(1.02, Pose2(1.02, 0.0, 0.0), ChassisSpeeds(1.0, 0.0, 0.0),
                                      modules, accel, 0.0))
    assert state.timestamp_s == 1.02 and math.isfinite(state.speed_mps)
    assert "accelerometer (invalid)" in core.health(1.02).degraded_inputs


def test_the_core_hands_the_estimator_what_its_own_rotation_would_give():
    """BALANCED rotates speeds and IMU once and calls update_field: every step must equal a twin
    estimator's update() with the raw sample, missing, zero (frozen) and turning IMU included."""
    from physics_core.core.types import ModuleState, PhysicsSample

    class Checked(PhysicalStateEstimator):
        def __init__(self):
            super().__init__()
            self.twin = PhysicalStateEstimator()
            self.sample = None
            self.steps = 0

        def update_field(self, t, pose, wx, wy, amx, amy, has_accel, yaw, slip):
            got = super().update_field(t, pose, wx, wy, amx, amy, has_accel, yaw, slip)
            s = self.sample
            accel = s.robot_acceleration_mps2 if has_accel else None
            assert repr(got) == repr(self.twin.update(t, pose, s.robot_speeds, accel, yaw, slip))
            self.steps += 1
            return got

    core = _core()
    core._estimator = checked = Checked()
    for i in range(120):
        t = i * 0.02
        heading = 0.9 * t
        accel = None if i % 17 == 3 else (Vector2(0.0, 0.0) if 40 <= i < 50 else Vector2(1.5 - t, 0.4))
        sample = PhysicsSample(t, Pose2(t, 0.5 * t, heading), ChassisSpeeds(2.0 + t, -0.3, 0.9),
                               tuple(ModuleState(2.0 + t, 0.1) for _ in range(4)), accel, 0.9)
        checked.sample = sample
        core.update(sample)
    assert checked.steps == 120


def test_health_names_the_profile_it_is_given_even_when_it_changes():
    """The (profile, detail) pair is named once per profile, not once per core."""
    from physics_core.core.physics_core import Profile

    core = _core()
    core.update(_sample(1.0, 0.0))
    assert core.health(1.0).describe() == "healthy (BALANCED)"
    core.profile = Profile.SYSTEMCORE
    assert core.health(1.0).describe() == "healthy (BALANCED, SYSTEMCORE is reserved)"
    core.profile = Profile.MINIMAL
    assert (core.health(1.0).profile, core.health(1.0).profile_detail) == ("MINIMAL", "")


@pytest.mark.parametrize("confidence, level", [(1.0, "HIGH"), (0.75, "HIGH"), (0.7499, "MODERATE"),
                                               (0.45, "MODERATE"), (0.4499, "LOW"), (0.15, "LOW"),
                                               (0.1499, "LOST"), (-1.0, "LOST"), (math.nan, "LOST")])
def test_the_confidence_level_thresholds(confidence, level):
    """Quality.level and ConfidenceLevel.from_confidence share one rule (a module function)."""
    from physics_core.core.types import ConfidenceLevel

    quality = LocalizationQuality(confidence, 0.1, 0.1, 0.1, 1.0, "x")
    assert quality.level is ConfidenceLevel.from_confidence(confidence) is ConfidenceLevel[level]
