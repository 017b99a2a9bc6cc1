"""DisturbanceAndCollisionTest, ported: 60 kg, mu 1 (limit = g); "unfiltered" is smoothing 1.0."""

from __future__ import annotations

import math

import pytest

from physics_core.core.disturbance import CollisionDetector, DisturbanceEstimator
from physics_core.errors import ConfigurationError
from physics_core.models.robot import DrivetrainModel, RobotModel

G = 9.80665


@pytest.fixture
def drivetrain() -> DrivetrainModel:
    return DrivetrainModel(RobotModel(mass_kg=60.0, friction_coefficient=1.0))


def unfiltered(drivetrain):
    return DisturbanceEstimator(drivetrain, smoothing=1.0)


def test_a_robot_doing_what_its_wheels_say_has_no_disturbance(drivetrain):
    d = unfiltered(drivetrain)
    d.update((3.0, 0.0), (3.0, 0.0))
    assert d.magnitude_mps2 == 0.0
    assert d.normalized_magnitude == 0.0
    assert d.external_force_n == 0.0
    assert d.direction_rad == 0.0


def test_spinning_wheels_show_up_as_a_residual_against_the_direction_of_travel(drivetrain):
    d = unfiltered(drivetrain)
    d.update((8.0, 0.0), (1.0, 0.0))
    assert d.magnitude_mps2 == pytest.approx(7.0)
    assert abs(math.degrees(d.direction_rad)) == pytest.approx(180.0)
    assert d.external_force_n == pytest.approx(420.0)
    # The defect-2 guard the reference lacked: this is slip evidence, not impact evidence.
    assert d.impact_evidence == pytest.approx(0.0, abs=1e-12)
    assert d.slip_evidence == pytest.approx(7.0 / G, abs=1e-9)
    assert d.slip_evidence == pytest.approx(0.7138, abs=1e-4)


def test_an_impact_shows_up_as_acceleration_the_wheels_never_commanded(drivetrain):
    d = unfiltered(drivetrain)
    d.update((0.0, 0.0), (0.0, -12.0))
    assert d.magnitude_mps2 == pytest.approx(12.0)
    assert d.normalized_magnitude > 1.0
    assert math.degrees(d.direction_rad) == pytest.approx(-90.0)
    assert d.impact_evidence == pytest.approx(12.0 / G, abs=1e-9)
    assert d.slip_evidence == 0.0


def test_null_accelerations_are_treated_as_zero_rather_than_throwing(drivetrain):
    d = unfiltered(drivetrain)
    d.update(None, (4.0, 0.0))
    assert d.magnitude_mps2 == pytest.approx(4.0)
    d = unfiltered(drivetrain)
    d.update((4.0, 0.0), None)
    assert d.magnitude_mps2 == pytest.approx(4.0)


def test_smoothing_stops_one_noisy_frame_from_dominating(drivetrain):
    d = DisturbanceEstimator(drivetrain, smoothing=0.4)
    d.update((0.0, 0.0), (0.0, 0.0))
    d.update((0.0, 0.0), (10.0, 0.0))
    assert d.magnitude_mps2 == pytest.approx(4.0, abs=1e-6)


def test_a_collision_needs_to_persist_before_it_fires(drivetrain):
    d = unfiltered(drivetrain)
    c = CollisionDetector(d)
    d.update((0.0, 0.0), (12.0, 0.0))
    assert c.update(0.00) is None
    assert c.is_impact_in_progress
    d.update((0.0, 0.0), (12.0, 0.0))
    event = c.update(0.02)
    assert event is not None
    assert event.magnitude_mps2 == pytest.approx(12.0)
    assert event.peak_force_n == pytest.approx(720.0)
    assert event.timestamp_s == 0.02


def test_a_single_noisy_frame_never_fires(drivetrain):
    d = unfiltered(drivetrain)
    c = CollisionDetector(d)
    d.update((0.0, 0.0), (12.0, 0.0))
    assert c.update(0.00) is None
    d.update((0.0, 0.0), (0.0, 0.0))
    assert c.update(0.02) is None
    assert not c.is_impact_in_progress
    d.update((0.0, 0.0), (12.0, 0.0))
    assert c.update(0.04) is None


def test_the_event_reports_the_peak_of_the_impact_not_the_first_frame_over_threshold(drivetrain):
    d = unfiltered(drivetrain)
    c = CollisionDetector(d, required_loops=3)
    events = []
    for i, magnitude in enumerate((8.0, 20.0, 9.0)):
        d.update((0.0, 0.0), (magnitude, 0.0))
        events.append(c.update(i * 0.02))
    assert events[0] is None and events[1] is None
    assert events[2].magnitude_mps2 == pytest.approx(20.0)


def test_one_collision_is_reported_once_not_every_loop_it_rings_for(drivetrain):
    d = unfiltered(drivetrain)
    c = CollisionDetector(d)
    events = []
    for i in range(20):
        d.update((0.0, 0.0), (12.0, 0.0))
        event = c.update(i * 0.02)
        if event is not None:
            events.append(event)
    assert len(events) == 1


def test_a_sustained_impact_fires_again_right_after_the_refractory_period(drivetrain):
    d = unfiltered(drivetrain)
    c = CollisionDetector(d)
    times = []
    for i in range(40):
        d.update((0.0, 0.0), (12.0, 0.0))
        event = c.update(round(i * 0.02, 10))
        if event is not None:
            times.append(event.timestamp_s)
    assert times == [0.02, 0.52]


def test_seconds_since_last_event_is_infinite_until_one_happens(drivetrain):
    d = unfiltered(drivetrain)
    c = CollisionDetector(d)
    assert c.seconds_since_last_event(1.0) == math.inf
    assert c.last_event is None
    for t in (0.0, 0.02):
        d.update((0.0, 0.0), (12.0, 0.0))
        c.update(t)
    assert c.seconds_since_last_event(1.0) == pytest.approx(0.98)


def test_hard_but_legal_braking_does_not_count_as_a_collision(drivetrain):
    d = unfiltered(drivetrain)
    c = CollisionDetector(d)
    for i in range(10):
        d.update((-9.0, 0.0), (-9.0, 0.0))
        assert c.update(i * 0.02) is None


def test_reset_clears_the_detector_and_the_residual(drivetrain):
    d = unfiltered(drivetrain)
    c = CollisionDetector(d)
    for t in (0.0, 0.02):
        d.update((0.0, 0.0), (12.0, 0.0))
        c.update(t)
    assert c.last_event is not None
    d.reset()
    c.reset()
    assert c.last_event is None
    assert not c.is_impact_in_progress
    assert d.magnitude_mps2 == 0.0
    d.update((0.0, 0.0), (0.0, 0.0))
    assert c.update(0.04) is None


def test_bad_configuration_is_rejected(drivetrain):
    with pytest.raises(ValueError):
        DisturbanceEstimator(None)  # type: ignore[arg-type]
    d = DisturbanceEstimator(drivetrain)
    with pytest.raises(ConfigurationError):
        CollisionDetector(None)  # type: ignore[arg-type]
    with pytest.raises(ConfigurationError):
        CollisionDetector(d, threshold=0.0)
    with pytest.raises(ConfigurationError):
        CollisionDetector(d, required_loops=0)
    with pytest.raises(ConfigurationError):
        CollisionDetector(d, refractory_s=-1.0)
