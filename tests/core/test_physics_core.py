"""PhysicsCoreTest and the acceptance seeds of spec-core-pipeline section 17, ported.

Robot: 60 kg, 0.7 x 0.7 m, CoM 0.2 m, mu 1; square swerve at +-0.35 m; 50 Hz; pose at the origin.
"""

from __future__ import annotations

import math

import pytest

from physics_core.core.physics_core import PhysicsCore, Profile
from physics_core.core.prediction import pose_covariance
from physics_core.core.types import (
    ChassisSpeeds,
    ModuleState,
    PhysicsSample,
    Pose2,
    PoseObservation,
    Vector2,
    VelocityObservation,
)
from physics_core.errors import ConfigurationError

from corekit import SQUARE_035, rolling, sample

G = 9.80665


def make(robot, **kw) -> PhysicsCore:
    kw.setdefault("module_positions_m", SQUARE_035)
    return PhysicsCore(robot, **kw)


def topics(core) -> dict:
    return {v.suffix: v.value for v in core.telemetry()}


def with_module(states, index, speed):
    states = list(states)
    states[index] = ModuleState(speed, states[index].angle_rad)
    return tuple(states)


# --- seed 1 and the fresh core ------------------------------------------------------------


def test_a_fresh_core_reports_that_it_is_not_running_yet(core_robot):
    core = make(core_robot, release_delay_s=0.12)
    health = core.health(0.0)
    assert not health.running
    assert not health.is_healthy
    assert "never been called" in health.describe()
    assert health.describe() == "not running - update() has never been called"
    assert core.state().quality.confidence == 0.0
    assert core.analyze().describe() == "nominal"
    assert core.telemetry() == []  # nothing published before the first update


# --- seed 2 -------------------------------------------------------------------------------


def test_one_update_produces_a_fused_state_and_a_healthy_core(core_robot):
    core = make(core_robot)
    state = core.update(sample(0.0, 3.0))
    assert state.field_velocity.vx_mps == pytest.approx(3.0, abs=1e-9)
    health = core.health(0.0)
    assert health.running and health.is_healthy
    assert health.describe() == "healthy (BALANCED)"
    assert core.analyze().slip_factor == 0.0
    assert core.state() is state


def test_the_first_frame_publishes_the_reference_values(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 3.0))
    t = topics(core)
    assert t["Velocity/X"] == 3.0 and t["Speed"] == 3.0 and t["Acceleration"] == 0.0
    assert t["Quality/Confidence"] == pytest.approx(0.6)
    assert t["Quality/Level"] == "MODERATE"
    assert t["Quality/TranslationStdDev"] == pytest.approx(0.412, abs=1e-9)
    assert t["Quality/Reason"] == "no absolute fix yet"
    assert (t["Slip/Factor"], t["Slip/Peak"], t["Slip/WorstModule"]) == (0.0, 0.0, -1)
    assert t["Slip/ModuleScores"] == (0.0, 0.0, 0.0, 0.0)
    assert t["TractionUsage"] == 0.0 and t["TippingUsage"] == 0.0
    assert (t["Disturbance/MpsSq"], t["Disturbance/Fraction"], t["Disturbance/Degrees"]) == (0, 0, 0)
    assert t["SensorDisagreement"] == 0.0
    assert t["Status"] == "nominal"
    assert t["PoseArray"] == (0.0, 0.0, 0.0)
    assert t["Pose"] == (0.0, 0.0, 0.0)
    assert "Collision/Timestamp" not in t and "RejectedObservations" not in t
    q = core.state().quality
    assert q.rotation_std_rad == pytest.approx(0.150098, abs=1e-6)
    assert q.velocity_std_mps == pytest.approx(0.63, abs=1e-9)


