"""``identify`` agrees with WPILib SysId: an independent implementation of SysId's discrete-time
OLS, written here from its equations on the JSON rows (not through our reader or our fit), against
``fit_feedforward`` and the online ``SysIdIdentifier`` on both real recordings, a 50 Hz decimation
of the shooter, and a seeded simulation with known gains."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from physics_core.adapters.recordings.mechanism_log import MechanismRecording, load_mechanism_recordings
from physics_core.identification.offline import fit_drivetrain, fit_feedforward
from physics_core.identification.sysid_online import SysIdIdentifier
from physics_core.mismatch.baseline import identify_baseline
from physics_core.mismatch.simulate import MechanismData

from shared_data import REAL_DATA, TEAM581_SYSID

STMA_SHOOTER = REAL_DATA / "stma7028-2022-shooter-sysid.json"
TESTS = ("slow-forward", "slow-backward", "fast-forward", "fast-backward")


def _tests_from_json(path, columns=(1, 2, 3)) -> list[np.ndarray]:
    """Each SysId test as rows [t, V, position, velocity] in the file's units (times unitsPerRotation)."""
    doc = json.loads(path.read_text())
    scale = float(doc["unitsPerRotation"])
    out = []
    for name in TESTS:
        rows = np.asarray(doc[name], dtype=float)
        volts, position, velocity = rows[:, columns[0]], rows[:, columns[1]] * scale, rows[:, columns[2]] * scale
        out.append(np.column_stack([rows[:, 0], volts, position, velocity]))
    return out


def _sysid_reference(tests: list[np.ndarray], floor: float) -> dict[str, float]:
    """SysId's algorithm from its equations: pairs inside one test, |v[k]| > floor, time step
    within 1 ms of the mean step (SysId's own rule); v[k+1] = a v[k] + b V[k] + c sgn v[k] by
    lstsq; kS = -c/b, kV = (1 - a)/b, kA = T (a - 1)/(b ln a) with T the mean step."""
    steps = np.concatenate([np.diff(rows[:, 0]) for rows in tests])
    mean_step = steps[(steps > 0) & (steps < 0.5)].mean()
    x, y, used_steps = [], [], []
    for rows in tests:
        t, volts, v = rows[:, 0], rows[:, 1], rows[:, 3]
        for k in range(len(t) - 1):
            dt = t[k + 1] - t[k]
            if abs(v[k]) > floor and abs(dt - mean_step) < 1e-3 * (mean_step / 0.005):
                x.append([v[k], volts[k], math.copysign(1.0, v[k])])
                y.append(v[k + 1])
                used_steps.append(dt)
    (a, b, c), *_ = np.linalg.lstsq(np.asarray(x), np.asarray(y), rcond=None)
    period = float(np.mean(used_steps))
    return {"kS": -c / b, "kV": (1 - a) / b, "kA": period * (a - 1) / (b * math.log(a))}


def _central_difference_reference(tests: list[np.ndarray], floor: float) -> dict[str, float]:
    """The acceleration-form fit ``identify`` ran before: a = alpha v + beta V + gamma sgn v with a
    central-difference a, kA = 1/beta (written here, as a reference for the gap)."""
    x, y = [], []
    for rows in tests:
        t, volts, v = rows[:, 0], rows[:, 1], rows[:, 3]
        for k in range(1, len(t) - 1):
            if abs(v[k]) > floor:
                x.append([v[k], volts[k], math.copysign(1.0, v[k])])
                y.append((v[k + 1] - v[k - 1]) / (t[k + 1] - t[k - 1]))
    (alpha, beta, gamma), *_ = np.linalg.lstsq(np.asarray(x), np.asarray(y), rcond=None)
    return {"kS": -gamma / beta, "kV": -alpha / beta, "kA": 1.0 / beta}


def _recording(tests: list[np.ndarray], units: str) -> MechanismRecording:
    rows = np.vstack(tests)
    bounds = np.cumsum([0] + [len(r) for r in tests])
    segments = tuple((TESTS[i], int(bounds[i]), int(bounds[i + 1])) for i in range(len(tests)))
    return MechanismRecording("Shooter", rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3], None, None, units, segments)


def _assert_same(ours: dict[str, float], reference: dict[str, float], rel: float) -> None:
    for k in ("kS", "kV", "kA"):
        assert ours[k] == pytest.approx(reference[k], rel=rel), k


