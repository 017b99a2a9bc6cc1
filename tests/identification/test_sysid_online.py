"""The online identifier in SysId's form: the batch fit, one row at a time, and unbiased kA."""

from __future__ import annotations

import math

import numpy as np
import pytest

from physics_core.adapters.recordings.mechanism_log import load_mechanism_recordings
from physics_core.errors import ConfigurationError
from physics_core.identification.feedforward import FeedforwardIdentifier, GravityType
from physics_core.identification.offline import fit_drivetrain, regression_rows
from physics_core.identification.sysid_online import AccelerationFormIdentifier

from ._synth import sysid_tests
from shared_data import TEAM581_SYSID

REAL_SYSID = TEAM581_SYSID


def test_fed_the_real_rows_one_at_a_time_it_is_identifys_batch_fit():
    sides = load_mechanism_recordings(REAL_SYSID)
    x, y, _ = regression_rows(sides)
    online = AccelerationFormIdentifier("Drivetrain", velocity_deadband=0.0)
    for (v, volts, _), a in zip(x.tolist(), y.tolist()):
        online.add_sample(volts, v, a)
    batch = fit_drivetrain(sides)
    for k, got in (("kS", online.kS()), ("kV", online.kV()), ("kA", online.kA())):
        assert got == pytest.approx(batch.gains[k], abs=1e-6)
    # Its sigmas are the plain OLS ones (identify adds the motion-floor spread on top).
    theta, *_ = np.linalg.lstsq(x, y, rcond=None)
    residual = y - x @ theta
    s2 = residual @ residual / (len(y) - 3)
    assert online.noise_variance() == pytest.approx(s2, rel=1e-6)
    cov = s2 * np.linalg.inv(x.T @ x)
    grad_kv = np.array([-1.0 / theta[1], theta[0] / theta[1] ** 2, 0.0])
    assert online.sigmas()["kV"] == pytest.approx(math.sqrt(grad_kv @ cov @ grad_kv), rel=1e-4)
    assert online.recommendation() is not None and online.recommendation().kV == pytest.approx(0.224, rel=0.01)


def _feed(ident, rows: np.ndarray) -> None:
    for k in range(1, rows.shape[0] - 1):
        a = (rows[k + 1, 3] - rows[k - 1, 3]) / (rows[k + 1, 0] - rows[k - 1, 0])
        ident.add_sample(rows[k, 1], rows[k, 3], a)


def test_with_a_noisy_acceleration_it_recovers_ka_where_the_voltage_form_cannot():
    tests = sysid_tests(0.3, 1.2, 0.08, noise=0.02, seed=11)
    sysid_form = AccelerationFormIdentifier("Roller")
    voltage_form = FeedforwardIdentifier.simple("Roller")
    for name in ("slow-forward", "fast-forward", "slow-backward", "fast-backward"):
        _feed(sysid_form, tests[name])
        _feed(voltage_form, tests[name])
    rec = sysid_form.recommendation()
    assert rec is not None
    assert rec.kA == pytest.approx(0.08, rel=0.1)
    assert rec.kV == pytest.approx(1.2, rel=0.02)
    assert rec.kS == pytest.approx(0.3, abs=0.05)
    assert voltage_form.kA() < 0.8 * 0.08


def test_a_ramp_alone_or_one_speed_never_pins_it_down():
    tests = sysid_tests(0.3, 1.2, 0.08, noise=0.02, seed=12, include_steps=False)
    ramp_only = AccelerationFormIdentifier("Roller")
    _feed(ramp_only, tests["slow-forward"])
    assert ramp_only.recommendation() is None and "still loose" in ramp_only.describe()
    rng = np.random.default_rng(3)
    cruise = AccelerationFormIdentifier("Roller")
    for _ in range(5000):
        cruise.add_sample(6.3 + 0.02 * rng.standard_normal(), 5.0 + 0.01 * rng.standard_normal(), rng.standard_normal())
    assert cruise.recommendation() is None


def test_an_elevator_in_the_sysid_form_recovers_kg():
    tests = sysid_tests(0.2, 2.0, 0.1, 0.5, "elevator", noise=0.01, seed=5)
    ident = AccelerationFormIdentifier("Elevator", GravityType.ELEVATOR)
    for rows in tests.values():
        _feed(ident, rows)
    assert ident.kG() == pytest.approx(0.5, abs=0.03)
    assert ident.recommendation() is not None and "kG=" in ident.describe()


def test_seed_reset_and_bad_configuration():
    ident = AccelerationFormIdentifier("Roller", seed=(0.3, 1.2, 0.08))
    assert ident.kV() == pytest.approx(1.2) and ident.kA() == pytest.approx(0.08)
    ident.add_sample(5.0, 3.0, 1.0)
    ident.reset()
    assert ident.sample_count == 0 and ident.kV() == pytest.approx(1.2)
    assert not ident.add_sample(1.0, 0.01, 0.0) and ident.rejected_sample_count == 1
    with pytest.raises(ConfigurationError, match="kA must be > 0"):
        AccelerationFormIdentifier("Roller", seed=(0.3, 1.2, 0.0))
    with pytest.raises(ConfigurationError, match="takes 4 gains"):
        AccelerationFormIdentifier("Arm", GravityType.ARM, seed=(0.3, 1.2, 0.08))
    with pytest.raises(ValueError, match="angle_rad"):
        AccelerationFormIdentifier("Arm", GravityType.ARM).add_sample(1.0, 1.0, 0.0)
    arm = AccelerationFormIdentifier("Arm", GravityType.ARM)
    arm.add_sample(1.0, 1.0, 0.0, math.inf)
    assert arm.sample_count == 0


def test_sigmas_asked_every_frame_follow_every_sample_and_a_reset():
    """The daemon asks for the sigmas several times a frame; the answer must still be this
    sample's, not the first one asked for."""
    sides = load_mechanism_recordings(REAL_SYSID)
    x, y, _ = regression_rows(sides)
    rows = list(zip(x.tolist(), y.tolist()))[:400]
    asked, fresh = AccelerationFormIdentifier("Drive", velocity_deadband=0.0), None
    for i, ((v, volts, _), a) in enumerate(rows):
        asked.add_sample(volts, v, a)
        asked.sigmas()
        if i % 97 == 96:
            fresh = AccelerationFormIdentifier("Drive", velocity_deadband=0.0)
            for (v2, volts2, _), a2 in rows[: i + 1]:
                fresh.add_sample(volts2, v2, a2)
            assert asked.sigmas() == fresh.sigmas()
            assert asked.describe() == fresh.describe()
    asked.reset()
    assert all(math.isinf(s) for s in asked.sigmas().values())
