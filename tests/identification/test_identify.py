"""``physics-core identify`` on the real SysId recording, on synthetic data with known gains, and on
recordings that cannot be fitted (each one named in a sentence, no gains, exit 1)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from physics_core.adapters.recordings.mechanism_log import load_mechanism_recordings
from physics_core.identification.offline import (
    default_motion_floor,
    fit_drivetrain,
    fit_feedforward,
    gains_from_coefficients,
    sysid_design,
    sysid_pairs,
)
from physics_core.identification.rls import RecursiveLeastSquares
from physics_core.tools.cli import main

from ._synth import sysid_tests, write_csv, write_sysid_json, write_wpilog
from shared_data import TEAM581_SYSID

REAL_SYSID = TEAM581_SYSID


def _identify(tmp_path: Path, *args: str) -> tuple[int, dict]:
    out = tmp_path / "result.json"
    code = main(["identify", *args, "--json", str(out)])
    return code, json.loads(out.read_text())


def test_the_real_drivetrain_recording_gives_the_known_gains(tmp_path, capsys):
    code, result = _identify(tmp_path, str(REAL_SYSID))
    printed = capsys.readouterr().out
    assert code == 0
    assert result["units"] == "rad" and result["gain_units"]["kV"] == "V/(rad/s)"
    assert result["kV"] == pytest.approx(0.225, rel=0.03)  # V/(rad/s) at the wheel
    assert result["per_rotation"]["kV"] == pytest.approx(1.41, rel=0.03)  # V per rotation/s
    assert 0.0 < result["kS"] < 0.1
    assert result["kA"] == pytest.approx(0.0117, rel=0.01)  # V/(rad/s^2): SysId's discrete-time kA
    assert result["per_rotation"]["kA"] == pytest.approx(0.0736, rel=0.01)
    # kV is pinned down; kA is not (0.0117 +/- 0.0024): the residuals are alike over neighbouring
    # rows, and allowing for that widens kA's interval tenfold (the recording pins kA only loosely).
    assert result["pinned_down"]["kV"] and not result["pinned_down"]["kA"]
    assert result["uncertainty"]["kA"] == pytest.approx(0.0024, rel=0.15)
    assert 0.1 < result["r2_accel"] < 0.5  # SysId's docs: it rarely goes above 0.5
    assert result["r2_velocity"] > 0.9 and result["rmse_velocity"] > 0.0
    assert result["period_s"] == pytest.approx(0.005, rel=1e-3) and 0.0 < result["rmse_one_step"] < 1.0
    for side in ("left", "right"):
        assert result[side]["kV"] == pytest.approx(0.225, rel=0.03)
    assert "V/(rad/s)" in printed and "V per rotation/s" in printed and "left side" in printed


def test_online_rls_fed_the_same_rows_one_at_a_time_agrees_with_the_batch_fit():
    sides = load_mechanism_recordings(REAL_SYSID)
    batch = fit_drivetrain(sides)
    pairs = sysid_pairs(sides, default_motion_floor("rad"))
    x, y, names = sysid_design(pairs, "simple")
    assert names == ["velocity", "voltage", "sign"] and x.shape[0] == batch.sample_count
    rls = RecursiveLeastSquares(3, 1.0, 1e6, 0.01)
    for row, target in zip(x.tolist(), y.tolist()):
        rls.add(row, target)
    online = gains_from_coefficients(rls.parameters(), pairs.period_s)
    for k in ("kS", "kV", "kA"):
        assert online[k] == pytest.approx(batch.gains[k], abs=1e-6)


@pytest.mark.parametrize(
    "kind, test, kg",
    [("simple", "Simple", 0.0), ("elevator", "Elevator", 0.6), ("arm", "Arm", 0.8)],
)
def test_synthetic_recordings_with_known_gains_and_noise_are_recovered(tmp_path, kind, test, kg):
    path = write_sysid_json(tmp_path / "rec.json", sysid_tests(0.3, 1.2, 0.08, kg, kind, noise=0.01, seed=3), test)
    code, result = _identify(tmp_path, str(path))
    assert code == 0, result["warnings"]
    assert result["kind"] == kind and result["fit"] == "sysid"
    assert result["kS"] == pytest.approx(0.3, abs=0.02)
    assert result["kV"] == pytest.approx(1.2, rel=0.01)
    assert result["kA"] == pytest.approx(0.08, rel=0.04)
    if kg:
        assert result["kG"] == pytest.approx(kg, abs=0.02)
    else:
        assert "kG" not in result
    assert result["r2_velocity"] > 0.99


def test_with_white_velocity_noise_at_5_ms_the_acceleration_form_pins_ka_and_sysids_does_not(tmp_path):
    # 0.05 rad/s of white noise (1% of top speed) on 5 ms rows: SysId's v[k] regressor sits next to
    # v[k+1] with alpha = 0.93, so errors in variables pull kA 36% low; the acceleration form's
    # coefficient is (alpha - 1)/T and moves little (docs/identification.md gives the figures).
    path = write_sysid_json(tmp_path / "rec.json", sysid_tests(0.3, 1.2, 0.08, noise=0.05, seed=3))
    _, sysid = _identify(tmp_path, str(path))
    code, accel = _identify(tmp_path, str(path), "--fit", "accel")
    assert code == 0 and accel["fit"] == "accel"
    assert accel["kA"] == pytest.approx(0.08, rel=0.06) and accel["kV"] == pytest.approx(1.2, rel=0.01)
    assert sysid["kA"] < 0.7 * 0.08


def test_a_wpilog_elevator_is_fitted_through_the_log_reader(tmp_path):
    tests = sysid_tests(0.2, 2.0, 0.1, 0.5, "elevator", noise=0.01, seed=5)
    rows = np.vstack([tests[k] for k in ("slow-forward", "slow-backward", "fast-forward", "fast-backward")])
    path = write_wpilog(tmp_path / "elevator.wpilog", "Elevator", rows)
    code, result = _identify(tmp_path, str(path), "--mechanism", "Elevator", "--kind", "elevator", "--motion-floor", "0.05")
    assert code == 0, result["warnings"]
    assert result["kV"] == pytest.approx(2.0, rel=0.02)
    assert result["kG"] == pytest.approx(0.5, abs=0.03)


def _assert_refused(tmp_path: Path, path: Path, fragment: str, *extra: str) -> list[str]:
    code, result = _identify(tmp_path, str(path), *extra)
    assert code == 1
    for gain in ("kS", "kV", "kA", "kG"):
        assert gain not in result
    assert any(fragment in w for w in result["warnings"]), result["warnings"]
    for warning in result["warnings"]:
        assert "\n" not in warning and warning.endswith(".") and warning.count(". ") == 0
    return result["warnings"]


def test_an_encoder_that_reads_backwards_is_named(tmp_path):
    tests = sysid_tests(0.3, 1.2, 0.08, noise=0.01)
    for rows in tests.values():
        rows[:, 2:] *= -1.0
    _assert_refused(tmp_path, write_sysid_json(tmp_path / "back.json", tests), "reads backwards")


def test_an_encoder_that_reads_nothing_is_named(tmp_path):
    tests = sysid_tests(0.3, 1.2, 0.08)
    for rows in tests.values():
        rows[:, 2:] = 0.0
    _assert_refused(tmp_path, write_sysid_json(tmp_path / "dead.json", tests), "reads nothing")


def test_too_little_motion_is_named(tmp_path):
    # A 0.05 V/s ramp for 4 s never beats 0.3 V of static friction: it hardly moves.
    tests = sysid_tests(0.3, 1.2, 0.08, ramp_v_per_s=0.05, step_v=0.25, seconds=(4.0, 1.0), noise=0.002)
    _assert_refused(tmp_path, write_sysid_json(tmp_path / "still.json", tests), "Too little motion")


def test_a_recording_without_a_step_test_gets_no_ka(tmp_path):
    tests = sysid_tests(0.3, 1.2, 0.08, noise=0.02, include_steps=False)
    _assert_refused(tmp_path, write_sysid_json(tmp_path / "slow.json", tests), "No step test to pin kA")


def test_a_slow_ramp_csv_without_a_step_cannot_pin_ka(tmp_path):
    tests = sysid_tests(0.3, 1.2, 0.08, noise=0.05, include_steps=False, seed=2)
    rows = np.vstack([tests["slow-forward"], tests["slow-backward"]])
    _assert_refused(tmp_path, write_csv(tmp_path / "slow.csv", rows), "No step test to pin kA")


def test_a_mechanism_run_at_one_speed_cannot_separate_ks_from_kv(tmp_path):
    n = 2000
    t = 0.005 * np.arange(n)
    rows = np.column_stack([t, np.full(n, 6.3), 5.0 * t, np.full(n, 5.0) + 0.001 * np.sin(t)])
    _assert_refused(tmp_path, write_csv(tmp_path / "cruise.csv", rows), "kS and kV cannot be separated")


def test_an_elevator_that_only_went_up_cannot_separate_ks_from_kg(tmp_path):
    tests = sysid_tests(0.2, 2.0, 0.1, 0.5, "elevator", noise=0.01)
    up = {k: v for k, v in tests.items() if k.endswith("forward")}
    _assert_refused(tmp_path, write_sysid_json(tmp_path / "up.json", up, "Elevator"), "kS and kG cannot be separated")


def test_an_unreadable_file_is_a_one_line_error_and_exit_2(tmp_path, capsys):
    path = tmp_path / "broken.json"
    path.write_text("{")
    assert main(["identify", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert str(path) in err and "\n" not in err


def test_the_offline_fit_refuses_an_unknown_kind():
    with pytest.raises(ValueError, match="kind"):
        fit_feedforward(load_mechanism_recordings(REAL_SYSID), "flywheel")


def test_a_named_sysid_elevator_is_still_fitted_as_an_elevator(tmp_path):
    # --mechanism renames the result; the model comes from the file's "test", not the name.
    path = write_sysid_json(tmp_path / "lift.json", sysid_tests(0.2, 2.0, 0.1, 0.5, "elevator", noise=0.01), "Elevator")
    code, result = _identify(tmp_path, str(path), "--mechanism", "Lift")
    assert code == 0 and result["mechanism"] == "Lift" and result["kind"] == "elevator"
    assert result["kG"] == pytest.approx(0.5, abs=0.03)


def test_an_arms_gravity_offset_is_recovered(tmp_path):
    # Gravity kG cos(q - 0.3): simulate about the true angle, then record the angle 0.3 rad ahead.
    tests = sysid_tests(0.3, 1.2, 0.08, 0.8, "arm", noise=0.01, seed=6)
    for rows in tests.values():
        rows[:, 2] += 0.3
    code, result = _identify(tmp_path, str(write_sysid_json(tmp_path / "arm.json", tests, "Arm")))
    assert code == 0
    assert result["offset_rad"] == pytest.approx(0.3, abs=0.01)
    assert result["kG"] == pytest.approx(0.8, abs=0.02)
    assert result["r2_velocity"] > 0.99