def test_health_goes_stale_when_updates_stop(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 3.0))
    assert core.health(0.4).is_healthy
    health = core.health(2.0)
    assert health.running and not health.is_healthy
    assert health.describe().startswith("stale")
    assert health.describe() == "stale - last update 2.0 s ago"
    assert health.sample_age_s == pytest.approx(2.0)


# --- seed 3 -------------------------------------------------------------------------------


def test_a_fix_at_the_sample_time_gives_full_confidence_and_a_gap_restarts(core_robot):
    core = make(core_robot)
    assert core.observe(PoseObservation(0.0, Pose2(0.0, 0.0, 0.0)))
    q = core.update(sample(0.0, 1.0)).quality
    assert q.confidence == pytest.approx(1.0)
    assert q.level.value == "HIGH"
    assert (q.translation_std_m, q.velocity_std_mps) == pytest.approx((0.02, 0.05))
    assert q.rotation_std_rad == pytest.approx(math.radians(1.0))
    assert q.reason == "nominal"
    q = core.update(sample(4.0, 1.0)).quality
    assert q.confidence == pytest.approx(0.60, abs=1e-9)
    assert q.reason == "vision stale 4.0 s"


# --- seed 5: a slipping module ------------------------------------------------------------


def test_a_slipping_module_reaches_the_analysis_and_costs_confidence(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 3.0))
    for i in range(1, 6):
        core.update(sample(i * 0.02, 3.0, modules=with_module(rolling(3.0), 1, 6.0)))
    a = core.analyze()
    assert a.worst_module == 1
    assert a.peak_slip == pytest.approx(1 - 0.7**5, abs=1e-5)  # 0.83193
    assert a.slip_factor == pytest.approx(0.20798, abs=1e-5)
    assert a.is_slipping
    assert a.describe() == "module 1 slipping (83%)"
    assert core.state().quality.confidence < 0.6
    assert core.state().quality.confidence == pytest.approx(0.5272, abs=1e-4)
    assert topics(core)["Slip/WorstModule"] == 1


# --- seed 6: the collision table of section 7.2 ------------------------------------------


def test_the_collision_table_loop_by_loop(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 2.0))
    rows = []
    for t in (0.02, 0.04, 0.06):
        core.update(sample(t, 2.0, accel=(0.0, -15.0)))
        rows.append((core._disturbance.impact_evidence, core.analyze().disturbance_mps2,
                     core.analyze().last_collision))
        if t == 0.02:
            assert core.sensor_disagreement_mps == pytest.approx(0.30, abs=1e-9)
            assert core.state().quality.confidence == pytest.approx(0.525, abs=1e-9)
    assert rows[0][0] == pytest.approx(0.61183, abs=1e-5) and rows[0][1] == pytest.approx(6.0)
    assert rows[1][0] == pytest.approx(0.97893, abs=1e-5) and rows[1][1] == pytest.approx(9.6)
    assert rows[0][2] is None and rows[1][2] is None
    assert rows[2][0] == pytest.approx(1.19919, abs=1e-5) and rows[2][1] == pytest.approx(11.76)
    event = rows[2][2]
    assert event.timestamp_s == 0.06
    assert event.magnitude_mps2 == pytest.approx(11.76)
    assert event.peak_force_n == pytest.approx(705.6)
    assert math.degrees(event.direction_rad) == pytest.approx(-90.0)
    t = topics(core)
    assert t["Collision/Timestamp"] == 0.06
    assert t["Collision/MpsSq"] == pytest.approx(11.76)
    assert t["Collision/Newtons"] == pytest.approx(705.6)
    # Latched: re-published with the same values, and no second event inside 0.5 s.
    for i in range(4, 20):
        core.update(sample(i * 0.02, 2.0, accel=(0.0, -15.0)))
        assert core.analyze().last_collision is event
    assert topics(core)["Collision/Timestamp"] == 0.06


