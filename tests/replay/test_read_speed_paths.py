"""The fast paths behind replay's read + assemble speed give exactly what the general paths give:
decode_wire's struct decoders against the ``structs`` decoders, on seeded random payloads with
NaN, infinities and wrong sizes mixed in, the assembler's kept values against rebuilt ones, and
the record scanner and the whole-recording assembly against WPILib's reader and push/assemble on
every kind of recording the tests have (the daemon's own recording: test_daemon_recording.py)."""

from __future__ import annotations

import math
import random
import struct
from pathlib import Path

import pytest

from physics_core.adapters import structs
from physics_core.adapters.assembly import (
    MODULE_STATE_TYPE,
    InputEvent,
    Invalid,
    ModuleStateCombiner,
    SampleAssembler,
    decode_wire,
)
from physics_core.core.health import DegradedInput
from physics_core.adapters.recordings.wpilog import WpilogRecorder
from physics_core.config import load_config, parse_config
from physics_core.core.types import ModuleState, Pose2
from recordings.sim_log import write_sim_log
from physics_core.tools.replay import load_recording
from replay.fast_paths import assert_fast_paths_agree, drive_loop
from shared_data import TEAM302_WPILOG

CASES = {
    "pose": ("struct:Pose2d", structs.decode_pose2d, 24),
    "chassis_speeds": ("struct:ChassisSpeeds", structs.decode_chassis_speeds, 24),
    "acceleration": ("struct:Translation2d", structs.decode_translation2d, 16),
    "module_states": ("struct:SwerveModuleState[]", structs.decode_module_states, 64),
}
ODD = (math.nan, math.inf, -math.inf, -0.0, 0.0, 1e308, -1e308, 5e-324)


def payloads(rng: random.Random, size: int):
    for _ in range(400):
        count = size // 8
        values = [rng.uniform(-50, 50) for _ in range(count)]
        if rng.random() < 0.4:
            values[rng.randrange(count)] = rng.choice(ODD)
        data = struct.pack(f"<{count}d", *values)
        if rng.random() < 0.1:
            data = data[: rng.randrange(len(data) + 1)]  # a wrong size
        yield data


def general(key: str, t: float, data: bytes):
    """What decode_wire gave before its fast path: the structs decoder, errors as Invalid."""
    type_string, decoder, _ = CASES[key]
    try:
        return InputEvent(key, t, decoder(data))
    except structs.StructDecodeError as error:
        return InputEvent(key, t, Invalid(str(error)))


def test_decode_wire_fast_paths_equal_the_structs_decoders_bit_for_bit():
    rng = random.Random(20261217)
    checked = invalid = 0
    for key, (type_string, _, size) in CASES.items():
        for data in payloads(rng, size):
            fast = decode_wire(key, 1.5, type_string, data)
            slow = general(key, 1.5, data)
            assert repr(fast) == repr(slow), (key, data)
            checked += 1
            invalid += isinstance(fast.value, Invalid)
    assert checked == 1600 and 200 < invalid < 1000  # both kinds were exercised


def test_the_module_combiner_fast_decode_equals_the_structs_decoder_bit_for_bit():
    """One per-module state: two finite doubles unpack straight to a ModuleState; a NaN, an
    infinity, a pair whose sum overflows (1e308 twice, finite) or a wrong size take the general
    decoder, so the value or the reason is the one it gives."""
    rng = random.Random(20261218)
    checked = invalid = overflowed = 0
    for data in [*payloads(rng, 16), struct.pack("<2d", 1e308, 1e308), bytearray(16)]:
        fast = ModuleStateCombiner._decode(MODULE_STATE_TYPE, data)
        if len(data) != 16:
            slow = Invalid(f"{MODULE_STATE_TYPE}: expected 16 bytes, got {len(data)}")
        else:
            try:
                slow = structs.decode_module_states(bytes(data))[0]
            except structs.StructDecodeError as error:
                slow = Invalid(str(error).replace("SwerveModuleState[]", "SwerveModuleState"))
        assert repr(fast) == repr(slow) and type(fast) is type(slow), data
        checked += 1
        invalid += isinstance(fast, Invalid)
        overflowed += fast == ModuleState(1e308, 1e308)
    assert checked == 402 and 100 < invalid < 300 and overflowed == 1


