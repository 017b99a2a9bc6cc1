"""SlipEstimatorTest, ported: square 0.7 m swerve (modules at +-0.35), smoothing 1.0 unless stated."""

from __future__ import annotations

import math

import pytest

from physics_core.core.slip import SlipEstimator
from physics_core.core.types import ChassisSpeeds, ModuleState
from physics_core.errors import ConfigurationError

from corekit import SQUARE_035, rolling


def unfiltered() -> SlipEstimator:
    return SlipEstimator(SQUARE_035, smoothing=1.0)


def with_module(states, index, speed, angle=0.0):
    states = list(states)
    states[index] = ModuleState(speed, angle)
    return tuple(states)


def test_a_cleanly_rolling_robot_scores_zero():
    slip = unfiltered()
    assert slip.update(rolling(3.0), ChassisSpeeds(3.0, 0.0, 0.0)) == 0.0
    assert slip.peak_slip == 0.0
    assert slip.worst_module == -1


def test_one_spinning_wheel_shows_up_as_peak_but_barely_moves_the_mean():
    slip = unfiltered()
    mean = slip.update(with_module(rolling(3.0), 2, 5.0), ChassisSpeeds(3.0, 0.0, 0.0))
    assert slip.peak_slip == pytest.approx(1.0)
    assert slip.worst_module == 2
    assert mean == pytest.approx(0.25)


def test_all_four_wheels_spinning_saturates_the_mean_too():
    slip = unfiltered()
    assert slip.update(rolling(3.5), ChassisSpeeds(2.0, 0.0, 0.0)) == pytest.approx(1.0)


def test_slip_scales_linearly_up_to_the_threshold():
    slip = unfiltered()
    slip.update(with_module(rolling(3.0), 0, 3.25), ChassisSpeeds(3.0, 0.0, 0.0))
    assert slip.module_scores[0] == pytest.approx(0.5)


def test_detection_is_suppressed_below_the_minimum_speed():
    slip = unfiltered()
    mean = slip.update(with_module(rolling(0.1), 1, 5.0), ChassisSpeeds(0.1, 0.0, 0.0))
    assert mean == 0.0
    assert slip.peak_slip == 0.0


def test_spinning_in_place_is_never_scored():
    slip = unfiltered()
    # Pure rotation: no translation, so below the floor however wrong the wheels are.
    assert slip.update(rolling(9.0), ChassisSpeeds(0.0, 0.0, 3.0)) == 0.0


def test_a_module_still_rotating_toward_its_setpoint_is_not_mistaken_for_slip():
    slip = unfiltered()
    off = math.radians(60.0)
    states = with_module(rolling(3.0), 0, 3.0 / math.cos(off), off)
    slip.update(states, ChassisSpeeds(3.0, 0.0, 0.0))
    assert slip.module_scores[0] == pytest.approx(0.0, abs=1e-6)


def test_a_reversed_module_reading_a_negative_speed_is_not_slip():
    slip = unfiltered()
    states = with_module(rolling(3.0), 3, -3.0, math.pi)
    slip.update(states, ChassisSpeeds(3.0, 0.0, 0.0))
    assert slip.module_scores[3] == pytest.approx(0.0, abs=1e-9)


def test_smoothing_makes_a_single_noisy_frame_less_than_conclusive():
    slip = SlipEstimator(SQUARE_035, smoothing=0.3)
    for _ in range(5):
        slip.update(rolling(3.0), ChassisSpeeds(3.0, 0.0, 0.0))
    slip.update(with_module(rolling(3.0), 1, 5.0), ChassisSpeeds(3.0, 0.0, 0.0))
    assert slip.module_scores[1] == pytest.approx(0.3)
    assert slip.peak_slip < 0.5


def test_scores_decay_below_the_speed_floor_rather_than_dropping_to_zero():
    slip = SlipEstimator(SQUARE_035, smoothing=0.3)
    slip.update(with_module(rolling(3.0), 1, 5.0), ChassisSpeeds(3.0, 0.0, 0.0))
    slip.update(rolling(0.0), ChassisSpeeds(0.0, 0.0, 0.0))
    assert slip.module_scores[1] == pytest.approx(0.7)
    assert slip.worst_module == 1


def test_reset_clears_scores():
    slip = unfiltered()
    slip.update(with_module(rolling(3.0), 2, 5.0), ChassisSpeeds(3.0, 0.0, 0.0))
    slip.reset()
    assert slip.peak_slip == 0.0
    assert slip.worst_module == -1


@pytest.mark.parametrize(
    "args, kwargs",
    [((None,), {}), ((SQUARE_035,), {"slip_threshold_mps": 0.0}),
     ((SQUARE_035,), {"minimum_speed_mps": -1.0})],
)
def test_bad_configuration_is_rejected(args, kwargs):
    with pytest.raises(ConfigurationError):
        SlipEstimator(*args, **kwargs)


def test_mismatched_module_counts_are_rejected():
    slip = unfiltered()
    with pytest.raises(ValueError, match="expected 4 module states, got 2 states"):
        slip.update(rolling(3.0, count=2), ChassisSpeeds(3.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="got None"):
        slip.update(None, ChassisSpeeds(3.0, 0.0, 0.0))
