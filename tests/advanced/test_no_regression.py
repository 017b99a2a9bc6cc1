"""Issue 9's "no regression elsewhere": ADVANCED against BALANCED, graded against the truth.

The clock going back and scenario 8's correct-radius drive are steady driving on gripping wheels
that are right (up to the realistic 3 % radius error both profiles publish): there ADVANCED must
follow them as closely as BALANCED. Before, it carried the accelerometer's noise twice (the lag
predicted from the raw reading, and a wheel noise set for the worst encoders) and a small slip
distrust de-weighted the wheels linearly.
"""

from __future__ import annotations

import math
import statistics

import numpy as np
from physics_core.core.advanced import AdvancedStateEstimator, FilterTuning
from physics_core.core.types import ChassisSpeeds, Pose2, Vector2
from physics_core.models.robot import RobotModel
from physics_core.simulation.validator import PhysicsValidator

from advanced.drives import clean_drive_errors

MODULES = ((0.35, 0.35), (0.35, -0.35), (-0.35, 0.35), (-0.35, -0.35))
ROBOT = RobotModel(55.0, 0.7, 0.7, 0.0508, 0.22, 1.0)


def _validator(profile: str, seed: int) -> PhysicsValidator:
    return PhysicsValidator(ROBOT, MODULES, seed=seed, profile=profile)


def test_after_the_clock_goes_back_the_velocity_is_as_near_the_truth_as_balanced():
    for seed in range(5):
        # Before: 0.081-0.101 m/s against BALANCED's 0.076 (the 3 % radius error at 2.5 m/s).
        figures = [
            _validator(profile, seed).clock_going_back_is_survived().metrics["worst velocity error (m/s)"]
            for profile in ("BALANCED", "ADVANCED")
        ]
        assert figures[1] < figures[0] + 0.006, (seed, figures)


def _clean_drive(profile: str, seed: int) -> list[float]:
    return clean_drive_errors(_validator(profile, seed))


def test_correct_radius_drive_is_no_worse_than_balanced_by_either_grade():
    for seed in range(3):
        advanced = _clean_drive("ADVANCED", seed)
        balanced = _clean_drive("BALANCED", seed)
        # The validator's figure, |mean signed error|: before 0.007-0.015 against 0.0022.
        assert abs(statistics.fmean(advanced)) <= abs(statistics.fmean(balanced)), seed
        rms = [math.sqrt(statistics.fmean(e * e for e in errors)) for errors in (advanced, balanced)]
        assert rms[0] < 0.5 * rms[1], (seed, rms)


def _steady(est: AdvancedStateEstimator, loops: int, ax: float, slip: float, wheel_x: float = 2.0) -> None:
    for i in range(loops):
        est.update(0.02 * (i + 1), Pose2(0.0, 0.0, 0.0), ChassisSpeeds(wheel_x, 0.0, 0.0),
                   Vector2(ax, 0.0), 0.0, slip)


def test_a_small_slip_distrust_barely_changes_the_wheels_weight():
    # Linear in the distrust, 0.1 added 0.3 m/s to a 0.03 m/s wheel noise (100x the variance).
    calm = AdvancedStateEstimator()
    doubtful = AdvancedStateEstimator()
    _steady(calm, 50, 0.0, 0.0)
    _steady(doubtful, 50, 0.0, 0.1)
    for est in (calm, doubtful):
        # One wheel reading 0.05 m/s away from the filter: how far does it pull?
        est.update(1.02, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(2.05, 0.0, 0.0), Vector2(0.0, 0.0), 0.0,
                   0.1 if est is doubtful else 0.0)
    pulled = [est.state.field_velocity.vx_mps - 2.0 for est in (calm, doubtful)]
    assert pulled[1] > 0.9 * pulled[0] > 0.0, pulled


def test_no_lag_is_predicted_from_an_acceleration_inside_the_noise_floor():
    floor = FilterTuning().lag_accel_floor_mps2
    # Warm-up off: this compares the filter's own outputs (the twin would hide them).
    with_lag = AdvancedStateEstimator(FilterTuning(warmup_readings=0))
    without = AdvancedStateEstimator(FilterTuning(wheel_lag_s=0.0, warmup_readings=0))
    for est in (with_lag, without):
        _steady(est, 20, 0.9 * floor, 0.0)
    assert with_lag.state.field_velocity.vx_mps == without.state.field_velocity.vx_mps
    # ... and beyond it the lag is predicted from the part beyond the floor of the acceleration
    # smoothed over a few loops: a one-loop noise spike past the floor predicted a lag from noise
    # and moved the output 0.012 m/s off quiet wheels (validator, clock going back, seed 48).
    lags = []
    wheel_update = with_lag._wheel_update

    def spy(*args, **kwargs):
        lags.append(kwargs.get("lag_x", args[5] if len(args) > 5 else 0.0))
        return wheel_update(*args, **kwargs)

    with_lag._wheel_update = spy
    with_lag.update(0.42, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(2.0, 0.0, 0.0), Vector2(floor + 3.0, 0.0), 0.0, 0.0)
    spike = lags[-1]
    for i in range(20):  # held, it is predicted in full (less what the filter takes for bias)
        with_lag.update(0.44 + 0.02 * i, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(2.0, 0.0, 0.0),
                        Vector2(floor + 3.0, 0.0), 0.0, 0.0)
    held = lags[-1]
    assert held > 0.75 * FilterTuning().wheel_lag_s * 3.0
    # One loop of it: the part LAG_ACCEL_SMOOTHING of the way there, under half the held lag.
    assert 0.0 < spike < 0.5 * held


def test_quiet_wheels_earn_weight_and_a_restart_takes_it_back():
    est = AdvancedStateEstimator()
    _steady(est, 1, 0.0, 0.0)
    fresh = est._wheel_var
    assert fresh == FilterTuning().wheel_noise_mps ** 2
    _steady(est, 100, 0.0, 0.0)
    # Innovations the filter's own uncertainty explains: the wheel noise falls to its floor.
    assert est._wheel_var < 0.25 * fresh
    est.reset()
    _steady(est, 1, 0.0, 0.0)
    assert est._wheel_var == fresh


def test_the_wheel_noise_is_matched_to_the_innovations_not_scaled_by_their_nis():
    # Quiet wheels under a noisy IMU: the innovations are the IMU's share, so their mean NIS sat
    # near 0.15 whatever the wheel noise, it stopped at 27 % of the full 0.03 m/s, and the filter
    # wandered 0.02 m/s off exact wheels (the clock-going-back figure's +0.003 m/s).
    for wheel_sigma_mps, low, high in ((0.0, 0.0, 0.002), (0.02, 0.005, 0.03)):
        rng = np.random.default_rng(3)
        est = AdvancedStateEstimator()
        worst = 0.0
        for i in range(150):
            wheels = 2.0 + wheel_sigma_mps * rng.normal()
            accel = Vector2(0.4 * rng.normal(), 0.4 * rng.normal())
            state = est.update(0.02 * (i + 1), Pose2(0.0, 0.0, 0.0), ChassisSpeeds(wheels, 0.0, 0.0), accel, 0.0, 0.0)
            if i >= 50:
                worst = max(worst, math.hypot(state.field_velocity.vx_mps - 2.0, state.field_velocity.vy_mps))
        assert low < math.sqrt(est._wheel_var) <= high, (wheel_sigma_mps, math.sqrt(est._wheel_var))
        if wheel_sigma_mps == 0.0:
            assert worst < 0.002, worst
