"""Reading hand-made recordings: per-module state entries (a bad payload, a NaN, a module that is
missing or stops, duplicate times), Limelight arrays of every odd kind, daemon batch markers, an
input that stops before the end and two cameras; and what a replay of them holds."""

from __future__ import annotations

import math
import struct
from pathlib import Path

import pytest

from physics_core.adapters import structs
from physics_core.adapters.module_states import MODULE_STATE_TYPE
from physics_core.adapters.recordings.errors import RecordingError
from physics_core.adapters.recordings.wpilog_reader import read_inputs
from physics_core.adapters.recordings.wpilog_writer import BATCH_MARKER_ENTRY, WpilogRecorder
from physics_core.core.health import DegradedInput
from physics_core.config import parse_config
from physics_core.tools.replay import load_recording

TOPICS = [f"/Catalyst/Swerve/Module{i}State" for i in range(4)]
LIMELIGHT = "NT:/limelight-front/botpose_wpiblue"
CONFIG = parse_config({"inputs": {"module_state_topics": TOPICS}, "vision": [{"name": "front", "kind": "limelight"}]})
CAMERA = parse_config({"vision": [{"name": "front"}]})
NAN = math.nan


def state(speed_mps: float, angle_rad: float) -> bytes:
    return structs.encode_module_states([(speed_mps, angle_rad)])


def drive_loop(log, i: int) -> int:
    """Loop ``i`` of a straight 2 m/s drive at 50 Hz: the pose at its time and the chassis speeds
    100 us after, as a robot publishes them; returns the loop's time in us."""
    t_us = 1_000_000 + 20_000 * i
    log.append_struct("NT:/Catalyst/Swerve/Pose", t_us, "struct:Pose2d", (0.04 * i, 0.0, 0.0))
    log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t_us + 100, "struct:ChassisSpeeds", (2.0, 0.0, 0.0))
    return t_us


def write_log(path: Path, faults: frozenset[str] = frozenset(), loops: int = 120) -> Path:
    """A 50 Hz drivetrain with four per-module state entries and a Limelight every third loop;
    ``faults`` names what goes wrong in it."""
    with WpilogRecorder(path) as log:
        for i in range(loops):
            t = 1_000_000 + 20_000 * i
            log.append_struct("NT:/Catalyst/Swerve/Pose", t, "struct:Pose2d", (0.04 * i, 0.0, 0.01 * i))
            log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t + 100, "struct:ChassisSpeeds", (2.0, 0.0, 0.5))
            for m, topic in enumerate(TOPICS):
                if ("missing" in faults and m == 2) or ("stops" in faults and m == 1 and i >= 60):
                    continue
                payload, t_m = state(2.0 + 0.01 * i, 0.1 * m), t + 200
                if "bad" in faults and i == 30 and m == 0:
                    payload = payload[:12]
                if "nan" in faults and i == 40 and m == 3:
                    payload = state(NAN, 0.0)
                if "duplicate" in faults and i == 50:
                    # module 2 a loop ahead then back; module 0 twice at one time, the second a repeat
                    if m == 2:
                        log.append_struct("NT:" + topic, t_m + 20_000, MODULE_STATE_TYPE, state(9.0, 0.0))
                    if m == 0:
                        log.append_struct("NT:" + topic, t_m, MODULE_STATE_TYPE, state(8.0, 0.0))
                        log.append_struct("NT:" + topic, t_m, MODULE_STATE_TYPE, payload)
                log.append_struct("NT:" + topic, t_m, MODULE_STATE_TYPE, payload)
            if i % 3 == 0:
                botpose = [0.04 * i, 0.5, 0.0, 0.0, 0.0, 10.0 + i, 25.0, 1.0 + i % 2, 0.3]
                if "limelight" in faults:
                    odd = {6: [0.0] * 8, 9: [0.0] * 5, 12: botpose[:6] + [NAN, 1.0],
                           15: botpose[:6] + [-5.0, 1.0], 18: botpose[:8] + [NAN], 21: botpose[:7] + [math.inf]}
                    botpose = odd.get(i, botpose)
                log.append_double_array(LIMELIGHT, t + 300, botpose)
            if "markers" in faults and i % 2:
                log.append_int(BATCH_MARKER_ENTRY, t + 400, 4)
    return path


@pytest.mark.parametrize("faults", [
    (), ("bad",), ("nan",), ("missing",), ("stops",), ("duplicate",), ("limelight",), ("markers",),
    ("bad", "nan", "stops", "duplicate", "limelight", "markers"),
])
def test_hand_made_per_module_and_limelight_logs(tmp_path, faults):
    path = write_log(tmp_path / "late.wpilog", frozenset(faults))
    recorded = read_inputs(path, CONFIG)
    if "bad" in faults:
        assert recorded.undecodable["module_states"] >= 1
        assert any("expected 16 bytes, got 12 (front-left module" in str(e.value) for e in recorded.events)
    if "missing" in faults:
        assert recorded.modules_seen == {0, 1, 3} and "module states" in " ".join(recorded.missing)
    else:
        assert recorded.modules_seen == {0, 1, 2, 3} and "module states" not in recorded.missing
    if "markers" in faults:
        assert len(recorded.batch_ends) == 60
    else:
        assert recorded.batch_ends == []
    cameras = [e for e in recorded.events if e.key == "vision:front"]
    if "limelight" not in faults:
        # every third loop, captured 25 ms before it was published 300 us after its loop
        assert len(cameras) == 40
        assert cameras[1].timestamp_s == pytest.approx(1.0 + 0.06 + 0.0003 - 0.025)


@pytest.mark.parametrize("size", [12, 20])
def test_a_limelight_array_of_a_partial_double_is_a_damaged_file(tmp_path, size):
    """getDoubleArray refuses a payload that is not a whole number of doubles: the reader names
    the file damaged."""
    path = tmp_path / "partial.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(30):
            t = drive_loop(log, i)
            raw = struct.pack("<8d", 0.1, 0.5, 0, 0, 0, 1.0, 20.0, 1.0)
            log._append(LIMELIGHT, "double[]", t + 300, raw[:size] if i == 10 else raw)
    with pytest.raises(RecordingError, match="damaged part-way through"):
        read_inputs(path, CONFIG)


def test_an_input_that_stops_is_named_at_the_end(tmp_path):
    path = tmp_path / "stops.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(100):
            t = drive_loop(log, i)
            if i < 50:
                log.append_struct("NT:/Catalyst/IMU/Acceleration", t + 200, "struct:Translation2d", (0.1, 0.0))
    degraded = load_recording(path, CAMERA).degraded
    assert DegradedInput("accelerometer", "stopped", "last value 1.0 s old") in degraded


def test_two_cameras_keep_their_own_std_and_source(tmp_path):
    config = parse_config({"vision": [{"name": "front", "std_dev_m": 0.05}, {"name": "back", "std_dev_m": 0.3}]})
    path = tmp_path / "two-cameras.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(120):
            t = drive_loop(log, i)
            if i % 3 == 0:
                log.append_struct("NT:/Catalyst/Vision/front/Pose", t - 5_000, "struct:Pose2d", (0.04 * i, 0.01, 0.0))
            if i % 4 == 1:
                log.append_struct("NT:/Catalyst/Vision/back/Pose", t - 7_000, "struct:Pose2d", (0.04 * i, -0.01, 0.0))
    frames = load_recording(path, config).replay.frames
    seen = {(o.source, o.std_dev_m) for f in frames for o in f.observations}
    assert seen == {("vision front", 0.05), ("vision back", 0.3)}
