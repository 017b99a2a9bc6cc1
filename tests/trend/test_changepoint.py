"""The change-point test: silent on noise (honest or larger than its error bars), finds a step where
it is and a drift's size, and never judges on one pair."""

from __future__ import annotations

import numpy as np
import pytest

from physics_core.trend.changepoint import MINIMUM_RECORDINGS, find_change


def test_constant_sequences_are_silent_at_the_false_alarm_rate():
    flagged = 0
    for seed in range(300):
        rng = np.random.default_rng(seed)
        sigmas = rng.uniform(0.5, 2.0, 40)
        values = 10.0 + sigmas * rng.standard_normal(40)
        flagged += find_change(values, sigmas, alpha=0.01) is not None
    assert flagged <= 9  # 3 expected at alpha = 0.01; the Bonferroni bound is conservative


def test_scatter_larger_than_the_error_bars_is_not_a_change():
    flagged = 0
    for seed in range(100):
        rng = np.random.default_rng(1000 + seed)
        values = 1.0 + 0.3 * rng.standard_normal(30)  # the sigmas claim 0.1
        flagged += find_change(values, np.full(30, 0.1)) is not None
    assert flagged <= 2


@pytest.mark.parametrize("seed", range(5))
def test_a_step_is_found_where_it_begins_with_its_size(seed):
    rng = np.random.default_rng(seed)
    n, at = 40, 11 + 4 * seed
    sigmas = rng.uniform(0.02, 0.04, n)
    values = np.where(np.arange(n) >= at, 0.36, 0.15) + sigmas * rng.standard_normal(n)
    change = find_change(values, sigmas)
    assert change is not None and change.kind == "step"
    assert abs(change.index - at) <= 1
    assert change.size == pytest.approx(0.21, abs=3 * change.size_sigma)
    assert change.confidence > 0.999


def test_a_drift_is_a_drift_with_its_size_from_first_to_last():
    rng = np.random.default_rng(7)
    n = 44
    sigmas = np.full(n, 0.0002)
    values = 0.010 * (1.0 - 0.05 * np.arange(n) / (n - 1)) ** 2 + sigmas * rng.standard_normal(n)
    change = find_change(values, sigmas)
    assert change is not None and change.kind == "drift"
    assert change.size == pytest.approx(0.010 * (0.95**2 - 1.0), rel=0.25)


def test_a_short_sequence_is_judged_on_its_sigmas_alone_and_only_for_a_step():
    assert find_change([0.15], [0.01]) is None
    assert find_change([0.15, 0.16], [0.01, 0.01]) is None  # 0.7 sigma apart
    pair = find_change([0.15, 0.36], [0.01, 0.01])
    assert pair is not None and pair.kind == "step" and pair.index == 1 and pair.scale == 1.0
    ramp = [0.10, 0.12, 0.14, 0.16]  # a drift, but too short to tell one from a step: judged as a step
    change = find_change(ramp, [0.002] * len(ramp))
    assert change is not None and change.kind == "step"
    assert len(ramp) < MINIMUM_RECORDINGS


def test_a_non_finite_figure_is_the_callers_error():
    with pytest.raises(ValueError, match="finite"):
        find_change([1.0, float("nan"), 1.0, 1.0, 1.0], [0.1] * 5)
    with pytest.raises(ValueError, match="finite"):
        find_change([1.0] * 5, [0.1, 0.0, 0.1, 0.1, 0.1])


def test_test_routines_reading_differently_from_matches_are_not_a_change():
    rng = np.random.default_rng(11)
    n = 44
    groups = np.zeros(n, dtype=int)
    groups[[8, 21, 40, 42, 43]] = 1  # pit tests: three of the last four
    sigmas = np.full(n, 0.002)
    values = np.where(groups == 1, 0.12, 0.10) + sigmas * rng.standard_normal(n)
    assert find_change(values, sigmas) is not None  # the control: kinds ignored, it looks like a change
    assert find_change(values, sigmas, groups=groups) is None
    stepped = values + np.where(np.arange(n) >= 20, 0.01, 0.0)
    change = find_change(stepped, sigmas, groups=groups)
    assert change is not None and change.kind == "step" and abs(change.index - 20) <= 1
    assert change.before == pytest.approx(0.10, abs=0.002) and change.size == pytest.approx(0.01, abs=0.003)