def test_an_impact_becomes_a_collision_event_in_the_analysis(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 2.0))
    for i in range(1, 9):
        core.update(sample(i * 0.02, 2.0, accel=(0.0, -15.0)))
    a = core.analyze()
    assert a.last_collision is not None
    assert a.disturbance_mps2 > 5.0
    assert a.last_collision.peak_force_n > 0.0


def test_without_an_accelerometer_diagnostics_stay_quiet_but_estimation_keeps_working(core_robot):
    core = make(core_robot)
    for i in range(6):
        core.update(sample(i * 0.02, 2.0, accel=None))
    assert core.state().field_velocity.vx_mps == pytest.approx(2.0, abs=1e-9)
    assert core.analyze().disturbance_mps2 == 0.0
    assert core.analyze().last_collision is None


def test_a_gap_in_accelerometer_data_does_not_fake_a_huge_wheel_acceleration(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 1.1))
    core.update(sample(0.02, 1.1))
    for i in range(2, 51):  # about a second without the IMU while the wheels speed up
        core.update(sample(i * 0.02, 1.1 + (3.5 - 1.1) * (i - 1) / 50, accel=None))
    core.update(sample(1.02, 3.5))
    assert core.analyze().disturbance_mps2 < 1.0
    assert core.analyze().last_collision is None


# --- seed 7: MINIMAL ----------------------------------------------------------------------


def test_the_minimal_profile_skips_slip_and_diagnostics(core_robot):
    core = make(core_robot, profile="MINIMAL")
    assert core.profile is Profile.MINIMAL
    for i in range(8):
        core.update(sample(i * 0.02, 3.0, modules=with_module(rolling(3.0), 0, 9.0), accel=(0.0, -20.0)))
    a = core.analyze()
    assert a.slip_factor == 0.0 and a.worst_module == -1
    assert a.last_collision is None
    assert core.state().field_velocity.vx_mps == pytest.approx(3.0, abs=1e-9)
    t = topics(core)
    assert "Slip/ModuleScores" not in t and "Collision/Timestamp" not in t
    assert (t["Disturbance/MpsSq"], t["Disturbance/Fraction"], t["Disturbance/Degrees"]) == (0, 0, 0)
    assert core.health(0.14).profile == "MINIMAL"
    assert core.health(0.14).describe() == "healthy (MINIMAL)"


def test_without_kinematics_there_is_no_slip_scoring(core_robot):
    core = PhysicsCore(core_robot)
    core.update(sample(0.0, 3.0, modules=with_module(rolling(3.0), 0, 9.0)))
    t = topics(core)
    assert (t["Slip/Factor"], t["Slip/Peak"], t["Slip/WorstModule"]) == (0.0, 0.0, -1)
    assert "Slip/ModuleScores" not in t


# --- seed 8: observations -----------------------------------------------------------------


def test_a_teleporting_vision_frame_is_rejected_rather_than_believed(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 0.0))
    assert not core.observe(PoseObservation(0.0, Pose2(5.0, 5.0, 0.0)))
    assert core.rejected_observation_count == 1
    t = topics(core)
    assert t["RejectedObservations"] == 1
    assert t["LastRejectionMeters"] == pytest.approx(7.0710678, abs=1e-7)
    assert core.observe(PoseObservation(0.0, Pose2(0.3, 0.0, 0.0)))
    assert core.rejected_observation_count == 1


def test_an_observation_before_the_first_update_is_never_gated(core_robot):
    core = make(core_robot)
    assert core.observe(PoseObservation(0.0, Pose2(50.0, 5.0, 0.0)))
    assert core.rejected_observation_count == 0


def test_an_accepted_vision_frame_restores_confidence_without_moving_the_pose(core_robot):
    core = make(core_robot)
    pose = Pose2(1.0, 2.0, 0.5)
    before = core.update(sample(0.0, 1.0, pose=pose)).quality.confidence
    assert core.observe(PoseObservation(0.0, Pose2(1.2, 2.0, 0.5)))
    after = core.update(sample(0.02, 1.0, pose=pose))
    assert after.quality.confidence > before
    assert after.quality.confidence == pytest.approx(1 - 0.4 * 0.02 / 3, abs=1e-9)  # 0.997333
    assert after.pose == pose


