"""Slip per swerve module, from the daemon's own ``Slip/ModuleScores`` (a ``double[]``): read element
by element, trended per module through the change-point test, and said as the daemon names a module.
The seeded event's drivetrain outputs come from running the real core over the drive samples."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from physics_core.adapters.recordings.mechanism_log import load_every_mechanism
from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder
from physics_core.tools.cli import main

from ._event import trend_event

RECORDINGS = 10
SECONDS = 20.0
SLIPS_FROM = 6


def test_a_double_array_named_element_wise_is_kept_per_element_and_a_current_array_still_summed(tmp_path):
    path = tmp_path / "FRC_20250320_080000.wpilog"
    with WpilogRecorder(path) as log:
        for k in range(10):
            t = k * 20000
            log.append_double_array("NT:/Catalyst/Physics/Slip/ModuleScores", t, [0.0, 0.1 * k, 0.5, 1.0])
            log.append_double_array("/Flywheel/CurrentAmps", t, [2.0, 3.0])
            log.append_double("/Flywheel/AppliedVolts", t, 1.0)
            log.append_double("/Flywheel/VelocityRadPerSec", t, 10.0 * k)
    _, series, _ = load_every_mechanism(path, ("/Flywheel/CurrentAmps",), None, ("/Physics/Slip/ModuleScores",))
    assert sorted(n for n in series if n.startswith("/Physics/Slip/ModuleScores")) == [
        f"/Physics/Slip/ModuleScores[{i}]" for i in range(4)]
    assert series["/Physics/Slip/ModuleScores[1]"][1].tolist() == pytest.approx([0.1 * k for k in range(10)])
    assert series["/Physics/Slip/ModuleScores[3]"][1].tolist() == [1.0] * 10
    assert "/Physics/Slip/ModuleScores" not in series  # never their sum
    assert series["/Flywheel/CurrentAmps"][1].tolist() == [5.0] * 10  # a current's motors are summed


@pytest.fixture(scope="module")
def slipping_event(tmp_path_factory):
    root = tmp_path_factory.mktemp("slip")
    plan = replace(trend_event.plan_event(RECORDINGS, seed=4, control=True), match_of=tuple(range(1, RECORDINGS + 1)))
    slipping = replace(plan, module_slip_at=SLIPS_FROM, slipping_module=1, module_slip_after_s=0.04)
    trend_event.write_event(root / "slips", slipping, SECONDS, seed=4, formats=("daemon",))
    trend_event.write_event(root / "control", plan, SECONDS, seed=4, formats=("daemon",))
    return root


def test_the_module_that_slips_more_is_found_from_its_match_and_named_as_the_daemon_names_it(slipping_event, capsys):
    assert main(["trend", str(slipping_event / "slips" / "daemon"), "--mechanism", "Drivetrain", "--json", "-"]) == 0
    result = json.loads(capsys.readouterr().out)
    (drive,) = result["mechanisms"]
    assert sorted(f for f in drive["series"] if f.startswith("slip_module")) == [f"slip_module{i}" for i in range(4)]
    steps = {c["figure"]: c for c in drive["changes"] if c["figure"].startswith("slip_module")}
    assert "slip_module1" in steps, drive["summary"]
    change = steps["slip_module1"]
    assert change["kind"] == "step" and change["recording"] == f"Q{SLIPS_FROM + 1}"
    assert change["effect"] == "traction_limit" and change["parameters"]["size"] > 0
    # the slipping wheel's own score rises most (the others are scored against chassis speeds it skews)
    assert max(steps.values(), key=lambda c: c["parameters"]["size"])["figure"] == "slip_module1"
    assert change["description"].startswith(f"Drivetrain: module 1 slips more: traction_limit +")
    assert f"from Q{SLIPS_FROM + 1} on (0 -> " in change["description"]  # a score of 0 reads 0, no percentage
    assert "%" not in change["description"]


def test_the_same_event_without_the_slip_flags_no_module(slipping_event, capsys):
    assert main(["trend", str(slipping_event / "control" / "daemon"), "--mechanism", "Drivetrain", "--json", "-"]) == 0
    (drive,) = json.loads(capsys.readouterr().out)["mechanisms"]
    assert "slip_module1" in drive["series"]
    assert drive["changes"] == [], drive["summary"]
