"""StatePredictorTest, ported, plus LaunchState and the pose covariance."""

from __future__ import annotations

import math

import pytest

from physics_core.core.prediction import LaunchStatePredictor, StatePredictor, pose_covariance
from physics_core.core.types import (
    ORIGIN,
    ChassisSpeeds,
    ConfidenceLevel,
    LaunchState,
    LocalizationQuality,
    PhysicalRobotState,
    Pose2,
    Vector2,
)
from physics_core.errors import ConfigurationError

GOOD = LocalizationQuality(1.0, 0.02, 0.01, 0.05, 0.0, "nominal")


def moving(v0: float, a0: float, *, omega: float = 0.0, quality=GOOD, t: float = 0.0):
    return PhysicalRobotState(t, ORIGIN, ChassisSpeeds(v0, 0.0, omega), Vector2(a0, 0.0), 0.0, quality)


def test_constant_acceleration_matches_the_textbook_integrals():
    out = StatePredictor.constant_acceleration().predict(moving(2.0, 1.0), 1.0)
    assert out.field_velocity.vx_mps == pytest.approx(3.0, abs=1e-9)
    assert out.pose.x_m == pytest.approx(2.5, abs=1e-9)
    assert out.field_acceleration_mps2.x == pytest.approx(1.0, abs=1e-9)
    assert out.timestamp_s == pytest.approx(1.0, abs=1e-9)


def test_decaying_acceleration_predicts_less_motion_than_holding_it_constant():
    start = moving(2.0, 4.0)
    decaying = StatePredictor().predict(start, 0.5)
    constant = StatePredictor.constant_acceleration().predict(start, 0.5)
    assert decaying.pose.x_m < constant.pose.x_m
    assert decaying.field_velocity.vx_mps < constant.field_velocity.vx_mps
    assert decaying.field_acceleration_mps2.x < constant.field_acceleration_mps2.x


def test_decayed_acceleration_follows_the_closed_form_solution():
    tau, h, v0, a0 = 0.3, 0.3, 2.0, 4.0
    out = StatePredictor(acceleration_time_constant_s=tau).predict(moving(v0, a0), h)
    g = tau * (1 - math.exp(-h / tau))
    assert out.field_velocity.vx_mps == pytest.approx(v0 + a0 * g, abs=1e-9)
    assert out.pose.x_m == pytest.approx(v0 * h + a0 * tau * (h - g), abs=1e-9)
    assert out.field_acceleration_mps2.x == pytest.approx(a0 * math.exp(-h / tau), abs=1e-9)
    assert out.field_velocity.vx_mps == pytest.approx(2.758545, abs=1e-6)
    assert out.pose.x_m == pytest.approx(0.732437, abs=1e-6)
    assert out.field_acceleration_mps2.x == pytest.approx(1.471518, abs=1e-6)


def test_over_short_horizons_both_models_agree_closely_enough_for_a_shot():
    start = moving(3.0, 3.0)
    a = StatePredictor().predict(start, 0.12).pose.x_m
    b = StatePredictor.constant_acceleration().predict(start, 0.12).pose.x_m
    assert abs(a - b) < 0.01


def test_zero_and_negative_horizons_return_the_starting_state():
    start = moving(2.0, 1.0)
    assert StatePredictor().predict(start, 0.0) is start
    assert StatePredictor().predict(start, -1.0) is start


def test_horizons_beyond_the_maximum_are_clamped_rather_than_refused():
    out = StatePredictor(max_horizon_s=0.5).predict(moving(2.0, 0.0), 10.0)
    assert out.timestamp_s == pytest.approx(0.5)
    assert out.pose.x_m == pytest.approx(1.0)


def test_heading_integrates_with_the_turn_rate():
    out = StatePredictor().predict(moving(0.0, 0.0, omega=math.pi / 2), 1.0)
    assert math.degrees(out.pose.heading_rad) == pytest.approx(90.0, abs=1e-9)
    assert out.field_velocity.omega_rad_per_s == pytest.approx(math.pi / 2)