def test_a_velocity_observation_is_only_accepted_once_there_is_an_estimate_to_fuse_with(core_robot):
    core = make(core_robot)
    obs = VelocityObservation(0.0, Vector2(2.0, 0.0), 0.1)
    assert not core.observe(obs)
    core.update(sample(0.0, 2.0))
    assert core.observe(obs)
    assert not core.observe(None)


def test_range_bearing_and_contact_observations_only_reset_staleness(core_robot):
    from physics_core.core.types import BearingObservation, ContactObservation, RangeObservation

    for obs in (
        RangeObservation(0.0, Vector2(50.0, 0.0), 3.0, 0.1),
        BearingObservation(0.0, Vector2(4.0, 3.0), 0.2, 0.05),
        ContactObservation(0.0, 0.0, 0.0, 0.45, 0.02),
    ):
        core = make(core_robot)
        core.update(sample(0.0, 1.0))
        assert core.observe(obs)  # ungated, whatever the geometry says
        assert core.update(sample(0.02, 1.0)).quality.confidence > 0.99


# --- launch, usage, RobotStateSource --------------------------------------------------------


def test_the_launch_state_leads_the_robot_by_the_configured_release_delay(core_robot):
    core = make(core_robot, release_delay_s=0.12)
    core.update(sample(0.0, 4.0))
    launch = core.predict_launch_state()
    assert launch.release_delay_s == pytest.approx(0.12)
    assert launch.pose.x_m == pytest.approx(0.48, abs=1e-9)
    assert launch.timestamp_s == pytest.approx(0.12)
    assert launch.quality.confidence == pytest.approx(0.6 * math.exp(-0.16), abs=1e-6)  # 0.511286
    assert launch.quality.translation_std_m == pytest.approx(0.4876, abs=1e-9)
    assert launch.quality.velocity_std_mps == pytest.approx(0.63, abs=1e-9)
    assert launch.miss_radius_m(1.0) == pytest.approx(1.1176, abs=1e-9)
    later = core.predict_launch_state(0.08)
    assert later.release_delay_s == pytest.approx(0.20)
    assert later.pose.x_m == pytest.approx(0.80, abs=1e-9)


def test_a_zero_release_delay_returns_the_current_state_undegraded(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 4.0))
    launch = core.predict_launch_state()
    assert launch.quality is core.state().quality
    assert core.predict(0.0) is core.state()


def test_traction_and_tipping_usage_come_out_of_the_model(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 0.0, accel=(10.0, 0.0)))
    core.update(sample(0.02, 0.2, accel=(10.0, 0.0)))
    a = core.analyze()
    assert a.traction_usage > 0.0
    assert a.tipping_usage < a.traction_usage
    assert not core.drivetrain_model().is_tipping_limited()


def test_the_live_tipping_limit_replaces_the_static_one_and_none_restores_it(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 0.0, accel=(10.0, 0.0)))
    core.update(sample(0.02, 0.2, accel=(10.0, 0.0)))
    static = core.analyze().tipping_usage
    accel = core.state().acceleration_mps2
    core.set_tipping_limit_mps2(4.0)
    core.update(sample(0.04, 0.4, accel=(10.0, 0.0)))
    assert core.analyze().tipping_usage == pytest.approx(core.state().acceleration_mps2 / 4.0)
    core.set_tipping_limit_mps2(None)
    assert core.tipping_limit_mps2 == core.drivetrain_model().max_tipping_acceleration_mps2()
    assert static == pytest.approx(accel / core.tipping_limit_mps2)
    for unknown in (math.nan, math.inf, "four"):
        core.set_tipping_limit_mps2(unknown)
        assert core.tipping_limit_mps2 == core.drivetrain_model().max_tipping_acceleration_mps2()
    for i, past_the_edge in enumerate((-1.0, 0.0, 5e-324)):
        core.set_tipping_limit_mps2(past_the_edge)
        assert core.tipping_limit_mps2 == 1e-3  # any acceleration is far over it, yet finite
        core.update(sample(0.06 + 0.02 * i, 0.6 + 0.2 * i, accel=(10.0, 0.0)))
        assert math.isfinite(core.analyze().tipping_usage) and core.analyze().is_near_tipping


