"""The written-out paths of RecursiveLeastSquares give the general path's floats exactly."""

from __future__ import annotations

import math
import random

import pytest

from physics_core.identification.rls import RecursiveLeastSquares


@pytest.mark.parametrize("forgetting_factor", [1.0, 0.9995])
def test_the_two_parameter_path_is_the_general_one_bit_for_bit(forgetting_factor):
    # A third regressor that is always 0 leaves the first two parameters' theta and P on exactly
    # the general path's arithmetic (its P entries stay 0 and add +0.0), so the two must agree
    # to the last bit, through skipped samples too.
    rng = random.Random(7)
    pair = RecursiveLeastSquares(2, forgetting_factor, 100.0, 0.05)
    general = RecursiveLeastSquares(3, forgetting_factor, 100.0, 0.05)
    pair.seed((12.6, 0.02))
    general.seed((12.6, 0.02, 0.0))
    for i in range(3000):
        amps = rng.uniform(0.0, 120.0)
        volts = 12.5 - 0.021 * amps + rng.gauss(0.0, 0.02)
        if i % 500 == 17:
            volts = math.nan  # skipped by both
        residual_pair = pair.add((1.0, -amps), volts)
        residual_general = general.add((1.0, -amps, 0.0), volts)
        assert residual_pair == residual_general
    assert pair.sample_count == general.sample_count == 3000 - 6
    assert list(pair.parameters()) == list(general.parameters()[:2])
    assert [list(row) for row in pair.covariance()] == [list(row[:2]) for row in general.covariance()[:2]]


def test_the_quadratic_form_skipping_zeros_is_the_full_double_sum():
    rng = random.Random(3)
    rls = RecursiveLeastSquares(4, 1.0, 1e6, math.inf)
    for _ in range(400):
        x = [rng.gauss(0.0, 2.0), rng.uniform(-12.0, 12.0), rng.choice((-1.0, 1.0)), 1.0]
        rls.add(x, 0.3 * x[0] + 0.8 * x[1] - 0.1 * x[2] + 0.05 + rng.gauss(0.0, 0.1))
    cov = rls.covariance()
    for vector in ([0.0, 0.4, -1.3, 0.0], [-2.0, 0.7, 0.0, 0.0], [0.0, -0.9, 0.0, 0.0], [0.5, 0.1, 0.2, -1.1]):
        full = sum(vector[i] * cov[i][j] * vector[j] for i in range(4) for j in range(4))
        assert rls.quadratic_form(vector) == full
    with pytest.raises(ValueError, match="quadratic_form: expected 4 values, got 3 values"):
        rls.quadratic_form([1.0, 2.0, 3.0])