def test_the_assembler_keeps_decoded_values_equal_to_rebuilt_ones():
    a = SampleAssembler(module_count=2, optional_keys=("module_states",))
    for i in range(3):
        t = 1.0 + 0.02 * i
        a.push(InputEvent("pose", t, Pose2(1.0, -0.0, 3.0)))
        a.push(InputEvent("chassis_speeds", t, [1, 2.0, 0]))  # a list of ints: rebuilt as floats
        a.push(InputEvent("module_states", t, (ModuleState(1.0, 0.5), (2, 0.0))))
    a.push(InputEvent("pose", 1.1, Pose2(math.nan, 0.0, 0.0)))
    assembly = a.assemble()
    sample = assembly.frames[0].sample
    assert repr(sample.pose) == "Pose2(x_m=1.0, y_m=-0.0, heading_rad=3.0)"
    assert type(sample.robot_speeds[0]) is float and sample.robot_speeds == (1.0, 2.0, 0.0)
    assert sample.module_states == (ModuleState(1.0, 0.5), ModuleState(2.0, 0.0))
    assert all(type(m) is ModuleState for m in sample.module_states)
    assert any("expected a finite pose" in p.reason for p in assembly.problems)


# --- the record scanner and the whole-recording assembly against the general paths ---------------

CAMERA = parse_config({"vision": [{"name": "front"}]})


@pytest.mark.parametrize("prefix", ["NT:", "/RealOutputs", "/AdvantageKit/RealOutputs"])
def test_datalogmanager_and_advantagekit_logs_read_and_assemble_alike_both_ways(tmp_path, prefix):
    path = write_sim_log(tmp_path / "sim.wpilog", prefix=prefix, loops=300)
    assert_fast_paths_agree(path, CAMERA)


def test_the_team302_log_reads_and_assembles_alike_both_ways():
    config = load_config(Path(__file__).resolve().parents[2] / "config" / "team302-2024.toml")
    assert_fast_paths_agree(TEAM302_WPILOG, config)


def test_a_truncated_log_goes_to_the_reader_and_still_agrees(tmp_path):
    full = write_sim_log(tmp_path / "full.wpilog", loops=60)
    cut = tmp_path / "cut.wpilog"
    cut.write_bytes(full.read_bytes()[:-7])
    assert_fast_paths_agree(cut, CAMERA, scanned=False)


def test_bad_values_go_value_by_value_and_to_the_general_assembly(tmp_path):
    path = tmp_path / "bad.wpilog"
    nan = float("nan")
    with WpilogRecorder(path) as log:
        for i in range(60):
            t = 1_000_000 + 20_000 * i
            log.append_struct("NT:/Catalyst/Swerve/Pose", t, "struct:Pose2d", (0.04 * i, 0.0, nan if i == 20 else 0.0))
            speeds = b"\x00" * 8 if i == 30 else (2.0, 0.0, 0.0)
            log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t + 100, "struct:ChassisSpeeds", speeds)
            modules = [(2.0, 0.0)] * (3 if 40 <= i < 45 else 4)
            log.append_struct("NT:/Catalyst/Swerve/ModuleStates", t + 200, "struct:SwerveModuleState[]", modules)
            log.append_double("NT:/Catalyst/IMU/YawRate", t + 400 if i != 10 else t - 500_000, 0.0)
    assert_fast_paths_agree(path, CAMERA, whole=False)


def test_a_non_finite_scalar_in_a_batch_decoded_column_is_still_checked(tmp_path):
    """decode_batch unpacks a scalar's doubles without checking them: its column must not be
    handed over as already checked, or the column assembly would keep a NaN yaw rate."""
    for bad in (math.nan, math.inf):
        path = tmp_path / f"yaw-{bad}.wpilog"
        with WpilogRecorder(path) as log:
            for i in range(60):
                t = drive_loop(log, i)
                log.append_struct("NT:/Catalyst/IMU/Acceleration", t + 200, "struct:Translation2d", (0.1, 0.0))
                log.append_double("NT:/Catalyst/IMU/YawRate", t + 400, bad if i == 25 else 0.01 * i)
        assert_fast_paths_agree(path, CAMERA, whole=False)


