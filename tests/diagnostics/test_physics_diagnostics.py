"""PhysicsDiagnosticsTest (reference catalogue 5.7), ported with the reference's numbers."""

from __future__ import annotations

import math

import pytest

from physics_core.diagnostics.fault_isolation import SCORES_ARE_NOT_PROBABILITIES, Candidate, FaultIsolator
from physics_core.diagnostics.jam import JamDetector, JamState
from physics_core.diagnostics.residual import ModelResidualMonitor
from physics_core.errors import ConfigurationError


def test_a_residual_that_swings_both_ways_is_called_noise():
    m = ModelResidualMonitor("r", 0.05)
    for i in range(200):
        m.record(0.4 * math.sin(1.1 * i))
    assert not m.is_biased()
    assert m.mean() == pytest.approx(0.0, abs=0.02)
    assert m.standard_deviation() > 0.2
    assert m.describe().startswith("r: unbiased (mean ")


def test_a_small_consistent_offset_is_called_bias_even_though_it_is_smaller_than_the_noise():
    m = ModelResidualMonitor("r", 0.05)
    for i in range(400):
        m.record(0.12 + 0.4 * math.sin(1.1 * i))
    assert m.is_biased()
    assert m.mean() == pytest.approx(0.12, abs=0.03)
    assert m.bias_direction() > 0
    assert m.normalized_bias() > 1.0


def test_an_offset_smaller_than_the_tolerance_is_real_but_not_worth_reporting():
    m = ModelResidualMonitor("r", 0.20)
    for _ in range(400):
        m.record(0.05)
    assert not m.is_biased()
    assert m.mean() == pytest.approx(0.05, abs=1e-9)


def test_no_verdict_is_given_from_a_handful_of_samples():
    m = ModelResidualMonitor("r", 0.01)
    for _ in range(5):
        m.record(1.0)
    assert not m.is_biased()
    assert "no verdict yet" in m.describe()


def test_the_recent_mean_follows_a_model_that_starts_being_wrong_part_way_through():
    m = ModelResidualMonitor("r", 0.05)
    for _ in range(200):
        m.record(0.0)
    for _ in range(200):
        m.record(0.3)
    assert m.is_biased()
    assert m.recent_mean() == pytest.approx(0.3, abs=0.01)
    assert m.mean() < m.recent_mean()


def test_non_finite_residuals_are_ignored_rather_than_poisoning_the_statistics():
    m = ModelResidualMonitor("r", 0.05)
    for _ in range(100):
        m.record(0.1)
    mean = m.mean()
    m.record(math.nan)
    m.record(math.inf)
    assert m.mean() == mean and m.sample_count == 100
    assert math.isfinite(m.recent_mean())


def test_resetting_clears_the_monitor():
    m = ModelResidualMonitor("r", 0.05)
    for _ in range(100):
        m.record(0.5)
    assert m.is_biased()
    m.reset()
    assert m.sample_count == 0 and not m.is_biased()


def test_the_bias_sentence_matches_the_reference_format():
    m = ModelResidualMonitor("FL wheel speed", 0.05)
    for _ in range(200):
        m.record(0.15)
    assert m.describe() == "FL wheel speed: +0.1500 bias (3.0x tolerance, noise 0.0000)"


def _detector(**kw) -> JamDetector:
    return JamDetector("Intake", stall_current_a=30.0, stall_velocity=1.0, hold_s=0.2, **kw)


def test_a_freely_running_mechanism_is_fine():
    assert _detector().update(0.0, 12.0, 40.0, True) is JamState.OK


def test_a_startup_current_spike_does_not_trip_it():
    d = _detector()
    assert d.update(0.0, 45.0, 0.0, True) is JamState.OK
    assert d.update(0.10, 45.0, 0.0, True) is JamState.OK
    assert d.update(0.15, 30.0, 20.0, True) is JamState.OK


def test_a_sustained_stall_with_no_piece_is_a_jam():
    d = _detector(has_piece_sensor=True)
    d.update(0.0, 45.0, 0.0, True, piece_held=False)
    assert d.update(0.25, 45.0, 0.0, True, piece_held=False) is JamState.JAMMED
    assert d.stall_duration_s() == pytest.approx(0.25)
    assert d.is_jammed() and "JAMMED" in d.describe()


def test_the_same_signals_with_a_piece_held_are_a_successful_intake():
    d = _detector(has_piece_sensor=True)
    d.update(0.0, 45.0, 0.0, True, piece_held=True)
    assert d.update(0.25, 45.0, 0.0, True, piece_held=True) is JamState.ACQUIRED
    assert not d.is_jammed() and d.has_acquired()
    assert d.describe() == "Intake: piece acquired (stalled 0.25 s)"


def test_with_no_piece_sensor_it_reports_the_stall_without_guessing_why():
    d = _detector()
    d.update(0.0, 45.0, 0.0, True)
    assert d.update(0.25, 45.0, 0.0, True) is JamState.STALLED
    assert "cannot tell jam from acquisition" in d.describe()


def test_a_mechanism_not_being_commanded_is_never_stalled():
    d = _detector()
    for i in range(101):
        assert d.update(0.02 * i, 45.0, 0.0, False) is JamState.OK


def test_clearing_the_stall_returns_it_to_ok():
    d = _detector(has_piece_sensor=True)
    d.update(0.0, 45.0, 0.0, True, piece_held=False)
    d.update(0.25, 45.0, 0.0, True, piece_held=False)
    assert d.update(0.30, 20.0, 15.0, True, piece_held=False) is JamState.OK
    assert d.stall_duration_s() == 0.0


