"""Reading and writing .wpilog: the writer against WPILib's own reader, the input mapping, bad files."""

from __future__ import annotations

import math

import pytest
from wpiutil.log import DataLogReader

from physics_core.adapters.recordings.errors import RecordingError
from physics_core.adapters.recordings.wpilog_reader import read_entries, read_inputs
from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder
from physics_core.adapters.events import Invalid
from physics_core.config import default_config, load_config, parse_config
from physics_core.core.telemetry import TelemetryValue
from physics_core.core.types import ChassisSpeeds, Pose2, Vector2

from recordings.sim_log import write_sim_log
from shared_data import TEAM302_WPILOG

REAL_LOG = str(TEAM302_WPILOG)
TEAM302 = "config/team302-2024.toml"


def read_back(path):
    entries, out = {}, []
    for record in DataLogReader(str(path)):
        if record.isStart():
            data = record.getStartData()
            entries[data.entry] = (data.name, data.type)
            continue
        if record.isControl():
            continue
        name, kind = entries[record.getEntry()]
        getter = {
            "double": record.getDouble, "int64": record.getInteger, "boolean": record.getBoolean,
            "string": record.getString, "double[]": record.getDoubleArray, "string[]": record.getStringArray,
        }.get(kind, lambda: bytes(record.getRaw()))
        out.append((record.getTimestamp(), name, kind, getter()))
    return out


def test_every_typed_append_reads_back_through_wpilibs_reader(tmp_path):
    path = tmp_path / "typed.wpilog"
    with WpilogRecorder(path) as log:
        log.append_double("NT:/a", 10, 1.5)
        log.append_int("NT:/b", 2**40, -3)
        log.append_boolean("NT:/c", 300, True)
        log.append_string("NT:/d", 301, "héllo")
        log.append_double_array("NT:/e", 302, [1.0, 2.0, 3.0])
        log.append_string_array("NT:/f", 303, ["x", "yz", ""])
        log.append_struct("NT:/p", 304, "struct:Pose2d", (1.0, 2.0, 3.0))
        log.append_struct("NT:/m", 305, "struct:SwerveModuleState[]", [(1.0, 0.5), (2.0, 0.25)])
        log.append_telemetry("NT:/Catalyst/Physics", 306, TelemetryValue("Slip/WorstModule", "int", 2))
    assert DataLogReader(str(path)).isValid()
    rows = read_back(path)
    values = {name: (t, kind, value) for t, name, kind, value in rows}
    assert values["NT:/a"] == (10, "double", 1.5)
    assert values["NT:/b"] == (2**40, "int64", -3)
    assert values["NT:/c"] == (300, "boolean", True)
    assert values["NT:/d"] == (301, "string", "héllo")
    assert values["NT:/e"] == (302, "double[]", [1.0, 2.0, 3.0])
    assert values["NT:/f"] == (303, "string[]", ["x", "yz", ""])
    assert values["NT:/p"][1] == "struct:Pose2d" and len(values["NT:/p"][2]) == 24
    assert values["NT:/Catalyst/Physics/Slip/WorstModule"][1:] == ("int64", 2)
    schemas = {name: value for _, name, kind, value in rows if kind == "structschema"}
    assert schemas["/.schema/struct:Pose2d"] == b"Translation2d translation;Rotation2d rotation"
    assert schemas["/.schema/struct:SwerveModuleState"] == b"double speed;Rotation2d angle"
    assert "/.schema/struct:Rotation2d" in schemas and "/.schema/struct:Translation2d" in schemas


def test_an_entry_keeps_its_type(tmp_path):
    with WpilogRecorder(tmp_path / "x.wpilog") as log:
        log.append_double("NT:/a", 1, 1.0)
        with pytest.raises(ValueError, match="entry 'NT:/a' was started as double, cannot append string"):
            log.append_string("NT:/a", 2, "no")


@pytest.mark.parametrize("prefix", ["NT:", "/RealOutputs", "/AdvantageKit/RealOutputs"])
def test_datalogmanager_and_advantagekit_entries_map_to_the_inputs(tmp_path, prefix):
    path = write_sim_log(tmp_path / "sim.wpilog", prefix=prefix, loops=40)
    config = parse_config({"vision": [{"name": "front"}]})
    recorded = read_inputs(path, config)
    keys = {e.key for e in recorded.events}
    assert keys == {"pose", "chassis_speeds", "module_states", "acceleration", "yaw_rate", "vision:front"}
    assert recorded.missing == {
        "battery voltage": "no entry for /Catalyst/Power/BatteryVoltage in the recording",
        "total current": "no entry for /Catalyst/Power/TotalCurrent in the recording",
    }
    first_pose = next(e for e in recorded.events if e.key == "pose")
    assert isinstance(first_pose.value, Pose2) and first_pose.timestamp_s == pytest.approx(10.02)
    accel = next(e for e in recorded.events if e.key == "acceleration")
    assert isinstance(accel.value, Vector2)


