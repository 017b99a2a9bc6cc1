"""Reading the logs teams have: AdvantageKit names and units, entries named outright, match logs'
enabled stretches, CSV headers as teams write them, position optional. Real .wpilog files written
with our writer, the real Team 302 log, seeded plants."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from physics_core.adapters.recordings.mechanism_entries import parse_signal_name, velocity_unit
from physics_core.adapters.recordings.mechanism_log import (
    RecordingError,
    list_mechanisms,
    load_mechanism_recording,
)
from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder
from physics_core.tools.cli import main
from shared_data import TEAM302_WPILOG

KS, KV, KA = 0.2, 0.02, 0.004  # a flywheel, V per rad/s


@pytest.mark.parametrize(
    "entry, mechanism, signal, recorded, factor",
    [
        ("/Flywheel/VelocityRadPerSec", "Flywheel", "velocity", "rad/s", 1.0),
        ("/Shooter/Top/VelocityRPM", "Shooter/Top", "velocity", "rpm", 2 * math.pi / 60),
        ("/Elevator/PositionMeters", "Elevator", "position", "m", 1.0),
        ("/Arm/PositionRotations", "Arm", "position", "rot", 2 * math.pi),
        ("/Arm/PositionDeg", "Arm", "position", "deg", math.pi / 180),
        ("/Drive/Module2/DriveVelocityRadPerSec", "Drive/Module2/Drive", "velocity", "rad/s", 1.0),
        ("/Drive/LeftVelocityMetersPerSec", "Drive/Left", "velocity", "m/s", 1.0),
        ("/Elevator/Velocity", "Elevator", "velocity", None, None),
    ],
)
def test_entry_names_give_the_mechanism_signal_and_unit(entry, mechanism, signal, recorded, factor):
    parsed = parse_signal_name(entry)
    assert (parsed.mechanism, parsed.signal) == (mechanism, signal)
    if recorded is None:
        assert parsed.unit is None
    else:
        assert parsed.unit.recorded == recorded and parsed.unit.factor == pytest.approx(factor)


@pytest.mark.parametrize("entry", ["/Power/BatteryVoltage", "/SystemStats/BatteryVoltage", "/Chassis/Pose",
                                   "/NoteManager/ActualTopWheelSpeedRevPerSec"])
def test_names_that_are_no_signal_are_not_taken(entry):
    assert parse_signal_name(entry) is None


def test_current_prefers_plain_then_supply_then_stator(tmp_path):
    path = tmp_path / "currents.wpilog"
    with WpilogRecorder(path) as log:
        for k in range(10):
            t = 20_000 * k
            for leaf, value in (("AppliedVolts", 1.0), ("VelocityRadPerSec", 2.0), ("StatorCurrentAmps", 30.0),
                                ("SupplyCurrentAmps", 10.0)):
                log.append_double(f"/RealOutputs/Roller/{leaf}", t, value)
    rec = load_mechanism_recording(path)
    assert rec.entries["current"] == "/Roller/SupplyCurrentAmps" and rec.current_a[0] == 10.0
    assert rec.position is None and rec.units == "rad"


def _flywheel(t_s: np.ndarray, enabled: np.ndarray, rng: np.random.Generator):
    """A flywheel under speed control while enabled; spun by hand (no voltage) while disabled."""
    n = t_s.size
    volts, speed = np.zeros(n), np.zeros(n)
    v = 0.0
    dt = float(t_s[1] - t_s[0])
    decay = math.exp(-dt * KV / KA)
    targets = (150.0, 300.0, 0.0, 220.0, 380.0, 100.0)
    for k in range(n):
        target = targets[int(t_s[k] // 2.5) % len(targets)]
        if enabled[k]:
            u = KS * math.copysign(1.0, target) * (target != 0.0) + KV * target + 0.05 * (target - v)
            push = u = float(np.clip(u, -12.0, 12.0))
        else:
            u = 0.0
            push = 5.0 if (t_s[k] % 6.0) < 1.0 else 0.0  # a hand spins it, as volts of torque
        volts[k] = u
        speed[k] = v + 0.5 * rng.standard_normal()
        if v == 0.0 and abs(push) <= KS:
            continue
        direction = math.copysign(1.0, v) if v != 0.0 else math.copysign(1.0, push)
        v_inf = (push - KS * direction) / KV
        v_new = v_inf + (v - v_inf) * decay
        v = 0.0 if v != 0.0 and v_new * v < 0.0 else v_new
    return volts, speed


@pytest.fixture(scope="module")
def practice_flywheel(tmp_path_factory):
    """DataLogManager-style: our entry names under NT:, DS:enabled logged only when it changes."""
    path = tmp_path_factory.mktemp("flywheel") / "practice.wpilog"
    t_s = np.arange(0.0, 90.0, 0.02)
    enabled = ((t_s > 5.0) & (t_s < 40.0)) | ((t_s > 55.0) & (t_s < 85.0))
    volts, speed = _flywheel(t_s, enabled, np.random.default_rng(4))
    with WpilogRecorder(path) as log:
        last = None
        for k, t in enumerate(t_s):
            stamp = int(round(t * 1e6))
            if enabled[k] != last:
                log.append_boolean("DS:enabled", stamp, bool(enabled[k]))
                last = enabled[k]
            log.append_double("NT:/Catalyst/Flywheel/Voltage", stamp, volts[k])
            log.append_double("NT:/Catalyst/Flywheel/Velocity", stamp + 100, speed[k])
    return path


def test_a_practice_log_keeps_only_its_enabled_stretches(practice_flywheel):
    rec = load_mechanism_recording(practice_flywheel, angle_units="rad")
    assert rec.units == "rad" and rec.position is None
    assert len(rec.segments) >= 2
    for name, start, stop in rec.segments:
        t = rec.time_s[start:stop]
        assert name.startswith("enabled ")
        assert all((5.0 < x < 40.0) or (55.0 < x < 85.0) for x in (t[0], t[-1])), name
        assert np.all(np.diff(t) > 0)
    everything = load_mechanism_recording(practice_flywheel, angle_units="rad", all_rows=True)
    assert everything.segments == (("all", 0, len(everything)),) and len(everything) > len(rec)


def test_identify_fits_the_enabled_stretches_and_not_the_hand_spins(practice_flywheel, tmp_path, capsys):
    out = tmp_path / "fit.json"
    assert main(["identify", str(practice_flywheel), "--angle-units", "rad", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["units"] == "rad" and doc["gain_units"]["kV"] == "V/(rad/s)"
    assert doc["kV"] == pytest.approx(KV, rel=0.05) and doc["kS"] == pytest.approx(KS, abs=0.15)
    assert "V/(rad/s)" in capsys.readouterr().out
    # Every row, the hand spins too: the fitted gains no longer re-run the recording.
    code = main(["identify", str(practice_flywheel), "--angle-units", "rad", "--all-rows", "--json", str(out)])
    assert code in (0, 1)
    spoiled = json.loads(out.read_text())
    assert spoiled["rmse_velocity"] is None or spoiled["rmse_velocity"] > 3.0 * doc["rmse_velocity"]


def test_mismatch_on_the_enabled_stretches_finds_nothing_missing(practice_flywheel, capsys):
    code = main(["mismatch", "--real", str(practice_flywheel), "--baseline", f"kS={KS},kV={KV},kA={KA}",
                 "--angle-units", "rad", "--json", "-"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["findings"] == [], doc["findings"]
    assert doc["baseline"]["heldout_rmse"] < 2.0  # rad/s, about the sensor's noise
    # Every row: the hand spins look like physics the model lacks.
    main(["mismatch", "--real", str(practice_flywheel), "--baseline", f"kS={KS},kV={KV},kA={KA}",
          "--angle-units", "rad", "--all-rows", "--json", "-"])
    assert json.loads(capsys.readouterr().out)["baseline"]["heldout_rmse"] > 10.0


def test_unnamed_units_are_said_to_be_unknown(practice_flywheel, capsys):
    assert main(["identify", str(practice_flywheel)]) == 0
    out = capsys.readouterr().out
    assert "do not name their unit" in out and "--angle-units" in out


def test_entries_named_outright_with_their_units_from_the_name(tmp_path, capsys):
    path = tmp_path / "odd.wpilog"
    rng = np.random.default_rng(2)
    t_s = np.arange(0.0, 30.0, 0.02)
    enabled = np.ones(t_s.size, dtype=bool)
    volts, speed = _flywheel(t_s, enabled, rng)
    with WpilogRecorder(path) as log:
        for k, t in enumerate(t_s):
            stamp = int(round(t * 1e6))
            log.append_double("/Shooter/MotorVolts", stamp, volts[k])
            log.append_double("/Shooter/WheelSpeedRPM", stamp, speed[k] * 60.0 / (2.0 * math.pi))
    with pytest.raises(RecordingError, match="holds no mechanism"):
        load_mechanism_recording(path)
    code = main(["identify", str(path), "--voltage-entry", "/Shooter/MotorVolts",
                 "--velocity-entry", "/Shooter/WheelSpeedRPM", "--json", str(tmp_path / "fit.json")])
    assert code == 0, capsys.readouterr().err
    doc = json.loads((tmp_path / "fit.json").read_text())
    assert doc["units"] == "rad" and doc["kV"] == pytest.approx(KV, rel=0.05)
    assert main(["identify", str(path), "--voltage-entry", "/Shooter/Nope", "--velocity-entry",
                 "/Shooter/WheelSpeedRPM"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--voltage-entry /Shooter/Nope: no such numeric entry" in err and "\n" not in err


def test_a_csv_as_a_team_saved_it_needs_no_position(tmp_path, capsys):
    rng = np.random.default_rng(5)
    t_s = np.arange(0.0, 30.0, 0.02)
    volts, speed = _flywheel(t_s, np.ones(t_s.size, dtype=bool), rng)
    path = tmp_path / "shooter.csv"
    lines = ['"Time (s)","Input voltage (V)","Angular velocity (rad/s)"']
    lines += [f"{t:.3f},{u:.5f},{v:.4f}" for t, u, v in zip(t_s, volts, speed)]
    path.write_text("\n".join(lines) + "\n")
    rec = load_mechanism_recording(path)
    assert rec.units == "rad" and rec.position is None
    assert rec.entries == {"time": "Time (s)", "voltage": "Input voltage (V)", "velocity": "Angular velocity (rad/s)"}
    assert main(["identify", str(path), "--json", str(tmp_path / "fit.json")]) == 0
    assert json.loads((tmp_path / "fit.json").read_text())["kV"] == pytest.approx(KV, rel=0.05)
    code = main(["mismatch", "--real", str(path), "--baseline", f"kS={KS},kV={KV},kA={KA}"])
    assert code == 0
    out = capsys.readouterr().out
    assert "rad/s" in out and "units/s" not in out
    rpm = tmp_path / "rpm.csv"
    rpm.write_text("timestamp_ms,applied volts,velocity_rpm\n0,1,600\n20,1,660\n")
    rec = load_mechanism_recording(rpm)
    assert rec.time_s[1] == pytest.approx(0.02) and rec.velocity[0] == pytest.approx(600 * 2 * math.pi / 60)


def test_an_arm_without_position_is_refused_in_one_line(tmp_path, capsys):
    path = tmp_path / "arm.csv"
    path.write_text("time,voltage,velocity\n" + "".join(f"{0.02 * i:.2f},1,0.5\n" for i in range(50)))
    assert main(["mismatch", "--real", str(path), "--kind", "arm", "--baseline", "kV=1,kA=0.1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "has no position" in err and "\n" not in err
    assert main(["identify", str(path), "--kind", "arm"]) == 2
    assert "has no position" in capsys.readouterr().err


def test_the_real_team302_log_holds_no_mechanism_and_says_what_it_has(capsys):
    contents = list_mechanisms(TEAM302_WPILOG)
    assert contents.mechanisms == () and contents.enabled_entry == "/DS:enabled"
    assert main(["mismatch", "--list-mechanisms", str(TEAM302_WPILOG)]) == 0
    out = capsys.readouterr().out
    assert "0 mechanisms to analyse" in out and "enabled: /DS:enabled" in out


def test_velocity_unit_words():
    assert velocity_unit("rad/s").factor == 1.0
    assert velocity_unit("RPM").recorded == "rpm"
    assert velocity_unit("m/s").si_unit == "m"
    assert velocity_unit("deg/s").factor == pytest.approx(math.pi / 180)
    assert velocity_unit("furlongs") is None


def test_list_mechanisms_on_a_sysid_file_and_a_csv(tmp_path, capsys):
    from shared_data import TEAM581_SYSID

    assert main(["mismatch", "--list-mechanisms", str(TEAM581_SYSID)]) == 0
    out = capsys.readouterr().out
    assert "Drivetrain left (5992 rows in 4 runs; analysed in rad and rad/s)" in out and "Drivetrain right" in out
    path = tmp_path / "shooter.csv"
    path.write_text('"Time (s)","Input voltage (V)","Velocity (RPM)"\n0,1,600\n0.02,1,660\n')
    assert main(["mismatch", "--list-mechanisms", str(path)]) == 0
    out = capsys.readouterr().out
    assert "analysed in rad and rad/s" in out and "velocity 'Velocity (RPM)'" in out and "position (none)" in out


@pytest.mark.parametrize(
    "text, recorded",
    [("rad", "rad"), ("position_m", "m"), ("Rotations", "rot"), ("°", "deg"), ("PositionMeters", "m"),
     ("AngleRad", "rad"), ("position", None), ("x", None)],
)
def test_position_unit_words(text, recorded):
    from physics_core.adapters.recordings.mechanism_entries import position_unit

    unit = position_unit(text)
    assert (unit.recorded if unit else None) == recorded


def test_a_simulation_in_other_units_than_the_real_recording_is_refused(tmp_path, capsys):
    rng = np.random.default_rng(6)
    t_s = np.arange(0.0, 20.0, 0.02)
    volts, speed = _flywheel(t_s, np.ones(t_s.size, dtype=bool), rng)
    rows = "".join(f"{t:.3f},{u:.5f},{v:.4f}\n" for t, u, v in zip(t_s, volts, speed))
    (tmp_path / "sim.csv").write_text("time,voltage,velocity\n" + rows)
    (tmp_path / "real.csv").write_text("time (s),voltage (V),velocity (rad/s)\n" + rows)
    code = main(["mismatch", "--sim", str(tmp_path / "sim.csv"), "--real", str(tmp_path / "real.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 1 and "is in units but the real one in rad" in err and "\n" not in err
    code = main(["mismatch", "--sim", str(tmp_path / "sim.csv"), "--real", str(tmp_path / "real.csv"),
                 "--angle-units", "rad", "--json", "-"])
    assert code == 0 and json.loads(capsys.readouterr().out)["findings"] == []