def test_non_finite_motor_signals_never_call_a_stall():
    d = _detector()
    d.update(0.0, math.nan, 0.0, True)
    assert d.update(0.5, 45.0, math.nan, True) is JamState.OK


def _slip_vs_radius() -> tuple[FaultIsolator, ModelResidualMonitor, ModelResidualMonitor]:
    fl = ModelResidualMonitor("FL wheel speed", 0.05)
    imu = ModelResidualMonitor("wheels vs IMU", 0.10)
    isolator = FaultIsolator(
        [fl, imu],
        [
            Candidate("Front-left wheel slip").expects("FL wheel speed", 1.0).expects("wheels vs IMU", 0.8),
            Candidate("Front-left wheel radius calibration")
            .expects("FL wheel speed", 1.0)
            .expects_quiet("wheels vs IMU", 1.0),
        ],
    )
    return isolator, fl, imu


def test_the_pattern_of_residuals_separates_two_causes_that_look_alike():
    isolator, fl, imu = _slip_vs_radius()
    for _ in range(200):
        fl.record(0.15)
        imu.record(0.0)
    assert isolator.most_likely().cause == "Front-left wheel radius calibration"
    imu.reset()
    for _ in range(200):
        imu.record(0.4)
    assert isolator.most_likely().cause == "Front-left wheel slip"


def _two_monitor_isolator(extra: list[Candidate]) -> tuple[FaultIsolator, ModelResidualMonitor, ModelResidualMonitor]:
    first = ModelResidualMonitor("first", 0.05)
    second = ModelResidualMonitor("second", 0.05)
    return FaultIsolator([first, second], extra), first, second


def test_a_contradicted_cause_is_penalised_and_says_why():
    isolator, a, b = _two_monitor_isolator([Candidate("a not b").expects("first").expects_quiet("second")])
    for _ in range(200):
        a.record(0.5)
        b.record(0.5)
    found = isolator.most_likely()
    assert found is None or not found.is_strong()
    assert isolator.has_anomaly()


def test_nothing_is_reported_when_every_residual_looks_like_noise():
    isolator, fl, imu = _slip_vs_radius()
    for i in range(200):
        fl.record(0.3 * math.sin(1.1 * i))
        imu.record(0.3 * math.sin(0.7 * i))
    assert isolator.rank() == [] and not isolator.has_anomaly()
    assert "nothing to isolate" in isolator.describe()


def test_a_cause_whose_evidence_is_all_present_outranks_one_only_half_supported():
    isolator, first, second = _two_monitor_isolator(
        [
            Candidate("Needs both").expects("first").expects("second"),
            Candidate("Explains only the first").expects("first").expects_quiet("second"),
            Candidate("Also needs both").expects("second").expects("first"),
        ]
    )
    for _ in range(200):
        first.record(0.5)
        second.record(0.0)
    ranked = isolator.rank()
    assert ranked[0].cause == "Explains only the first"
    assert ranked[0].score == pytest.approx(1.0) and ranked[0].is_strong()
    assert "supported by first" in ranked[0].describe()
    assert [f.score for f in ranked[1:]] == pytest.approx([0.5, 0.5])
    assert [f.cause for f in ranked[1:]] == ["Needs both", "Also needs both"]


def test_severity_does_not_inflate_the_score_once_a_residual_is_clearly_biased():
    huge = ModelResidualMonitor("huge", 0.05)
    slight = ModelResidualMonitor("slight", 0.05)
    isolator = FaultIsolator([huge, slight], [Candidate("big").expects("huge"), Candidate("small").expects("slight")])
    for _ in range(200):
        huge.record(0.5)
        slight.record(0.06)
    scores = {f.cause: f.score for f in isolator.rank()}
    assert scores["big"] == scores["small"]
    assert huge.normalized_bias() > slight.normalized_bias()


def test_the_isolators_report_says_the_scores_are_not_probabilities():
    isolator, fl, imu = _slip_vs_radius()
    for _ in range(200):
        fl.record(0.15)
        imu.record(0.0)
    text = isolator.describe()
    assert text.splitlines()[0] == "Front-left wheel radius calibration (score 1.00) - supported by FL wheel speed"
    assert SCORES_ARE_NOT_PROBABILITIES in text and "not probabilities" in text


def test_bad_configuration_is_rejected():
    m = ModelResidualMonitor("m", 0.05)
    with pytest.raises(ConfigurationError, match="expects no residual"):
        FaultIsolator([m], [Candidate("nothing")])
    with pytest.raises(ConfigurationError, match="not a registered monitor"):
        FaultIsolator([m], [Candidate("ghost").expects("unknown")])
    with pytest.raises(ValueError):
        Candidate("")
    with pytest.raises(ValueError):
        Candidate("c").expects("m", 0.0)
    with pytest.raises(ValueError):
        Candidate("c").expects_quiet("m", -1.0)
    with pytest.raises(ValueError):
        ModelResidualMonitor("m", 0.0)
    with pytest.raises(ValueError):
        ModelResidualMonitor("m", 0.05, minimum_samples=1)
    with pytest.raises(ConfigurationError):
        JamDetector("Intake", stall_current_a=0.0)
    with pytest.raises(ConfigurationError):
        JamDetector("Intake", hold_s=-1.0)
    with pytest.raises(ValueError, match="piece_held"):
        JamDetector("Intake", has_piece_sensor=True).update(0.0, 45.0, 0.0, True)
