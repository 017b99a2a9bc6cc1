"""PhysicalStateEstimatorTest, ported: the reference's numbers at its tolerances."""

from __future__ import annotations

import math

import pytest

from physics_core.core.estimator import PhysicalStateEstimator
from physics_core.core.types import ORIGIN, ChassisSpeeds, ConfidenceLevel, Pose2, Vector2
from physics_core.errors import ConfigurationError

ZERO = Vector2(0.0, 0.0)


def step(est, t, vx, *, slip=0.0, accel=ZERO, pose=ORIGIN, vy=0.0, yaw=0.0):
    return est.update(t, pose, ChassisSpeeds(vx, vy, 0.0), accel, yaw, slip)


def test_the_first_sample_takes_the_wheels_at_face_value():
    est = PhysicalStateEstimator()
    state = step(est, 0.0, 2.0)
    assert state.field_velocity.vx_mps == pytest.approx(2.0, abs=1e-9)
    assert state.acceleration_mps2 == 0.0
    assert est.initialized


def test_wheel_trust_falls_as_slip_rises():
    est = PhysicalStateEstimator()
    assert est.kinematic_weight(0.0) == pytest.approx(0.98, abs=1e-9)
    assert est.kinematic_weight(1.0) == pytest.approx(0.005, abs=1e-9)
    assert est.kinematic_weight(0.5) == pytest.approx(0.4925, abs=1e-9)
    assert est.kinematic_weight(5.0) == pytest.approx(0.005, abs=1e-9)


def test_a_long_slip_eventually_re_anchors_to_the_wheels():
    est = PhysicalStateEstimator(slip_budget_s=1.0)
    for i in range(25):
        step(est, i * 0.02, 2.0, slip=1.0)
    assert est.slip_budget_exhaustion <= 0.6
    assert est.kinematic_weight(1.0) == pytest.approx(0.005, abs=1e-9)
    for i in range(25, 80):
        step(est, i * 0.02, 2.0, slip=1.0)
    assert est.slip_budget_exhaustion == pytest.approx(1.0)
    assert est.kinematic_weight(1.0) == pytest.approx(0.98, abs=1e-9)


def test_the_budget_floor_ramps_linearly_over_the_last_forty_percent():
    est = PhysicalStateEstimator()  # 2 s budget: floor 0.005 until 1.2 s, 0.98 at 2.0 s
    est.slip_spent_s = 1.6  # exhaustion 0.8, half-way up the ramp
    assert est.kinematic_weight(1.0) == pytest.approx(0.005 + 0.975 * 0.5, abs=1e-12)


def test_the_slip_budget_refills_while_the_wheels_grip():
    est = PhysicalStateEstimator()
    for i in range(60):
        step(est, i * 0.02, 2.0, slip=1.0)
    assert est.slip_spent_s > 0.5
    for i in range(60, 200):
        step(est, i * 0.02, 2.0, slip=0.0)
    assert est.slip_spent_s == 0.0


def test_a_slipping_wheel_is_largely_ignored_in_favour_of_the_imu():
    est = PhysicalStateEstimator()
    step(est, 0.0, 2.0)
    state = step(est, 0.02, 4.0, slip=1.0)
    assert state.field_velocity.vx_mps == pytest.approx(0.005 * 4 + 0.995 * 2, abs=1e-9)
    assert state.field_velocity.vx_mps == pytest.approx(2.01, abs=1e-9)


def test_with_no_slip_the_wheels_win_almost_outright():
    est = PhysicalStateEstimator()
    step(est, 0.0, 2.0)
    assert step(est, 0.02, 4.0).field_velocity.vx_mps == pytest.approx(3.96, abs=1e-9)


def test_without_an_accelerometer_slip_cannot_down_weight_the_wheels():
    est = PhysicalStateEstimator(has_accelerometer=False)
    for s in (0.0, 0.5, 1.0, 5.0):
        assert est.kinematic_weight(s) == pytest.approx(0.98)
    step(est, 0.0, 2.0, accel=None)
    assert step(est, 0.02, 4.0, slip=1.0, accel=None).field_velocity.vx_mps == pytest.approx(3.96)
    # The same holds per sample: a default estimator given no reading this loop.
    est = PhysicalStateEstimator()
    assert est.kinematic_weight(1.0, acceleration_available=False) == pytest.approx(0.98)
    step(est, 0.0, 2.0, accel=None)
    assert step(est, 0.02, 4.0, slip=1.0, accel=None).field_velocity.vx_mps == pytest.approx(3.96)


def test_robot_relative_inputs_are_rotated_into_field_coordinates():
    est = PhysicalStateEstimator()
    state = step(est, 0.0, 3.0, pose=Pose2(0.0, 0.0, math.pi / 2))
    assert state.field_velocity.vx_mps == pytest.approx(0.0, abs=1e-9)
    assert state.field_velocity.vy_mps == pytest.approx(3.0, abs=1e-9)


def test_confidence_decays_without_an_absolute_fix_and_recovers_with_one():
    est = PhysicalStateEstimator()
    est.record_absolute_fix(0.0)
    q = step(est, 0.0, 1.0).quality
    assert q.confidence == pytest.approx(1.0)
    assert q.level is ConfidenceLevel.HIGH
    assert q.translation_std_m == pytest.approx(0.02)
    assert q.rotation_std_rad == pytest.approx(math.radians(1.0))
    assert q.velocity_std_mps == pytest.approx(0.05)
    assert q.reason == "nominal"
    q = step(est, 4.0, 1.0).quality
    assert q.confidence == pytest.approx(0.60, abs=1e-9)
    assert q.level is ConfidenceLevel.MODERATE
    assert q.reason == "vision stale 4.0 s"
    est.record_absolute_fix(4.0)
    assert step(est, 4.02, 1.0).quality.confidence > 0.99


