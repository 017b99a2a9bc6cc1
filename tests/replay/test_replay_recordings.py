"""Replaying recordings: bit-identical outputs, the real team 302 log end to end, the CLI."""

from __future__ import annotations

import math

import pytest
from wpiutil.log import DataLogReader

from physics_core.config import default_config, load_config
from physics_core.tools import cli
from physics_core.tools.replay import core_factory, load_recording

from recordings.sim_log import write_sim_log
from shared_data import TEAM302_WPILOG

REAL_LOG = str(TEAM302_WPILOG)
TEAM302 = "config/team302-2024.toml"


def _all_finite(value) -> bool:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return math.isfinite(value)
    if isinstance(value, (tuple, list)):
        return all(_all_finite(v) for v in value)
    return True


@pytest.fixture(scope="module")
def real_replay():
    config = load_config(TEAM302)
    loaded = load_recording(REAL_LOG, config)
    return config, loaded, loaded.replay.run(core_factory(config), keep_telemetry=True)


def test_the_same_recording_replayed_twice_gives_bit_identical_outputs_every_frame(tmp_path):
    path = write_sim_log(tmp_path / "sim.wpilog", loops=150)
    config = default_config()
    first = load_recording(path, config)
    second = load_recording(path, config)
    a = first.replay.run(core_factory(config), keep_telemetry=True)
    b = second.replay.run(core_factory(config), keep_telemetry=True)
    assert len(a.telemetry) == 150 and len(a.telemetry) == len(b.telemetry)
    for frame_a, frame_b in zip(a.telemetry, b.telemetry):
        assert len(frame_a) == len(frame_b)
        for value_a, value_b in zip(frame_a, frame_b):
            # repr compares floats bit for bit (and would tell 0.0 from -0.0)
            assert (value_a.suffix, value_a.nt_type, repr(value_a.value)) == (
                value_b.suffix, value_b.nt_type, repr(value_b.value))
    assert a.collisions >= 1  # the recorded hit is seen


def test_the_real_team302_log_replays_end_to_end_without_nan(real_replay):
    config, loaded, result = real_replay
    assert result.sample_count > 3000
    assert all(_all_finite(v.value) for frame in result.telemetry for v in frame)
    assert all(math.isfinite(s.quality.confidence) for s in result.states)
    assert "module states" in loaded.missing
    assert "back-left module" in loaded.missing["module states"]
    assert result.degraded_inputs == ("module states",)
    assert result.health_status == "degraded - missing module states"
    assert result.describe().startswith(f"{result.sample_count} samples: peak slip ")
    # The Limelight's fixes keep the confidence up; without them it decays.
    assert result.mean_confidence() > 0.9


def test_the_real_log_replayed_twice_is_identical(real_replay):
    config, loaded, result = real_replay
    again = loaded.replay.run(core_factory(config), keep_telemetry=True)
    assert [[repr(v) for v in f] for f in again.telemetry] == [[repr(v) for v in f] for f in result.telemetry]


def test_replay_cli_prints_the_summary_the_comparison_and_writes_outputs(tmp_path, capsys):
    out = tmp_path / "replayed.wpilog"
    code = cli.main(["replay", REAL_LOG, "--config", TEAM302, "--without", "vision", "--out", str(out)])
    printed = capsys.readouterr().out
    assert code == 0
    assert "degraded input module states: back-left module (/Chassis/ActualBackLeftModuleState)" in printed
    assert "health at the end: degraded - missing module states" in printed
    assert "with vs without vision: peak slip 0.00 vs 0.00; 0 vs 0 collision(s); mean confidence" in printed
    confidence = [r for r in DataLogReader(str(out)) if not r.isControl()]
    names = {}
    for record in DataLogReader(str(out)):
        if record.isStart():
            names[record.getStartData().name] = record.getStartData().type
    assert names["NT:/Catalyst/Physics/Quality/Confidence"] == "double"
    assert names["NT:/Catalyst/Physics/Pose"] == "struct:Pose2d"
    assert len(confidence) > 3000


def test_replay_cli_compares_two_configs(tmp_path, capsys):
    path = write_sim_log(tmp_path / "sim.wpilog", loops=120)
    other = tmp_path / "minimal.toml"
    other.write_text('[core]\nprofile = "MINIMAL"\n[[vision]]\nname = "front"\n')
    mine = tmp_path / "mine.toml"
    mine.write_text('[[vision]]\nname = "front"\n')
    code = cli.main(["replay", str(path), "--config", str(mine), "--vs", str(other), "--without", "accelerometer"])
    printed = capsys.readouterr().out
    assert code == 0
    assert "120 samples: peak slip" in printed
    comparison = [line for line in printed.splitlines() if line.startswith("peak slip ")]
    assert len(comparison) == 1 and " collision(s); mean confidence " in comparison[0]
    assert "with vs without accelerometer: peak slip" in printed