def test_the_predicted_heading_wraps_like_rotation2d_addition():
    start = PhysicalRobotState(0.0, Pose2(0.0, 0.0, 3.0), ChassisSpeeds(0, 0, 1.0), Vector2(0, 0), 0.0, GOOD)
    out = StatePredictor().predict(start, 0.5)
    assert out.pose.heading_rad == pytest.approx(3.5 - 2 * math.pi, abs=1e-12)


def test_prediction_costs_confidence_and_adds_uncertainty():
    start = moving(2.0, 1.0, quality=LocalizationQuality(0.9, 0.05, 0.02, 0.2, 0.0, "nominal"))
    near = StatePredictor().predict(start, 0.05)
    far = StatePredictor().predict(start, 0.80)
    assert far.quality.confidence < near.quality.confidence
    assert far.quality.translation_std_m > near.quality.translation_std_m
    assert far.quality.velocity_std_mps > near.quality.velocity_std_mps
    assert far.quality.reason.endswith("(predicted)")
    empty = moving(1.0, 0.0, quality=LocalizationQuality(0.9, 0.05, 0.02, 0.2, 0.0, ""))
    assert StatePredictor().predict(empty, 0.1).quality.reason == "predicted"


def test_the_degraded_quality_numbers():
    """Spec 8.1: (1.0, 0.02, 0.01, 0.05) 0.3 s ahead with |a0| = 4."""
    q = StatePredictor().predict(moving(2.0, 4.0), 0.3).quality
    assert q.confidence == pytest.approx(0.670320, abs=1e-6)
    assert q.translation_std_m == pytest.approx(0.035, abs=1e-9)
    assert q.velocity_std_mps == pytest.approx(0.35, abs=1e-9)
    assert q.time_since_absolute_fix_s == pytest.approx(0.3)


def test_launch_state_advances_the_robot_by_the_release_delay():
    launch = LaunchStatePredictor(0.12).predict(moving(3.0, 0.0))
    assert launch.pose.x_m == pytest.approx(0.36, abs=1e-9)
    assert launch.speed_mps == pytest.approx(3.0)
    assert launch.timestamp_s == pytest.approx(0.12)
    assert launch.release_delay_s == 0.12


def test_a_variable_delay_adds_to_the_configured_one():
    launch = LaunchStatePredictor(0.10).predict(moving(2.0, 0.0), 0.15)
    assert launch.release_delay_s == pytest.approx(0.25)
    assert launch.pose.x_m == pytest.approx(0.50, abs=1e-9)
    # A negative extra delay counts as none.
    assert LaunchStatePredictor(0.10).predict(moving(2.0, 0.0), -1.0).release_delay_s == 0.10


def test_the_release_delay_is_reported_unclamped_while_the_motion_stops_at_half_a_second():
    launch = LaunchStatePredictor(0.4).predict(moving(2.0, 0.0), 0.4)
    assert launch.release_delay_s == pytest.approx(0.8)
    assert launch.timestamp_s == pytest.approx(0.5)
    assert launch.pose.x_m == pytest.approx(1.0)


def test_miss_radius_grows_with_flight_time_and_gates_the_shot():
    q = LocalizationQuality(0.9, 0.05, 0.01, 0.20, 0.0, "nominal")
    launch = LaunchState(ORIGIN, ChassisSpeeds(0, 0, 0), 0.0, 0.0, q)
    assert launch.miss_radius_m(0.0) == pytest.approx(0.05)
    assert launch.miss_radius_m(1.0) == pytest.approx(0.25)
    assert launch.miss_radius_m(-1.0) == pytest.approx(0.05)
    assert launch.fits_target(1.0, 0.30)
    assert not launch.fits_target(1.0, 0.20)


