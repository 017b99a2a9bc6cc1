"""ADVANCED on the validator (a few seeds; bench/advanced_profile.py does 0-49) and on the real log."""

from __future__ import annotations

import json
import math

import pytest

from physics_core.config import default_config
from physics_core.models.robot import RobotModel
from physics_core.simulation.validator import PhysicsValidator
from physics_core.tools import cli
from shared_data import TEAM302_WPILOG

REAL_LOG = str(TEAM302_WPILOG)
SLIP = "Fused velocity beats encoders during slip"


@pytest.fixture(scope="module")
def example_reports():
    config = default_config()
    return {
        profile: PhysicsValidator.from_config(config, seed=0, profile=profile).run_all()
        for profile in ("ADVANCED", "BALANCED")
    }


def test_advanced_passes_every_judged_scenario_and_beats_balanced_on_the_slip_figures(example_reports):
    advanced, balanced = example_reports["ADVANCED"], example_reports["BALANCED"]
    assert advanced.all_passed, [r.describe() for r in advanced.failures]
    slip = advanced.result(SLIP).metrics["improvement"]
    assert slip >= 0.65 and slip > balanced.result(SLIP).metrics["improvement"] + 0.1
    vc = advanced.result("ADVANCED on velocity-controlled wheels")
    assert not vc.informational and vc.passed and vc.metrics["improvement"] >= 0.5
    assert balanced.result("BALANCED on velocity-controlled wheels").metrics["improvement"] < 0.3
    # Scenario 8 still exposes the 6 % radius error: the scale is not silently corrected away.
    radius = advanced.result("A wrong wheel radius shows up as sensor disagreement")
    assert radius.passed and radius.metrics["6% error (m/s)"] > 0.1


def test_advanced_passes_on_another_robot_model_and_seed():
    robot = RobotModel(32.0, 0.6, 0.6, 0.0508, 0.16, 1.1)  # the light robot BALANCED fails scenario 1 on
    modules = ((0.30, 0.30), (0.30, -0.30), (-0.30, 0.30), (-0.30, -0.30))
    report = PhysicsValidator(robot, modules, seed=7, profile="ADVANCED").run_all()
    assert report.all_passed, [r.describe() for r in report.failures]
    assert report.result(SLIP).metrics["improvement"] >= 0.65


def test_the_end_of_a_hard_launch_is_not_a_collision_for_advanced():
    # Regression: the wheels re-syncing after a launch wheelspin (their speed falling while the IMU
    # still feels the traction force) was read as an impact; ADVANCED knows they were slipping.
    for seed in range(3):
        validator = PhysicsValidator.from_config(default_config(), seed=seed, profile="ADVANCED")
        assert validator.hard_launch_is_not_a_collision().metrics["collision events"] == 0.0
        assert validator.impacts_are_reported_once().passed


def test_validate_cli_prints_both_profiles_side_by_side(capsys):
    code = cli.main(["validate", "--profile", "ADVANCED", "--seed", "1"])
    printed = capsys.readouterr().out
    assert code == 0
    assert "profile ADVANCED, seed 1" in printed
    header = [line for line in printed.splitlines() if "side by side" in line]
    assert len(header) == 1 and "ADVANCED 15/15 passed, BALANCED" in header[0]
    assert any(line.split() == ["ADVANCED", "BALANCED"] for line in printed.splitlines())
    row = [line for line in printed.splitlines() if line.strip().startswith("improvement")][0]
    advanced, balanced = (float(v) for v in row.split()[1:3])
    assert advanced > balanced


def test_validate_cli_json_carries_the_balanced_comparison(capsys):
    code = cli.main(["validate", "--profile", "ADVANCED", "--seed", "2", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["all_passed"] and data["profile"] == "ADVANCED"
    assert data["compared_with"]["profile"] == "BALANCED"
    assert len(data["scenarios"]) == len(data["compared_with"]["scenarios"])


def test_the_real_team302_log_replays_under_both_profiles_without_nan(capsys):
    code = cli.main(["replay", REAL_LOG, "--config", "config/team302-2024.toml",
                     "--vs", "config/team302-2024-advanced.toml"])
    printed = capsys.readouterr().out
    assert code == 0
    assert "nan" not in printed.lower() and "infinity" not in printed.lower()
    lines = printed.splitlines()
    assert any(line.startswith("vs config/team302-2024-advanced.toml: 3216 samples") for line in lines)
    comparison = [line for line in lines if line.startswith("peak slip ")]
    assert len(comparison) == 1 and "mean confidence" in comparison[0]


def test_the_real_log_under_advanced_is_finite_frame_by_frame_and_says_it_runs_balanced():
    from physics_core.config import load_config
    from physics_core.tools.replay import core_factory, load_recording

    config = load_config("config/team302-2024-advanced.toml")
    loaded = load_recording(REAL_LOG, config)
    factory = core_factory(config)
    result = loaded.replay.run(factory, keep_telemetry=True)
    assert all(
        math.isfinite(x) for frame in result.telemetry for v in frame
        for x in (v.value if isinstance(v.value, tuple) else (v.value,)) if isinstance(x, float)
    )
    # No IMU in this log: ADVANCED has nothing beyond the wheels and health says what runs.
    core = factory()
    for frame in loaded.replay.frames[:50]:
        core.update(frame.sample)
    assert core.health(loaded.replay.frames[49].sample.timestamp_s).profile == "BALANCED"