def test_a_clock_reset_and_a_repeated_value_go_to_the_general_assembly(tmp_path):
    path = tmp_path / "reset.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(80):
            t = (1_000_000 if i < 50 else 100_000) + 20_000 * i
            log.append_struct("NT:/Catalyst/Swerve/Pose", t, "struct:Pose2d", (0.04 * i, 0.0, 0.0))
            log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t + 100, "struct:ChassisSpeeds", (2.0, 0.0, 0.0))
    assert_fast_paths_agree(path, CAMERA, whole=False)
    repeated = tmp_path / "repeated.wpilog"
    with WpilogRecorder(repeated) as log:
        for i in range(40):
            t = 1_000_000 + 20_000 * (i - (i == 20))  # loop 20 stamped as loop 19 again
            log.append_struct("NT:/Catalyst/Swerve/Pose", t, "struct:Pose2d", (0.04 * i, 0.0, 0.0))
            log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t + 100, "struct:ChassisSpeeds", (2.0, 0.0, 0.0))
    assert_fast_paths_agree(repeated, CAMERA, whole=False)


def test_limelight_power_and_late_starting_inputs_agree(tmp_path):
    path = tmp_path / "mixed.wpilog"
    config = parse_config({"vision": [{"name": "front", "kind": "limelight"}]})
    with WpilogRecorder(path) as log:
        for i in range(120):
            t = 2_000_000 + 20_000 * i
            if i >= 5:  # the first loops have no pose: their samples are dropped and named
                log.append_struct("NT:/Catalyst/Swerve/Pose", t, "struct:Pose2d", (0.01 * i, 0.5, 0.1))
            log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t + 100, "struct:ChassisSpeeds", (0.5, 0.0, 0.0))
            if i < 40 or i > 90:  # the accelerometer stops for a second: stale, then back
                log.append_struct("NT:/Catalyst/IMU/Acceleration", t + 300, "struct:Translation2d", (0.1, 0.0))
            if i % 10 == 0:
                log.append_double("NT:/Catalyst/Power/BatteryVoltage", t + 500, 12.0 - 0.01 * i)
            if i % 3 == 0:
                log.append_double_array("NT:/limelight-front/botpose_wpiblue", t - 10_000,
                                        [0.01 * i, 0.5, 0.0, 0.0, 0.0, 5.0, 30.0, float(i % 2)])
    assert_fast_paths_agree(path, config)


def test_two_entries_of_one_input_merge_in_file_order(tmp_path):
    """A log with the pose under two names that both map to the input (NT: and AdvantageKit's
    /RealOutputs, alternating): the scanner's pose column holds both entries' values in file
    order, as the reader's events do (the column of the first entry alone would skip half)."""
    path = tmp_path / "twice.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(100):
            t = 1_000_000 + 20_000 * i
            name = "NT:/Catalyst/Swerve/Pose" if i % 2 else "/RealOutputs/Catalyst/Swerve/Pose"
            log.append_struct(name, t, "struct:Pose2d", (0.04 * i, 0.0, 0.0))
            log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t + 100, "struct:ChassisSpeeds", (2.0, 0.0, 0.0))
    assert_fast_paths_agree(path, CAMERA)


@pytest.mark.parametrize("last", ["pose", "empty string", "negative time"])
def test_every_timestamp_width_reads_as_the_reader_reads_it(tmp_path, last):
    """Record timestamps of 1 to 8 bytes (the scanner reads 3, 5, 6 and 7-byte ones as a wider
    integer and masks it); a last record whose 3-byte time is followed by no payload byte, and an
    8-byte time the reader reads as a negative int64, go to the reader."""
    path = tmp_path / "widths.wpilog"
    times_us = [200, 60_000, 1 << 20, (1 << 30) + 7, (1 << 36) + 5, (1 << 44) + 3, (1 << 52) + 1, 1 << 60]
    with WpilogRecorder(path) as log:
        for i, t in enumerate(times_us):
            log.append_struct("NT:/Catalyst/Swerve/Pose", t, "struct:Pose2d", (0.1 * i, 0.0, 0.0))
            log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t + 1, "struct:ChassisSpeeds", (1.0, 0.0, 0.0))
            log.append_double("NT:/Catalyst/IMU/YawRate", t + 2, 0.25 * i)
        if last == "empty string":
            log.append_string("NT:/Catalyst/Note", 1 << 20, "")
        elif last == "negative time":
            log.append_double("NT:/Catalyst/IMU/YawRate", 1 << 63, 1.0)
    assert_fast_paths_agree(path, CAMERA, scanned=last == "pose", whole=last != "negative time")


