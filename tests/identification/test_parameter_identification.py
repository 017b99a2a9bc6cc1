"""ParameterIdentificationTest (reference catalogue 5.14), ported with the reference's numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from physics_core.errors import ConfigurationError
from physics_core.identification.battery import BatteryResistanceIdentifier
from physics_core.identification.feedforward import FeedforwardIdentifier, GravityType
from physics_core.identification.rls import RecursiveLeastSquares


def test_it_recovers_known_coefficients_from_clean_data():
    rls = RecursiveLeastSquares.for_constant(3)
    truth = (2.5, -1.25, 0.75)
    for i in range(200):
        x = (math.sin(0.37 * i), math.cos(0.21 * i), math.sin(0.13 * i + 1.0))
        rls.add(x, sum(t * v for t, v in zip(truth, x)))
    for got, want in zip(rls.parameters(), truth):
        assert got == pytest.approx(want, abs=1e-3)
    assert rls.is_converged()


def test_it_still_recovers_them_through_noise():
    rls = RecursiveLeastSquares.for_constant(2)
    for i in range(2000):
        x = (math.sin(0.37 * i), 1.0)
        rls.add(x, 3.0 * x[0] + 0.5 + 0.02 * math.sin(2.7 * i))
    assert rls.parameter(0) == pytest.approx(3.0, abs=0.01)
    assert rls.parameter(1) == pytest.approx(0.5, abs=0.01)


def test_a_constant_regressor_leaves_the_fit_unconvinced():
    rls = RecursiveLeastSquares.for_constant(2)
    for _ in range(500):
        rls.add((1.0, 0.0), 1.0)
    assert not rls.is_converged()
    assert rls.mean_parameter_variance() == pytest.approx(500.0, rel=0.01)


def test_forgetting_lets_the_fit_follow_a_parameter_that_changes():
    rls = RecursiveLeastSquares(1, 0.98, 100.0, 0.5)
    for _ in range(500):
        rls.add((1.0,), 2.0)
    assert rls.parameter(0) == pytest.approx(2.0, abs=1e-3)
    for _ in range(500):
        rls.add((1.0,), 5.0)
    assert rls.parameter(0) == pytest.approx(5.0, abs=1e-3)


def test_a_never_forgetting_fit_resists_a_late_change():
    rls = RecursiveLeastSquares.for_constant(1)
    for _ in range(500):
        rls.add((1.0,), 2.0)
    for _ in range(50):
        rls.add((1.0,), 5.0)
    assert rls.parameter(0) < 2.5


def test_seeding_sets_the_starting_point_without_pinning_it():
    rls = RecursiveLeastSquares.for_constant(1)
    rls.seed((9.0,))
    assert rls.parameter(0) == 9.0
    for _ in range(300):
        rls.add((1.0,), 1.0)
    assert rls.parameter(0) == pytest.approx(1.0, abs=1e-3)


def test_rls_equals_the_batch_regularised_fit_and_with_a_wide_prior_plain_least_squares():
    rng = np.random.default_rng(7)
    x = rng.normal(size=(400, 3))
    y = x @ np.array([1.5, -0.3, 0.8]) + rng.normal(scale=0.1, size=400)
    for p0 in (1.0, 1e6):
        rls = RecursiveLeastSquares(3, 1.0, p0, 0.01)
        for row, target in zip(x.tolist(), y.tolist()):
            rls.add(row, target)
        batch = np.linalg.solve(x.T @ x + np.eye(3) / p0, x.T @ y)
        assert np.max(np.abs(np.array(rls.parameters()) - batch)) < 1e-9
    ols, *_ = np.linalg.lstsq(x, y, rcond=None)
    assert np.max(np.abs(np.array(rls.parameters()) - ols)) < 1e-6


def test_a_nan_measurement_does_not_poison_the_fit():
    rls = RecursiveLeastSquares.for_constant(1)
    for _ in range(100):
        rls.add((1.0,), 2.0)
    before = rls.parameters()
    rls.add((1.0,), math.nan)
    rls.add((math.inf,), 1.0)
    assert rls.parameters() == before and rls.sample_count == 100


def test_feedforward_gains_are_recovered_from_simulated_motion():
    ff = FeedforwardIdentifier.simple("Flywheel", velocity_deadband=0.1)
    for i in range(400):
        v, a = 3.0 * math.sin(0.05 * i), 8.0 * math.cos(0.05 * i)
        ff.add_sample(0.18 * math.copysign(1.0, v) + 2.35 * v + 0.07 * a, v, a)
    assert ff.kS() == pytest.approx(0.18, abs=1e-3)
    assert ff.kV() == pytest.approx(2.35, abs=1e-3)
    assert ff.kA() == pytest.approx(0.07, abs=1e-3)
    assert ff.kG() == 0.0


def test_an_elevators_gravity_term_is_recovered_too():
    ff = FeedforwardIdentifier.elevator("Elevator")
    for i in range(500):
        v, a = 1.5 * math.sin(0.07 * i), 4.0 * math.cos(0.11 * i)
        sign = math.copysign(1.0, v) if v != 0 else 0.0
        ff.add_sample(0.12 * sign + 3.1 * v + 0.05 * a + 0.42, v, a)
    assert (ff.kS(), ff.kV(), ff.kA(), ff.kG()) == pytest.approx((0.12, 3.1, 0.05, 0.42), abs=1e-3)


def test_an_arms_cosine_gravity_term_is_recovered():
    ff = FeedforwardIdentifier.arm("Arm")
    for i in range(500):
        angle, v, a = 1.2 * math.sin(0.09 * i), 2.0 * math.cos(0.05 * i), 3.0 * math.sin(0.13 * i)
        sign = math.copysign(1.0, v) if v != 0 else 0.0
        ff.add_sample(0.10 * sign + 1.8 * v + 0.03 * a + 0.65 * math.cos(angle), v, a, angle_rad=angle)
    assert ff.kG() == pytest.approx(0.65, abs=1e-3)
    assert ff.kV() == pytest.approx(1.8, abs=1e-3)
    assert ff.gravity is GravityType.ARM


def test_samples_too_slow_to_sign_are_rejected():
    ff = FeedforwardIdentifier.simple("Roller", velocity_deadband=0.5)
    assert not ff.add_sample(1.0, 0.1, 0.0)
    assert not ff.add_sample(1.0, -0.4, 0.0)
    assert ff.add_sample(1.0, 0.6, 0.0)
    assert ff.rejected_sample_count == 2 and ff.sample_count == 1


def test_no_recommendation_is_offered_until_the_fit_has_settled():
    ff = FeedforwardIdentifier.simple("Flywheel")
    assert ff.recommendation() is None
    for _ in range(500):
        ff.add_sample(2.0, 1.0, 0.0)
    assert ff.recommendation() is None
    assert "not pinned down" in ff.describe()


def _sweep(ff: FeedforwardIdentifier, samples: int) -> None:
    for i in range(samples):
        v, a = 3.0 * math.sin(0.05 * i), 8.0 * math.cos(0.05 * i)
        if abs(v) < 0.05:
            continue
        ff.add_sample(0.2 * math.copysign(1.0, v) + 2.0 * v + 0.1 * a, v, a)


def test_a_converged_recommendation_describes_itself_and_the_change():
    ff = FeedforwardIdentifier.simple("Flywheel")
    _sweep(ff, 400)
    rec = ff.recommendation()
    assert rec is not None
    assert "Flywheel" in rec.describe() and "kG" not in rec.describe()
    assert rec.relative_change_from(0.2 / 1.1, 2.0 / 1.1, 0.1 / 1.1) == pytest.approx(0.1, abs=0.02)


def test_the_recommendation_text_matches_the_reference_emulation():
    # Spec 2.2: the flywheel sweep with a 0.1 deadband over 400 steps converges after 122 accepted
    # samples and describes itself after 391 with these exact figures.
    ff = FeedforwardIdentifier.simple("Flywheel", velocity_deadband=0.1)
    first_converged = None
    for i in range(400):
        v, a = 3.0 * math.sin(0.05 * i), 8.0 * math.cos(0.05 * i)
        ff.add_sample(0.2 * math.copysign(1.0, v) + 2.0 * v + 0.1 * a, v, a)
        if first_converged is None and ff.is_converged():
            first_converged = ff.sample_count
    assert first_converged == 122
    assert ff.recommendation().describe() == (
        "Flywheel measured gains after 391 samples: kS=0.2001 (+/-0.1209), "
        "kV=1.9999 (+/-0.0569), kA=0.1000 (+/-0.0090)"
    )


def test_battery_resistance_is_recovered_from_varying_load():
    battery = BatteryResistanceIdentifier()
    for i in range(600):
        current = 30.0 + 25.0 * math.sin(0.08 * i)
        battery.add_sample(12.8 - 0.0185 * current, current)
    assert battery.resistance_ohm() == pytest.approx(0.0185, abs=1e-4)
    assert battery.open_circuit_v() == pytest.approx(12.8, abs=1e-3)
    assert battery.is_converged()
    rec = battery.recommendation()
    assert rec.is_worse_than(0.010) and not rec.is_worse_than(0.030)
    assert rec.describe().startswith("battery measured after 600 samples over 50 A of load variation: R=0.0185 ohm")


def test_a_steady_load_cannot_identify_resistance_no_matter_how_long_it_runs():
    battery = BatteryResistanceIdentifier()
    for _ in range(2000):
        battery.add_sample(12.3, 25.0)
    assert not battery.is_converged()
    assert battery.recommendation() is None
    assert battery.current_spread_a() == 0.0


def test_the_predicted_voltage_matches_the_fitted_line():
    battery = BatteryResistanceIdentifier()
    for i in range(400):
        current = 20.0 + 20.0 * math.sin(0.1 * i)
        battery.add_sample(12.5 - 0.02 * current, current)
    assert battery.predicted_voltage_at(60.0) == pytest.approx(11.3, abs=1e-3)


def test_resetting_clears_everything():
    battery = BatteryResistanceIdentifier()
    for i in range(600):
        current = 30.0 + 25.0 * math.sin(0.08 * i)
        battery.add_sample(12.8 - 0.0185 * current, current)
    battery.reset()
    assert battery.sample_count == 0 and battery.current_spread_a() == 0.0 and not battery.is_converged()
    assert battery.open_circuit_v() == 12.6
    ff = FeedforwardIdentifier.simple("Flywheel", seed=(0.1, 2.0, 0.05))
    _sweep(ff, 200)
    ff.reset()
    assert ff.sample_count == 0 and ff.rejected_sample_count == 0 and ff.kV() == 0.0


def test_non_finite_battery_readings_are_ignored():
    battery = BatteryResistanceIdentifier()
    battery.add_sample(math.nan, 10.0)
    battery.add_sample(12.0, math.inf)
    assert battery.sample_count == 0 and battery.current_spread_a() == 0.0


def test_bad_configuration_is_rejected():
    with pytest.raises(ValueError):
        RecursiveLeastSquares(0)
    with pytest.raises(ValueError):
        RecursiveLeastSquares(2, 1.5)
    with pytest.raises(ValueError):
        RecursiveLeastSquares(2, 1.0, 0.0)
    rls = RecursiveLeastSquares(2)
    with pytest.raises(ValueError, match="expected 2 values, got 3"):
        rls.add((1.0, 2.0, 3.0), 1.0)
    with pytest.raises(ValueError):
        rls.seed((1.0,))
    with pytest.raises(ValueError, match="angle_rad"):
        FeedforwardIdentifier.arm("Arm").add_sample(1.0, 1.0, 0.0)
    with pytest.raises(ConfigurationError, match="takes 4 gains"):
        FeedforwardIdentifier.elevator("Elevator", seed=(0.1, 2.0, 0.05))
    with pytest.raises(ConfigurationError, match="velocity_deadband"):
        FeedforwardIdentifier.simple("Roller", velocity_deadband=-0.1)
    with pytest.raises(ConfigurationError, match="name"):
        FeedforwardIdentifier.simple("  ")
    with pytest.raises(ValueError):
        FeedforwardIdentifier.simple("Roller", forgetting_factor=1.5)


def _feed_rows(ff: FeedforwardIdentifier, rows: np.ndarray) -> list[bool]:
    """Feed [t, V, x, v] rows with a central-difference acceleration; returns 'recommended' per row."""
    recommended = []
    for k in range(1, rows.shape[0] - 1):
        a = (rows[k + 1, 3] - rows[k - 1, 3]) / (rows[k + 1, 0] - rows[k - 1, 0])
        ff.add_sample(rows[k, 1], rows[k, 3], a)
        recommended.append(ff.recommendation() is not None)
    return recommended


def test_with_noise_the_recommendation_waits_for_varied_data_and_then_recovers_the_gains():
    from physics_core.identification.offline import fit_feedforward

    from ._synth import sysid_tests

    tests = sysid_tests(0.3, 1.2, 0.08, noise=0.02, seed=11)
    ff = FeedforwardIdentifier.simple("Roller")
    first = _feed_rows(ff, tests["slow-forward"])
    # Not from the first samples of the ramp: only once the speed has varied enough.
    assert not any(first[:200]) and any(first)
    for name in ("fast-forward", "slow-backward", "fast-backward"):
        _feed_rows(ff, tests[name])
    rec = ff.recommendation()
    assert rec is not None
    assert rec.kV == pytest.approx(1.2, rel=0.02)
    assert rec.kS == pytest.approx(0.3, abs=0.05)
    # The online model has the acceleration as a regressor, so acceleration noise pulls kA low
    # (errors in variables); SysId's form, with acceleration as the dependent variable, does not.
    # That is why `identify` uses SysId's form, and the docs say so.
    assert rec.kA < 0.8 * 0.08

    from physics_core.adapters.recordings.mechanism_log import MechanismRecording

    order = ("slow-forward", "fast-forward", "slow-backward", "fast-backward")
    rows = np.vstack([tests[k] for k in order])
    bounds = np.cumsum([0] + [tests[k].shape[0] for k in order])
    rec_off = MechanismRecording(
        "Roller", rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3], None, None, "rad",
        tuple((k, int(bounds[i]), int(bounds[i + 1])) for i, k in enumerate(order)),
    )
    offline = fit_feedforward([rec_off])
    assert offline.gains["kA"] == pytest.approx(0.08, rel=0.1)


def test_with_noise_a_constant_speed_record_never_gets_one():
    rng = np.random.default_rng(4)
    ff = FeedforwardIdentifier.simple("Roller")
    for _ in range(20000):
        v = 5.0 + 0.02 * rng.standard_normal()
        ff.add_sample(0.3 + 1.2 * 5.0 + 0.05 * rng.standard_normal(), v, 0.4 * rng.standard_normal())
    assert ff.recommendation() is None


def test_an_arm_sample_with_an_infinite_angle_is_skipped_not_raised():
    # Found by the fuzz test: math.cos(inf) raised ValueError out of add_sample.
    ff = FeedforwardIdentifier.arm("Arm")
    assert ff.add_sample(1.0, 1.0, 0.0, math.inf)
    assert ff.sample_count == 0
