"""PhysicsValidator: the scenarios pass on several robots and seeds, the report keeps its format."""

from __future__ import annotations

import json
import re

import pytest

from physics_core.config import default_config
from physics_core.models.robot import RobotModel
from physics_core.simulation.validator import REFERENCE_FIGURES, PhysicsValidator
from physics_core.tools import cli

REFERENCE_ROBOT = RobotModel(55.0, 0.7, 0.7, 0.0508, 0.22, 1.0)
SQUARE_035 = ((0.35, 0.35), (0.35, -0.35), (-0.35, 0.35), (-0.35, -0.35))
HARD_LAUNCH = "A hard launch from rest is not a collision"
VELOCITY_CONTROLLED = "BALANCED on velocity-controlled wheels"

ROBOTS = {
    "reference": (REFERENCE_ROBOT, SQUARE_035),
    "example": (default_config().robot_model(), default_config().drivetrain.module_positions_m),
    "tall": (RobotModel(62.0, 0.7, 0.7, 0.0508, 0.55, 1.0), SQUARE_035),
    "long and narrow": (
        RobotModel(50.0, 0.5, 0.9, 0.0508, 0.20, 1.0),
        ((0.45, 0.25), (0.45, -0.25), (-0.45, 0.25), (-0.45, -0.25)),
    ),
    "light": (RobotModel(32.0, 0.6, 0.6, 0.0508, 0.16, 1.1), ((0.3, 0.3), (0.3, -0.3), (-0.3, 0.3), (-0.3, -0.3))),
}


@pytest.fixture(scope="module")
def default_report():
    return PhysicsValidator(REFERENCE_ROBOT, SQUARE_035).run_all()


def test_every_scenario_passes_on_the_reference_robot_with_the_default_seed(default_report):
    assert default_report.all_passed, default_report.describe()
    assert len(default_report.judged) == 14
    assert default_report.passed_count == 14


def test_the_figures_match_or_beat_the_references(default_report):
    r = default_report.result
    assert r("Fused velocity beats encoders during slip").metrics["improvement"] > 0.4106
    assert r("Impacts are reported once, promptly").metrics["detection latency (s)"] == pytest.approx(0.04)
    prediction = r("Release-state prediction beats aiming from the present").metrics
    assert prediction["predicted mean error (m)"] <= 0.0134
    assert prediction["naive mean error (m)"] == pytest.approx(0.3553, abs=1e-4)
    assert r("Clean driving reports no slip").metrics["false-positive rate"] == 0.0


def test_the_report_keeps_the_reference_format(default_report):
    lines = default_report.describe().splitlines()
    assert lines[0] == "Physics Core simulation validation: 14/14 passed"
    first = re.fullmatch(
        r"  PASS  Fused velocity beats encoders during slip - (\d+)% less velocity error than the wheels alone",
        lines[1],
    )
    assert first is not None, lines[1]
    assert int(first.group(1)) >= 48  # the reference's doc figure for this seed, matched or beaten
    assert lines[2].startswith("        fused RMS error (m/s)            ")
    assert len(lines[2].split()[-1].split(".")[1]) == 4
    assert "        reference                        48% (seeds 0-199: 41.1-51.7%, mean 45.8%)" in lines
    assert any(line.startswith("  INFO  BALANCED on velocity-controlled wheels - ") for line in lines)
    assert lines[-3] == ""
    assert lines[-2].startswith("This validates the estimator")
    names = [res.name for res in default_report.results]
    assert names[:9] == list(REFERENCE_FIGURES)[:9]


def test_the_validation_is_deterministic(default_report):
    again = PhysicsValidator(REFERENCE_ROBOT, SQUARE_035).run_all()
    assert [(r.passed, r.metrics) for r in again.results] == [(r.passed, r.metrics) for r in default_report.results]


@pytest.mark.parametrize("robot", ["reference", "example", "tall", "long and narrow", "light"])
@pytest.mark.parametrize("seed", [1, 7])
def test_other_robots_and_seeds_pass(robot, seed):
    model, modules = ROBOTS[robot]
    report = PhysicsValidator(model, modules, seed=seed).run_all()
    assert report.all_passed, report.describe()


def test_a_hard_launch_on_the_example_robot_is_not_a_collision():
    config = default_config()
    result = PhysicsValidator.from_config(config, seed=0).hard_launch_is_not_a_collision()
    assert result.passed, result.detail


def test_the_velocity_controlled_wheels_are_reported_not_judged(default_report):
    result = default_report.result(VELOCITY_CONTROLLED)
    assert result.informational
    assert 0.0 < result.metrics["improvement"] < 1.0
    assert result.metrics["encoder-only RMS error (m/s)"] > 1.0


def test_a_profile_without_slip_scoring_fails_the_slip_scenario():
    report = PhysicsValidator(REFERENCE_ROBOT, SQUARE_035, profile="MINIMAL").run_reference()
    assert not report.all_passed
    assert "Differential slip is detected on the right module" in {r.name for r in report.failures}


def test_validate_cli_json_and_exit_codes(tmp_path, capsys):
    config = tmp_path / "robot.toml"
    config.write_text(
        "[robot]\nmass_kg = 55.0\nfootprint_m = [0.7, 0.7]\ncom_height_m = 0.22\nfriction_coefficient = 1.0\n"
    )
    assert cli.main(["validate", "--config", str(config), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["all_passed"] is True and doc["profile"] == "BALANCED" and doc["seed"] == 20260805
    first = doc["scenarios"][0]
    assert set(first) >= {"name", "passed", "detail", "metrics"}
    assert first["metrics"]["improvement"] > 0.3
    assert cli.main(["validate", "--config", str(config), "--profile", "minimal"]) == 1
    assert "FAIL  Differential slip" in capsys.readouterr().out
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot]\nmass_kg = -3\n")
    assert cli.main(["validate", "--config", str(bad)]) == 2
    assert "robot.mass_kg: must be a positive number, got -3" in capsys.readouterr().err