def test_replay_cli_says_what_is_wrong_with_a_bad_file(tmp_path, capsys):
    junk = tmp_path / "junk.wpilog"
    junk.write_bytes(b"not a log")
    assert cli.main(["replay", str(junk)]) == 2
    assert str(junk) in capsys.readouterr().err
    empty = tmp_path / "empty.wpilog"
    from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder

    with WpilogRecorder(empty) as log:
        log.append_double("NT:/Other", 1, 1.0)
    assert cli.main(["replay", str(empty)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err  # one line, not one per configured input
    assert err.startswith(f"{empty}: no drivetrain samples to replay: no entry for pose (/Catalyst/Swerve/Pose) "
                          "or chassis speeds (/Catalyst/Swerve/ChassisSpeeds);")
    assert "--list-entries" in err and "accelerometer" not in err


def test_replay_cli_names_only_the_drivetrain_input_that_is_absent(tmp_path, capsys):
    from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder

    only_pose = tmp_path / "only_pose.wpilog"
    with WpilogRecorder(only_pose) as log:
        for i in range(5):
            log.append_struct("NT:/Catalyst/Swerve/Pose", 1_000_000 + 20_000 * i, "struct:Pose2d", (0.0, 0.0, 0.0))
    assert cli.main(["replay", str(only_pose)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert "no entry for chassis speeds (/Catalyst/Swerve/ChassisSpeeds);" in err
    assert "pose (/Catalyst/Swerve/Pose)" not in err


def test_replay_cli_says_why_every_sample_was_dropped_when_both_entries_are_there(tmp_path, capsys):
    from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder

    wrong_type = tmp_path / "wrong_type.wpilog"
    with WpilogRecorder(wrong_type) as log:
        for i in range(5):
            t = 1_000_000 + 20_000 * i
            log.append_double_array("NT:/Catalyst/Swerve/Pose", t, [0.0, 0.0, 0.0])
            log.append_double_array("NT:/Catalyst/Swerve/ChassisSpeeds", t, [0.0, 0.0, 0.0])
    assert cli.main(["replay", str(wrong_type)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith(f"{wrong_type}: no drivetrain samples to replay: the pose and chassis speeds entries are there")
    assert "first: pose: wrong NT type: expected struct:Pose2d, got double[]" in err


def test_bad_values_in_a_recording_are_dropped_and_named_never_replayed_as_nan(tmp_path, capsys):
    from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder

    path = tmp_path / "bad.wpilog"
    nan = float("nan")
    with WpilogRecorder(path) as log:
        for i in range(60):
            t = 1_000_000 + 20_000 * i
            pose = (0.04 * i, 0.0, 0.0) if i != 20 else (nan, 0.0, 0.0)
            log.append_struct("NT:/Catalyst/Swerve/Pose", t, "struct:Pose2d", pose)
            speeds = b"\x00" * 8 if i == 30 else (2.0, 0.0, 0.0)
            log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t + 100, "struct:ChassisSpeeds", speeds)
            modules = [(2.0, 0.0)] * (3 if 40 <= i < 45 else 4)
            log.append_struct("NT:/Catalyst/Swerve/ModuleStates", t + 200, "struct:SwerveModuleState[]", modules)
            accel = (float("inf"), 0.0) if i == 50 else (0.0, 0.0)
            log.append_struct("NT:/Catalyst/IMU/Acceleration", t + 300, "struct:Translation2d", accel)
            log.append_double("NT:/Catalyst/IMU/YawRate", t + 400 if i != 10 else t - 500_000, 0.0)
    out = tmp_path / "out.wpilog"
    assert cli.main(["replay", str(path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "value(s) dropped while assembling" in printed
    entries = {}
    for record in DataLogReader(str(out)):
        if record.isStart():
            entries[record.getStartData().entry] = record.getStartData().type
            continue
        if record.isControl():
            continue
        kind = entries[record.getEntry()]
        if kind == "double":
            assert math.isfinite(record.getDouble())
        elif kind == "double[]":
            assert all(math.isfinite(v) for v in record.getDoubleArray())


def test_replay_lists_a_recordings_entries_to_map_them(capsys):
    assert cli.main(["replay", REAL_LOG, "--list-entries"]) == 0
    lines = capsys.readouterr().out.splitlines()
    pose = next(line for line in lines if line.startswith("/Chassis/Pose "))
    assert pose.split() == ["/Chassis/Pose", "struct:Pose2d", "3212"]
