"""The online identifier in SysId's discrete-time form: the batch fit one measurement at a time,
its pair rule, gravity, seeds, and figures that follow every sample."""

from __future__ import annotations

import math

import numpy as np
import pytest

from physics_core.adapters.recordings.mechanism_log import load_mechanism_recordings
from physics_core.errors import ConfigurationError
from physics_core.identification.feedforward import FeedforwardIdentifier, GravityType
from physics_core.identification.offline import default_motion_floor, sysid_design, sysid_pairs
from physics_core.identification.sysid_online import SysIdIdentifier

from ._synth import sysid_tests
from shared_data import TEAM581_SYSID

REAL_SYSID = TEAM581_SYSID


def _feed(ident: SysIdIdentifier, rows: np.ndarray, angles: bool = False) -> None:
    """One test's rows [t, V, position, velocity], never paired with the test before."""
    ident.break_sequence()
    for t, volts, x, v in rows.tolist():
        ident.add_measurement(t, volts, v, x if angles else None)


def test_its_noise_variance_is_the_batch_ols_residual_variance():
    sides = load_mechanism_recordings(REAL_SYSID)
    online = SysIdIdentifier("Drivetrain", velocity_deadband=default_motion_floor("rad"))
    for rec in sides:
        for _, start, stop in rec.segments:
            rows = np.column_stack([rec.time_s, rec.voltage_v, rec.position, rec.velocity])[start:stop]
            _feed(online, rows)
    x, y, _ = sysid_design(sysid_pairs(sides, default_motion_floor("rad")), "simple")
    theta, *_ = np.linalg.lstsq(x, y, rcond=None)
    residual = y - x @ theta
    assert online.sample_count == len(y)
    assert online.noise_variance() == pytest.approx(residual @ residual / (len(y) - 3), rel=1e-6)
    assert online.kV() == pytest.approx(0.2256, rel=1e-3)


def test_with_velocity_noise_it_recovers_ka_where_the_voltage_form_cannot():
    tests = sysid_tests(0.3, 1.2, 0.08, noise=0.01, seed=11)
    sysid_form = SysIdIdentifier("Roller")
    voltage_form = FeedforwardIdentifier.simple("Roller")
    for name in ("slow-forward", "fast-forward", "slow-backward", "fast-backward"):
        rows = tests[name]
        _feed(sysid_form, rows)
        for k in range(1, rows.shape[0] - 1):
            a = (rows[k + 1, 3] - rows[k - 1, 3]) / (rows[k + 1, 0] - rows[k - 1, 0])
            voltage_form.add_sample(rows[k, 1], rows[k, 3], a)
    rec = sysid_form.recommendation()
    assert rec is not None
    assert rec.kA == pytest.approx(0.08, rel=0.05)
    assert rec.kV == pytest.approx(1.2, rel=0.01)
    assert rec.kS == pytest.approx(0.3, abs=0.02)
    assert voltage_form.kA() < 0.9 * 0.08


def test_a_ramp_alone_or_one_speed_never_pins_it_down():
    tests = sysid_tests(0.3, 1.2, 0.08, noise=0.02, seed=12, include_steps=False)
    ramp_only = SysIdIdentifier("Roller")
    _feed(ramp_only, tests["slow-forward"])
    assert ramp_only.recommendation() is None and "still loose" in ramp_only.describe()
    rng = np.random.default_rng(3)
    cruise = SysIdIdentifier("Roller")
    for k in range(5000):
        cruise.add_measurement(0.005 * k, 6.3 + 0.02 * rng.standard_normal(), 5.0 + 0.01 * rng.standard_normal())
    assert cruise.recommendation() is None


def test_an_elevator_recovers_kg():
    tests = sysid_tests(0.2, 2.0, 0.1, 0.5, "elevator", noise=0.01, seed=5)
    ident = SysIdIdentifier("Elevator", GravityType.ELEVATOR)
    for rows in tests.values():
        _feed(ident, rows)
    assert ident.kG() == pytest.approx(0.5, abs=0.03)
    assert ident.recommendation() is not None and "kG=" in ident.describe()