@pytest.mark.parametrize("seed", range(4))
def test_jittery_drivetrain_times_group_into_the_same_loops(tmp_path, seed):
    """Pose and chassis speeds at random gaps (1-15 ms, often inside one 8 ms loop window, so a
    value could join a loop that already has both inputs), each rising but written out of time
    order between the two, with camera poses between them: the whole-recording assembly's loops
    and the camera poses each takes are the general path's."""
    rng = random.Random(seed)
    path = tmp_path / "jitter.wpilog"
    records = []
    for key in ("pose", "speeds", "camera"):
        t = 1_000_000 + rng.randrange(20_000)
        # how late this input arrives, beside a jitter: up to 20 ms, so a loop's first value can
        # arrive before the loop before it (a camera pose between them joins the earlier arrival)
        late_us = rng.randrange(-20_000, 20_000)
        for i in range(400 if key != "camera" else 60):
            t += rng.randrange(1_000, 15_000) if key != "camera" else rng.randrange(50_000, 150_000)
            records.append((t + late_us + rng.randrange(-450, 450), key, t, (0.01 * i, 0.2, 0.0)))
    with WpilogRecorder(path) as log:
        for _, key, t, value in sorted(records):  # written in an order close to, not equal to, time order
            if key == "pose":
                log.append_struct("NT:/Catalyst/Swerve/Pose", t, "struct:Pose2d", value)
            elif key == "speeds":
                log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t, "struct:ChassisSpeeds", value)
            else:
                log.append_struct("NT:/Catalyst/Vision/front/Pose", t, "struct:Pose2d", value)
    assert_fast_paths_agree(path, CAMERA)


def test_an_input_that_stops_is_named_at_the_end_by_both_paths(tmp_path):
    """The replay frames made straight from the columns keep no degraded dict per frame: the
    last frame's (an accelerometer stopped a second before the end) comes from the assembly."""
    path = tmp_path / "stops.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(100):
            t = drive_loop(log, i)
            if i < 50:
                log.append_struct("NT:/Catalyst/IMU/Acceleration", t + 200, "struct:Translation2d", (0.1, 0.0))
    assert_fast_paths_agree(path, CAMERA)
    degraded = load_recording(path, CAMERA).degraded
    assert DegradedInput("accelerometer", "stopped", "last value 1.0 s old") in degraded


def test_two_cameras_keep_their_own_std_and_source(tmp_path):
    """The column assembly makes each camera's first observation itself and copies that camera's
    std and source to the rest: with two cameras of different std, interleaved, every observation
    is the general path's (fails when the copy is taken from the other camera's first)."""
    config = parse_config({"vision": [{"name": "front", "std_dev_m": 0.05}, {"name": "back", "std_dev_m": 0.3}]})
    path = tmp_path / "two-cameras.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(120):
            t = drive_loop(log, i)
            if i % 3 == 0:
                log.append_struct("NT:/Catalyst/Vision/front/Pose", t - 5_000, "struct:Pose2d", (0.04 * i, 0.01, 0.0))
            if i % 4 == 1:
                log.append_struct("NT:/Catalyst/Vision/back/Pose", t - 7_000, "struct:Pose2d", (0.04 * i, -0.01, 0.0))
    assert_fast_paths_agree(path, config)
    frames = load_recording(path, config).replay.frames
    seen = {(o.source, o.std_dev_m) for f in frames for o in f.observations}
    assert seen == {("vision front", 0.05), ("vision back", 0.3)}
