"""An AdvantageKit-format swerve match log (written with our writer) analysed end to end, no mapping flags.

A 150 s match at 50 Hz: auto and teleop enabled, the robot still and disabled around them, rests
while enabled; every module's drive motor follows trapezoidal speed profiles in closed loop. In the
real log module 2 has 0.3 V more friction than the simulation (and the other three) have.
"""

from __future__ import annotations

import json
import re

import pytest

from physics_core.tools.cli import main

from ._practice import practice


@pytest.fixture(scope="module")
def match_logs(tmp_path_factory):
    plants = [practice.SIM_MODULE] * practice.MODULES
    plants[2] = practice.DrivePlant(kS=practice.SIM_MODULE.kS + 0.3)
    return practice.swerve_pair(tmp_path_factory.mktemp("match"), plants, 150.0, seed=3, match=True)


@pytest.fixture(scope="module")
def control_logs(tmp_path_factory):
    plants = [practice.SIM_MODULE] * practice.MODULES
    return practice.swerve_pair(tmp_path_factory.mktemp("control"), plants, 150.0, seed=11, match=True)


def test_swerve_sim_against_real_names_module_2_and_its_friction(match_logs, capsys, tmp_path):
    sim, real = match_logs
    out = tmp_path / "swerve.json"
    assert main(["mismatch", "--swerve", "--sim", str(sim), "--real", str(real), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Module2 differs: friction 0.3" in text, text
    assert "rad/s" in text and "units/s" not in text
    doc = json.loads(out.read_text())
    assert [m["mechanism"] for m in doc["modules"]] == ["Module0", "Module1", "Module2", "Module3"]
    summary = {row["module"]: row for row in doc["summary"]}
    assert [name for name, row in summary.items() if row["differs"]] == ["Module2"]
    assert summary["Module2"]["description"].startswith("friction 0.3")
    module2 = doc["modules"][2]
    friction = [f for f in module2["findings"] if f["effect"] == "coulomb_friction"]
    assert friction and friction[0]["parameters"]["kS"] == pytest.approx(0.3, rel=0.15)
    for other in (0, 1, 3):  # the same physics as the simulation: nothing to find
        assert doc["modules"][other]["findings"] == [], doc["modules"][other]["findings"]


def test_swerve_real_log_against_a_baseline_names_module_2(match_logs, capsys):
    _sim, real = match_logs
    code = main(["mismatch", "--swerve", "--baseline", "kS=0.1,kV=0.125,kA=0.01", "--real", str(real), "--json", "-"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    differing = [row for row in doc["summary"] if row["differs"]]
    assert [row["module"] for row in differing] == ["Module2"]
    assert "friction 0.3" in differing[0]["description"]


def test_swerve_control_with_nothing_missing_names_no_module(control_logs, capsys):
    sim, real = control_logs
    assert main(["mismatch", "--swerve", "--sim", str(sim), "--real", str(real), "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert not any(row["differs"] for row in doc["summary"]), doc["summary"]
    assert all(m["findings"] == [] for m in doc["modules"])


def test_one_module_by_its_short_name_is_its_drive_motor_in_rad(match_logs, capsys):
    sim, real = match_logs
    assert main(["mismatch", "--sim", str(sim), "--real", str(real), "--mechanism", "Module2"]) == 0
    text = capsys.readouterr().out
    found = re.search(r"coulomb_friction: .* kS = ([0-9.]+) V", text)
    assert found and float(found.group(1)) == pytest.approx(0.3, rel=0.05), text
    assert "rad/s" in text and "units" not in text


def test_list_mechanisms_shows_modules_entries_and_units(match_logs, capsys):
    _sim, real = match_logs
    assert main(["mismatch", "--list-mechanisms", str(real)]) == 0
    text = capsys.readouterr().out
    for i in range(4):
        assert f"Drive/Module{i}/Drive (7500 rows, swerve module Module{i} of Drive; analysed in rad and rad/s)" in text
        assert f"velocity /Drive/Module{i}/DriveVelocityRadPerSec  [rad/s]" in text
        assert f"current  /Drive/Module{i}/DriveCurrentAmps  [A]" in text
        assert f"Drive/Module{i}/Turn (" in text  # the turn motors are mechanisms too, not modules
    assert "enabled: /DriverStation/Enabled, 143.0 s" in text


def test_swerve_on_a_log_without_modules_is_one_line_exit_2(tmp_path, capsys):
    from shared_data import TEAM302_WPILOG

    assert main(["mismatch", "--swerve", "--baseline", "kV=0.125,kA=0.01", "--real", str(TEAM302_WPILOG)]) == 2
    err = capsys.readouterr().err.strip()
    assert "holds no swerve drive" in err and "\n" not in err


@pytest.mark.parametrize(
    "seed, module, plant, words",
    [
        (7, 0, {"kS": 0.3}, "friction 0.20 V above the other three"),
        (8, 3, {"gain": 0.96}, "velocity reads 4.0% low against the other three"),
        (9, 1, {"kA": 0.013}, "inertia (kA) 30% above the other three"),
    ],
)
def test_other_modules_and_other_differences_are_named(tmp_path, capsys, seed, module, plant, words):
    plants = [practice.SIM_MODULE] * practice.MODULES
    plants[module] = practice.DrivePlant(**plant)
    sim, real = practice.swerve_pair(tmp_path, plants, 150.0, seed=seed, match=True)
    assert main(["mismatch", "--swerve", "--sim", str(sim), "--real", str(real), "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    differing = {row["module"]: row["description"] for row in doc["summary"] if row["differs"]}
    assert list(differing) == [f"Module{module}"], differing
    assert differing[f"Module{module}"].startswith(words)


def test_the_match_is_read_as_its_enabled_driving_with_rests_cut(match_logs):
    import numpy as np

    from physics_core.adapters.recordings.mechanism_log import REST_MIN_S, REST_PAD_S, load_swerve_recordings

    modules = load_swerve_recordings(match_logs[1])
    rec = modules["Module0"]
    assert rec.units == "rad" and rec.entries["velocity"] == "/Drive/Module0/DriveVelocityRadPerSec"
    everything = load_swerve_recordings(match_logs[1], all_rows=True)["Module0"]
    assert len(everything) == 7500 and len(rec) < 0.9 * 7143  # 143 s enabled, rests cut
    for _name, start, stop in rec.segments:
        t = rec.time_s[start:stop]
        assert (3.0 <= t[0] and t[-1] < 18.0) or (21.0 <= t[0] and t[-1] < 156.0)  # auto or teleop
        still = (np.abs(rec.voltage_v[start:stop]) <= 0.1) & (np.abs(rec.velocity[start:stop]) <= 1.0)
        longest, run = 0, 0
        for flag in still.tolist():
            run = run + 1 if flag else 0
            longest = max(longest, run)
        assert longest * 0.02 <= REST_MIN_S + 2 * REST_PAD_S + 0.02


def test_two_modules_are_analysed_but_not_compared(match_logs, tmp_path, capsys):
    from wpiutil.log import DataLogReader

    from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder

    # The match log with modules 2 and 3 left out, copied record by record.
    names = {}
    two = tmp_path / "two.wpilog"
    with WpilogRecorder(two) as log:
        for record in DataLogReader(str(match_logs[1])):
            if record.isStart():
                start = record.getStartData()
                names[start.entry] = (start.name, start.type)
                continue
            if record.isControl():
                continue
            name, kind = names[record.getEntry()]
            if kind == "double" and "/Module2/" not in name and "/Module3/" not in name:
                log.append_double(name, record.getTimestamp(), record.getDouble())
            elif kind == "boolean":
                log.append_boolean(name, record.getTimestamp(), record.getBoolean())
    code = main(["mismatch", "--swerve", "--baseline", "kS=0.1,kV=0.125,kA=0.01", "--real", str(two)])
    assert code == 0
    out = capsys.readouterr().out
    assert "Module0" in out and "Module1" in out and "Module2" not in out
    assert "at least 3 are needed" in out