def test_renamed_inputs_follow_the_config(tmp_path):
    path = tmp_path / "renamed.wpilog"
    with WpilogRecorder(path) as log:
        log.append_struct("NT:/Drive/Pose", 20_000, "struct:Pose2d", (1.0, 2.0, 0.5))
        log.append_struct("NT:/Drive/Speeds", 20_100, "struct:ChassisSpeeds", (1.0, 0.0, 0.0))
        log.append_double("NT:/Gyro/Rate", 20_200, 0.25)
    config = parse_config({"inputs": {"pose": "/Drive/Pose", "chassis_speeds": "/Drive/Speeds",
                                      "yaw_rate": "/Gyro/Rate"}})
    recorded = read_inputs(path, config)
    assert [(e.key, e.value) for e in recorded.events] == [
        ("pose", Pose2(1.0, 2.0, 0.5)), ("chassis_speeds", ChassisSpeeds(1.0, 0.0, 0.0)), ("yaw_rate", 0.25)
    ]
    assert recorded.sources["yaw_rate"] == "NT:/Gyro/Rate"


def test_a_wrong_size_struct_and_a_wrong_type_arrive_as_invalid_not_as_an_exception(tmp_path):
    path = tmp_path / "bad.wpilog"
    with WpilogRecorder(path) as log:
        log.append_struct("NT:/Catalyst/Swerve/Pose", 20_000, "struct:Pose2d", b"\x00" * 16)
        log.append_string("NT:/Catalyst/IMU/YawRate", 20_100, "fast")
    recorded = read_inputs(path, default_config())
    reasons = {e.key: e.value for e in recorded.events}
    assert reasons["pose"] == Invalid("struct:Pose2d: expected 24 bytes, got 16")
    assert isinstance(reasons["yaw_rate"], Invalid) and "wrong NT type" in reasons["yaw_rate"].reason


def test_a_limelight_botpose_is_back_dated_by_its_latency(tmp_path):
    path = tmp_path / "ll.wpilog"
    with WpilogRecorder(path) as log:
        log.append_double_array("NT:/limelight-front/botpose_wpiblue", 1_000_000,
                                [3.0, 4.0, 0.0, 0.0, 0.0, 90.0, 59.0, 2.0])
        log.append_double_array("NT:/limelight-front/botpose_wpiblue", 1_020_000,
                                [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 40.0, 0.0])  # no tag: no pose
    config = parse_config({"vision": [{"name": "front", "kind": "limelight"}]})
    events = read_inputs(path, config).events
    assert len(events) == 1
    assert events[0].timestamp_s == pytest.approx(1.0 - 0.059)
    assert events[0].value == Pose2(3.0, 4.0, math.radians(90.0))


def test_files_that_are_not_recordings_give_one_line_naming_the_file(tmp_path):
    text = tmp_path / "notes.wpilog"
    text.write_text("hello")
    with pytest.raises(RecordingError) as error:
        read_inputs(text, default_config())
    assert str(error.value).startswith(str(text)) and "\n" not in str(error.value)
    with pytest.raises(RecordingError, match="no such file"):
        read_entries(tmp_path / "absent.wpilog")


def test_a_truncated_recording_still_reads_what_it_holds(tmp_path):
    path = write_sim_log(tmp_path / "full.wpilog", loops=40)
    cut = tmp_path / "cut.wpilog"
    data = path.read_bytes()
    cut.write_bytes(data[: len(data) * 2 // 3])
    full = read_inputs(path, default_config())
    part = read_inputs(cut, default_config())
    assert 0 < len(part.events) < len(full.events)
    assert part.events == full.events[: len(part.events)]


def test_the_real_team302_log_lists_its_entries_and_maps_through_its_config():
    entries = {e.name: e for e in read_entries(REAL_LOG)}
    assert entries["/Chassis/Pose"].type_string == "struct:Pose2d"
    assert entries["/Chassis/Pose"].count == 3212
    assert entries["/Chassis/ActualFrontLeftModuleState"].type_string == "struct:SwerveModuleState"
    assert "/Chassis/ActualBackLeftModuleState" not in entries
    recorded = read_inputs(REAL_LOG, load_config(TEAM302))
    counts = {}
    for event in recorded.events:
        counts[event.key] = counts.get(event.key, 0) + 1
    assert counts["pose"] == 3212 and counts["chassis_speeds"] == 3212
    assert "module_states" not in counts  # the missing module is not invented
    assert 1200 < counts["vision:launche"] <= 1302
    assert "back-left module (/Chassis/ActualBackLeftModuleState) not in the recording" in recorded.missing[
        "module states"
    ]


def test_module_state_topics_must_match_the_module_count(tmp_path):
    from physics_core.config import ConfigError

    with pytest.raises(ConfigError, match="inputs.module_state_topics: must be a list of 4 topics"):
        parse_config({"inputs": {"module_state_topics": ["/a", "/b"]}})