def test_gaps_uneven_steps_and_slow_rows_never_become_pairs():
    ident = SysIdIdentifier("Roller", velocity_deadband=0.1)
    for k in range(10):
        ident.add_measurement(0.02 * k, 3.0, 1.0 + 0.1 * k)
    assert ident.sample_count == 9 and ident.period_s() == pytest.approx(0.02)
    ident.add_measurement(0.25, 3.0, 2.0)  # 70 ms later: a gap, not a step
    ident.add_measurement(0.25, 3.0, 2.1)  # the same stamp again
    ident.add_measurement(0.27, 3.0, 0.05)  # an even step from a moving row: fed
    ident.add_measurement(0.29, 3.0, 0.3)  # from a row at the deadband's level: not fed
    ident.break_sequence()
    ident.add_measurement(0.31, 3.0, 0.4)
    ident.add_measurement(0.33, math.nan, 0.5)  # a bad value breaks the sequence too
    ident.add_measurement(0.35, 3.0, 0.6)
    assert ident.sample_count == 10 and ident.rejected_sample_count == 2


def test_seed_reset_and_bad_configuration():
    ident = SysIdIdentifier("Roller", seed=(0.3, 1.2, 0.08))
    assert ident.kV() == pytest.approx(1.2) and ident.kA() == pytest.approx(0.08)
    ident.add_measurement(0.0, 5.0, 3.0)
    ident.add_measurement(0.005, 5.0, 3.01)
    assert ident.sample_count == 1
    ident.reset()
    assert ident.sample_count == 0 and ident.rejected_sample_count == 0 and ident.kV() == pytest.approx(1.2)
    with pytest.raises(ConfigurationError, match="kV and kA must be > 0"):
        SysIdIdentifier("Roller", seed=(0.3, 1.2, 0.0))
    with pytest.raises(ConfigurationError, match="takes 4 gains"):
        SysIdIdentifier("Arm", GravityType.ARM, seed=(0.3, 1.2, 0.08))
    with pytest.raises(ValueError, match="angle_rad"):
        SysIdIdentifier("Arm", GravityType.ARM).add_measurement(0.0, 1.0, 1.0)
    arm = SysIdIdentifier("Arm", GravityType.ARM)
    arm.add_measurement(0.0, 1.0, 1.0, 0.1)
    arm.add_measurement(0.02, 1.0, 1.0, math.inf)
    arm.add_measurement(0.04, 1.0, 1.0, 0.2)
    assert arm.sample_count == 0
    assert all(math.isfinite(g) for g in (arm.kS(), arm.kV(), arm.kA(), arm.kG()))


def test_sigmas_asked_every_frame_follow_every_sample_and_a_reset():
    """The daemon asks for the sigmas several times a frame; the answer must still be this
    sample's, not the first one asked for."""
    tests = sysid_tests(0.3, 1.2, 0.08, noise=0.01, seed=2)
    rows = np.vstack([tests[k][:200] for k in ("slow-forward", "fast-forward")])
    rows[200:, 0] += rows[199, 0] + 0.005 - rows[200, 0]  # one run, no gap
    asked = SysIdIdentifier("Drive", velocity_deadband=0.0)
    for i, (t, volts, _, v) in enumerate(rows.tolist()):
        asked.add_measurement(t, volts, v)
        asked.sigmas()
        if i % 97 == 96:
            fresh = SysIdIdentifier("Drive", velocity_deadband=0.0)
            for t2, volts2, _, v2 in rows[: i + 1].tolist():
                fresh.add_measurement(t2, volts2, v2)
            assert asked.sigmas() == fresh.sigmas()
            assert asked.describe() == fresh.describe()
    asked.reset()
    assert all(math.isinf(s) for s in asked.sigmas().values())