def test_the_shooter_recording_gives_sysids_figures():
    tests = _tests_from_json(STMA_SHOOTER)
    fit = fit_feedforward(load_mechanism_recordings(STMA_SHOOTER))
    reference = _sysid_reference(tests, fit.motion_floor)
    # Same pairs on this file but for a handful whose step is 1.0-1.1 ms off: within 0.2%.
    _assert_same(fit.gains, reference, rel=2e-3)
    # PROVENANCE.md's figures for this file (V, V/(rot/s), V/(rot/s^2)).
    assert fit.units == "rot"
    assert fit.gains["kS"] == pytest.approx(0.50, abs=0.01)
    assert fit.gains["kV"] == pytest.approx(0.107, abs=0.001)
    assert fit.gains["kA"] == pytest.approx(0.023, abs=0.0005)
    # kS and kV are pinned down; kA is 0.0227 +/- 0.0054 once neighbouring residuals may be alike
    # (the velocity is held for six rows): the plain OLS figure, 0.00046, is twelve times too small.
    assert fit.pinned["kS"] and fit.pinned["kV"] and not fit.pinned["kA"]
    assert fit.sigmas["kA"] == pytest.approx(0.0054, rel=0.15) and fit.ols_sigmas["kA"] < fit.sigmas["kA"] / 8
    assert fit.period_s == pytest.approx(0.005, rel=1e-3)


def test_the_drivetrain_recording_gives_sysids_figures_for_both_sides_together():
    left = _tests_from_json(TEAM581_SYSID, (1, 3, 5))
    right = _tests_from_json(TEAM581_SYSID, (2, 4, 6))
    fit = fit_drivetrain(load_mechanism_recordings(TEAM581_SYSID))
    _assert_same(fit.gains, _sysid_reference(left + right, fit.motion_floor), rel=2e-3)
    _assert_same(fit.sides["left"].gains, _sysid_reference(left, fit.motion_floor), rel=2e-3)
    assert fit.per_rotation()["kV"] == pytest.approx(1.41, rel=0.01)  # PROVENANCE.md
    # 0.0736 V/(rot/s^2); PROVENANCE.md quotes about 0.063, which this algorithm does not give on
    # all the moving rows (docs/identification.md says so). The discrete form reads lower than the
    # acceleration form's 0.094 all the same.
    assert fit.per_rotation()["kA"] == pytest.approx(0.0736, rel=0.01)
    assert fit.r2_velocity > 0.99


def test_at_50_hz_the_old_fit_reads_ka_high_and_the_new_one_is_sysids():
    # Every fourth 5 ms row: the shooter as a 50 Hz log would hold it.
    tests = [rows[::4] for rows in _tests_from_json(STMA_SHOOTER)]
    fit = fit_feedforward([_recording(tests, "rot")])
    sysid = _sysid_reference(tests, fit.motion_floor)
    _assert_same(fit.gains, sysid, rel=1e-9)
    old = _central_difference_reference(tests, fit.motion_floor)
    # The gap the issue saw: the old fit's kA 11% above SysId's (kS and kV within 0.5%).
    assert old["kA"] / sysid["kA"] == pytest.approx(1.11, abs=0.01)
    assert old["kS"] == pytest.approx(sysid["kS"], rel=0.005)
    assert old["kV"] == pytest.approx(sysid["kV"], rel=0.005)
    assert fit.period_s == pytest.approx(0.020, rel=1e-3)


def _simulated_tests(ks: float, kv: float, ka: float, dt_s: float, noise: float, seed: int) -> list[np.ndarray]:
    """The four SysId tests on a plant V = kS sgn v + kV v + kA a, the voltage held between rows."""
    rng = np.random.default_rng(seed)
    out, t0 = [], 0.0
    for name in TESTS:
        direction = 1.0 if name.endswith("forward") else -1.0
        n = int((10.0 if name.startswith("slow") else 2.5) / dt_s)
        t = t0 + dt_s * np.arange(n)
        volts = direction * (0.6 * (t - t0) if name.startswith("slow") else np.full(n, 7.0))
        v = np.zeros(n)
        for k in range(n - 1):
            if v[k] == 0.0 and abs(volts[k]) <= ks:
                continue
            target = (volts[k] - ks * math.copysign(1.0, v[k] if v[k] != 0.0 else volts[k])) / kv
            v[k + 1] = target + (v[k] - target) * math.exp(-kv * dt_s / ka)
        measured = v + noise * rng.standard_normal(n)
        out.append(np.column_stack([t, volts, np.cumsum(v) * dt_s, measured]))
        t0 = t[-1] + 3.0
    return out


def test_a_seeded_50_hz_simulation_gives_its_gains_and_sysids_figures():
    tests = _simulated_tests(0.25, 0.12, 0.015, 0.02, noise=0.05, seed=8)
    fit = fit_feedforward([_recording(tests, "rad")])
    _assert_same(fit.gains, _sysid_reference(tests, fit.motion_floor), rel=1e-9)
    # Measured: kS -0.1%, kV +0.01%, kA -0.2%.
    assert fit.gains["kS"] == pytest.approx(0.25, rel=0.005)
    assert fit.gains["kV"] == pytest.approx(0.12, rel=0.001)
    assert fit.gains["kA"] == pytest.approx(0.015, rel=0.005)
    # The OLS uncertainty carried through the conversion covers the truth.
    for k, true in (("kS", 0.25), ("kV", 0.12), ("kA", 0.015)):
        assert abs(fit.gains[k] - true) < 3.0 * fit.sigmas[k], k
    # The old acceleration form reads this plant's kS 3% high (and kA 0.7% low).
    assert _central_difference_reference(tests, fit.motion_floor)["kS"] > 1.02 * 0.25