def test_a_fix_every_loop_costs_only_the_loop_of_staleness():
    est = PhysicalStateEstimator()
    for i in range(10):
        est.record_absolute_fix(i * 0.02)
        q = step(est, (i + 1) * 0.02, 1.0).quality
    assert q.confidence == pytest.approx(1 - 0.4 * 0.02 / 3, abs=1e-9)  # 0.997333


def test_a_robot_that_has_never_seen_a_tag_says_so():
    q = step(PhysicalStateEstimator(), 0.0, 3.0).quality
    assert q.confidence == pytest.approx(0.60)
    assert q.reason == "no absolute fix yet"
    assert q.time_since_absolute_fix_s == math.inf
    assert q.translation_std_m == pytest.approx(0.412, abs=1e-9)
    assert q.rotation_std_rad == pytest.approx(0.150098, abs=1e-6)
    assert q.velocity_std_mps == pytest.approx(0.63, abs=1e-9)


def test_slip_costs_confidence_and_is_named_as_the_reason():
    est = PhysicalStateEstimator()
    est.record_absolute_fix(0.0)
    q = step(est, 0.0, 2.0, slip=1.0).quality
    assert q.confidence < 0.7
    assert q.reason.startswith("wheel slip")
    assert q.reason == "wheel slip 100%"


def test_uncertainty_grows_as_confidence_falls():
    early = PhysicalStateEstimator()
    early.record_absolute_fix(0.0)
    a = step(early, 0.0, 1.0).quality
    late = PhysicalStateEstimator()
    late.record_absolute_fix(0.0)
    b = step(late, 10.0, 1.0).quality
    assert b.confidence < a.confidence
    assert b.translation_std_m > a.translation_std_m
    assert b.velocity_std_mps > a.velocity_std_mps
    assert b.rotation_std_rad > a.rotation_std_rad


def test_a_long_gap_restarts_from_the_wheels_rather_than_integrating_across_it():
    est = PhysicalStateEstimator()
    step(est, 0.0, 2.0, accel=Vector2(5.0, 0.0))
    state = step(est, 1.0, 0.5, accel=Vector2(5.0, 0.0))
    assert state.field_velocity.vx_mps == pytest.approx(0.5, abs=1e-9)
    assert state.acceleration_mps2 == 0.0


def test_sensor_disagreement_is_reported_for_calibration_hunting():
    est = PhysicalStateEstimator()
    step(est, 0.0, 2.0)
    step(est, 0.02, 3.0)
    assert est.sensor_disagreement_mps == pytest.approx(1.0, abs=1e-9)


def test_pose_is_passed_through_untouched():
    pose = Pose2(1.25, -3.5, 7.0)  # unwrapped heading kept as given
    assert step(PhysicalStateEstimator(), 0.0, 1.0, pose=pose).pose is pose


def test_reset_returns_it_to_the_unknown_state():
    est = PhysicalStateEstimator()
    step(est, 0.0, 2.0)
    step(est, 0.02, 3.0)
    est.reset()
    assert not est.initialized
    assert est.state.quality.confidence == 0.0
    assert est.sensor_disagreement_mps == 0.0


def test_reset_keeps_the_slip_budget_as_the_reference_does():
    est = PhysicalStateEstimator()
    for i in range(10):
        step(est, i * 0.02, 2.0, slip=1.0)
    spent = est.slip_spent_s
    assert spent > 0.0
    est.reset()
    assert est.slip_spent_s == spent


@pytest.mark.parametrize(
    "kwargs",
    [
        {"kinematic_trust": 0.0},
        {"kinematic_trust": 1.5},
        {"minimum_kinematic_trust": 0.0},
        {"kinematic_trust": 0.3, "minimum_kinematic_trust": 0.5},
        {"slip_budget_s": 0.0},
        {"absolute_fix_half_life_s": 0.0},
        {"residual_scale_mps": -1.0},
        {"max_sample_gap_s": 0.0},
    ],
)
def test_bad_configuration_is_rejected(kwargs):
    with pytest.raises(ConfigurationError):
        PhysicalStateEstimator(**kwargs)


def test_the_worked_velocity_observation_example():
    """Spec 5.6: one update at vx 2 without a fix (std 0.63), then (2.5, 0) with sigma 0.1."""
    est = PhysicalStateEstimator()
    assert not est.apply_velocity_observation(Vector2(1.0, 0.0), 0.1)  # nothing to fuse yet
    step(est, 0.0, 2.0)
    assert est.apply_velocity_observation(Vector2(2.5, 0.0), 0.1)
    state = est.state
    assert 0.3969 / 0.4069 == pytest.approx(0.975424, abs=1e-6)
    assert state.field_velocity.vx_mps == pytest.approx(2.487712, abs=1e-6)
    assert state.quality.velocity_std_mps == pytest.approx(0.098764, abs=1e-6)
    assert not est.apply_velocity_observation(None, 0.1)
    assert not est.apply_velocity_observation(Vector2(1.0, 0.0), 0.0)