def test_physics_core_satisfies_the_robot_state_source_contract(core_robot):
    core = make(core_robot)
    pose = Pose2(2.0, 1.0, 0.3)
    core.observe(PoseObservation(1.5, pose))
    state = core.update(sample(1.5, 2.0, pose=pose))
    assert state.pose == pose
    assert state.timestamp_s == 1.5
    assert state.field_velocity.vx_mps > 0.0
    assert state.quality.confidence > 0.0
    cov = pose_covariance(state.quality)
    sigma = state.quality.translation_std_m
    assert cov[0, 0] == pytest.approx(sigma**2) and cov[1, 1] == pytest.approx(sigma**2)
    assert cov[0, 1] == 0.0


# --- seed 9: reset --------------------------------------------------------------------------


def test_reset_clears_everything_but_the_rejection_count(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 3.0, modules=with_module(rolling(3.0), 1, 6.0)))
    core.observe(PoseObservation(0.0, Pose2(5.0, 5.0, 0.0)))
    core.reset()
    health = core.health(0.0)
    assert not health.running
    assert core.analyze().slip_factor == 0.0 and core.analyze().peak_slip == 0.0
    assert core.state().quality.confidence == 0.0
    assert core.rejected_observation_count == 1
    assert core.telemetry() == []


# --- seed 10: configuration -----------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"release_delay_s": -1.0}, "release_delay_s"),
        ({"release_delay_s": math.nan}, "release_delay_s"),
        ({"pose_outlier_gate_m": 0.0}, "pose_outlier_gate_m"),
        ({"pose_outlier_gate_m": math.nan}, "pose_outlier_gate_m"),
        ({"profile": "TURBO"}, "profile must be one of MINIMAL, BALANCED, ADVANCED, SYSTEMCORE"),
        ({"expected_inputs": {"lidar"}}, "unknown input(s) lidar"),
        ({"module_positions_m": [(0.3, math.inf)]}, "module_positions_m[0]"),
    ],
)
def test_bad_configuration_is_rejected(core_robot, kwargs, message):
    with pytest.raises(ConfigurationError) as err:
        make(core_robot, **kwargs)
    assert message in str(err.value)


def test_a_core_needs_a_robot_and_a_sample_needs_a_pose():
    with pytest.raises(ConfigurationError, match="RobotModel is required"):
        PhysicsCore(None)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="pose"):
        PhysicsSample(0.0, None, ChassisSpeeds(0, 0, 0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="std_dev"):
        PoseObservation(0.0, Pose2(0, 0, 0), 0.0)


@pytest.mark.parametrize("name", ["MINIMAL", "BALANCED", "ADVANCED", "SYSTEMCORE", "balanced"])
def test_profiles_parse_from_their_names(core_robot, name):
    assert make(core_robot, profile=name).profile.value == name.upper()


@pytest.mark.parametrize("profile", ["BALANCED", "SYSTEMCORE"])  # ADVANCED: tests/advanced
def test_the_reserved_profiles_behave_as_balanced(core_robot, profile):
    runs = []
    for p in ("BALANCED", profile):
        core = make(core_robot, profile=p)
        for i in range(10):
            core.update(sample(i * 0.02, 3.0, modules=with_module(rolling(3.0), 1, 4.0), accel=(0, -12)))
        runs.append([v for v in core.telemetry()])
    assert runs[0] == runs[1]