def test_an_uncertain_robot_produces_a_wider_miss_radius():
    sure = LaunchStatePredictor(0.1).predict(moving(2.0, 0.0))
    vague_quality = LocalizationQuality(0.10, 0.9, 0.3, 1.4, 5.0, "vision stale 5.0 s")
    vague = LaunchStatePredictor(0.1).predict(moving(2.0, 0.0, quality=vague_quality))
    assert vague.miss_radius_m(1.0) > sure.miss_radius_m(1.0)
    assert vague.quality.level is ConfidenceLevel.LOST
    levels = [ConfidenceLevel.from_confidence(c) for c in (0.75, 0.749, 0.45, 0.449, 0.15, 0.149, math.nan)]
    assert [lv.value for lv in levels] == ["HIGH", "MODERATE", "MODERATE", "LOW", "LOW", "LOST", "LOST"]


def test_bad_configuration_is_rejected():
    with pytest.raises(ConfigurationError):
        StatePredictor(acceleration_time_constant_s=0.0)
    with pytest.raises(ConfigurationError):
        StatePredictor(max_horizon_s=0.0)
    with pytest.raises(ConfigurationError):
        StatePredictor(confidence_time_constant_s=-1.0)
    with pytest.raises(ValueError):
        LaunchStatePredictor(-0.1)


def test_rotation_helpers_on_the_state_behave_at_a_standstill():
    assert moving(0.0, 0.0).heading_of_travel_rad == 0.0
    state = moving(2.0, 0.0)
    assert math.degrees(state.heading_of_travel_rad) == 0.0
    assert state.speed_mps == 2.0


def test_pose_covariance_is_diagonal_from_the_translation_and_rotation_stds():
    cov = pose_covariance(LocalizationQuality(0.9, 0.3, 0.1, 0.5, 0.0, ""))
    assert cov.shape == (3, 3)
    assert cov[0, 0] == pytest.approx(0.09) and cov[1, 1] == pytest.approx(0.09)
    assert cov[2, 2] == pytest.approx(0.01)
    assert cov[0, 1] == 0.0 and cov[1, 0] == 0.0 and cov[0, 2] == 0.0 and cov[2, 1] == 0.0


def _turning(t: float) -> PhysicalRobotState:
    return PhysicalRobotState(t, Pose2(1.0 + t, -2.0, 3.0 + t), ChassisSpeeds(2.0 - t, 0.5, 1.5),
                              Vector2(0.7, -1.1 * t), 0.3, GOOD)


@pytest.mark.parametrize("delay, extra", [(0.12, 0.0), (0.12, 0.05), (0.0, 0.0), (0.4, 0.4), (0.1, math.inf)])
def test_the_launch_state_is_the_predicted_state_at_release(delay, extra):
    """The launch path builds no predicted state; it must still equal predict() at the release."""
    launch = LaunchStatePredictor(delay)
    reference = StatePredictor.constant_acceleration(0.5)
    for t in (0.0, 0.02, 0.04):
        start = _turning(t)
        got = launch.predict(start, extra)
        at_release = reference.predict(start, delay + (extra if extra > 0.0 else 0.0))
        assert got == LaunchState(at_release.pose, at_release.field_velocity, at_release.timestamp_s,
                                  got.release_delay_s, at_release.quality)


def test_the_kept_horizon_factors_follow_the_horizon_and_the_time_constants():
    """Alternating horizons, or a time constant changed between calls, give what a fresh predictor gives."""
    kept = StatePredictor()
    start = _turning(0.5)
    for h in (0.12, 0.12, 0.3, 0.12, math.nan, 0.3):
        got, fresh = kept.predict(start, h), StatePredictor().predict(start, h)
        assert repr(got) == repr(fresh)
    kept.acceleration_time_constant_s = 0.8
    assert kept.predict(start, 0.3) == StatePredictor(acceleration_time_constant_s=0.8).predict(start, 0.3)
    kept.confidence_time_constant_s = 0.2
    expected = StatePredictor(acceleration_time_constant_s=0.8, confidence_time_constant_s=0.2)
    assert kept.predict(start, 0.3) == expected.predict(start, 0.3)