def test_the_reported_uncertainty_matches_the_spread_over_seeds():
    # Twenty seeded 5 ms runs of one plant with 0.01 rad/s of velocity noise: kA's spread over the
    # seeds against the sigma each fit reports. Noise on v[k] and v[k+1] makes neighbouring
    # residuals opposite, which the plain OLS figure ignores (5x the spread); allowing for it
    # (plus the motion-floor spread) gives 1.4x.
    estimates, reported, plain = [], [], []
    for seed in range(20):
        tests = _simulated_tests(0.25, 0.12, 0.015, 0.005, noise=0.01, seed=100 + seed)
        fit = fit_feedforward([_recording(tests, "rad")])
        estimates.append(fit.gains["kA"])
        reported.append(fit.sigmas["kA"])
        plain.append(fit.ols_sigmas["kA"])
    spread = float(np.std(estimates, ddof=1))
    assert 1.0 < np.mean(reported) / spread < 2.0
    assert np.mean(plain) / spread > 3.0
    assert abs(np.mean(estimates) - 0.015) < 0.002 * 0.015 + 3 * spread / math.sqrt(20)


def _feed_online(ident: SysIdIdentifier, recordings) -> None:
    for rec in recordings:
        for _, start, stop in rec.segments:
            ident.break_sequence()
            for k in range(start, stop):
                ident.add_measurement(rec.time_s[k], rec.voltage_v[k], rec.velocity[k])


@pytest.mark.parametrize("path", [STMA_SHOOTER, TEAM581_SYSID], ids=["stma7028", "team581"])
def test_the_online_identifier_fed_the_same_recording_gives_identifys_figures(path):
    recordings = load_mechanism_recordings(path)
    batch = fit_drivetrain(recordings) if len(recordings) == 2 else fit_feedforward(recordings)
    online = SysIdIdentifier("Mechanism", velocity_deadband=batch.motion_floor)
    _feed_online(online, recordings)
    assert online.sample_count == batch.sample_count
    assert online.period_s() == pytest.approx(batch.period_s, rel=1e-9)
    # The same pairs and the same OLS: gains to 1e-6, sigmas (plain OLS, no floor spread) to 1e-4.
    for k, got in (("kS", online.kS()), ("kV", online.kV()), ("kA", online.kA())):
        assert got == pytest.approx(batch.gains[k], rel=1e-6), k
        assert online.sigmas()[k] == pytest.approx(batch.ols_sigmas[k], rel=1e-4), k
    # The shooter's gains are all pinned down; the drivetrain's kS (0.047 +/- 0.011 V) is not.
    assert (online.recommendation() is not None) == (path == STMA_SHOOTER)
    assert online.pinned()["kS"] == (path == STMA_SHOOTER) and online.pinned()["kA"]


def _simulation(tests: list[np.ndarray]) -> MechanismData:
    rows = np.vstack(tests)
    bounds = np.cumsum([0] + [len(r) for r in tests])
    segments = tuple((TESTS[i], int(bounds[i]), int(bounds[i + 1])) for i in range(len(tests)))
    return MechanismData("sim", "flywheel", "rad", rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3], segments=segments)


@pytest.mark.parametrize("ka, rel", [(0.015, 1e-9), (0.0005, 1e-9)], ids=["slow", "settles-in-a-row"])
def test_the_mismatch_baseline_from_a_simulation_agrees_with_sysid(ka, rel):
    # A simulation recording at 50 Hz with 0.02 rad/s of noise: the baseline is SysId's fit (the
    # velocity-error polish did not beat it on the simulation's held-out blocks). kA 0.0005
    # settles in 4 ms, a fifth of a row (as WPILib's ElevatorSim does at 50 Hz), where the polish
    # found kA flat and wandered: SysId's kA is kept, whatever the data say of it.
    tests = _simulated_tests(0.2, 0.12, ka, 0.02, noise=0.02, seed=5)
    baseline = identify_baseline(_simulation(tests))
    reference = _sysid_reference(tests, baseline.sim.motion_floor)
    assert baseline.model.kS == pytest.approx(reference["kS"], rel=rel)
    assert baseline.model.kV == pytest.approx(reference["kV"], rel=rel)
    assert baseline.model.kA == pytest.approx(reference["kA"], rel=rel)
