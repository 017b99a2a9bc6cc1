"""The scanner's late records (per-module states and Limelight arrays read as columns after the
walk, their events put in place then) give exactly what the one-by-one path gives (the same
scanner taking them through ``_RecordSink.take``, as it did before) and what WPILib's reader
gives: on the team 302 log and on hand-made logs with a bad payload, a NaN, a missing module, a
module that stops, duplicate times, daemon batch markers and every kind of odd Limelight frame.
Seeded tests compare the column decoders and the column combiner with the one-value forms."""

from __future__ import annotations

import math
import random
import struct
from pathlib import Path

import pytest

from physics_core.adapters import structs
from physics_core.adapters.assembly import (
    BATCH_MARKER_ENTRY,
    MODULE_STATE_TYPE,
    ModuleStateCombiner,
    _limelight_event,
    limelight_readings,
)
from physics_core.adapters.recordings import wpilog
from physics_core.adapters.recordings.errors import RecordingError
from physics_core.adapters.recordings.wpilog import WpilogRecorder, read_inputs
from physics_core.config import load_config, parse_config
from physics_core.tools.replay import extension_topics, extensions_for
from replay.fast_paths import RECORDED_FIELDS, assert_fast_paths_agree, drive_loop
from shared_data import TEAM302_WPILOG

TOPICS = [f"/Catalyst/Swerve/Module{i}State" for i in range(4)]
LIMELIGHT = "NT:/limelight-front/botpose_wpiblue"
CONFIG = parse_config({"inputs": {"module_state_topics": TOPICS}, "vision": [{"name": "front", "kind": "limelight"}]})
NAN = math.nan


def state(speed_mps: float, angle_rad: float) -> bytes:
    return structs.encode_module_states([(speed_mps, angle_rad)])


def read_one_by_one(path, config, monkeypatch):
    """The scanner as it was before the late records: every record through ``take``."""
    with monkeypatch.context() as patch:
        patch.setattr(wpilog, "_sets_aside", lambda entry: False)
        return read_inputs(path, config, extra_topics=extension_topics(extensions_for(config)))


def assert_late_paths_agree(path, config, monkeypatch, *, whole: bool = True, set_aside: int = 1) -> None:
    """The late-record path against the one-by-one scanner and WPILib's reader (fields, columns,
    frames), and that it really set ``set_aside`` or more records aside."""
    seen = []
    late_events = wpilog._late_events

    def spy(module_records, camera_records, sink):
        seen.append(len(module_records) + len(camera_records))
        return late_events(module_records, camera_records, sink)

    with monkeypatch.context() as patch:
        patch.setattr(wpilog, "_late_events", spy)
        fast = read_inputs(path, config, extra_topics=extension_topics(extensions_for(config)))
        fresh_columns = read_inputs(path, config, extra_topics=extension_topics(extensions_for(config))).input_columns()
    assert seen and seen[0] >= set_aside, "the late records were not set aside"
    old = read_one_by_one(path, config, monkeypatch)
    for name in RECORDED_FIELDS:
        assert repr(getattr(fast, name)) == repr(getattr(old, name)), f"{path}: {name} differ"
    old_columns = read_one_by_one(path, config, monkeypatch).input_columns()
    assert repr(sorted(fresh_columns.items())) == repr(sorted(old_columns.items())), f"{path}: input columns differ"
    assert_fast_paths_agree(path, config, whole=whole)  # and both against WPILib's reader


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


def test_the_team302_log_reads_alike_all_three_ways(monkeypatch):
    config = load_config(Path(__file__).resolve().parents[2] / "config" / "team302-2024.toml")
    assert_late_paths_agree(TEAM302_WPILOG, config, monkeypatch, set_aside=5000)


@pytest.mark.parametrize("faults", [
    (), ("bad",), ("nan",), ("missing",), ("stops",), ("duplicate",), ("limelight",), ("markers",),
    ("bad", "nan", "stops", "duplicate", "limelight", "markers"),
])
def test_hand_made_per_module_and_limelight_logs_read_alike_all_three_ways(tmp_path, monkeypatch, faults):
    path = write_log(tmp_path / "late.wpilog", frozenset(faults))
    whole = not {"bad", "nan", "duplicate", "limelight"} & set(faults)  # an Invalid event: the general assembly
    assert_late_paths_agree(path, CONFIG, monkeypatch, whole=whole, set_aside=400)
    recorded = read_inputs(path, CONFIG)
    if "bad" in faults:
        assert recorded.undecodable["module_states"] >= 1
        assert any("expected 16 bytes, got 12 (front-left module" in str(e.value) for e in recorded.events)
    if "missing" in faults:
        assert recorded.modules_seen == {0, 1, 3} and "module states" in " ".join(recorded.missing)
    if "markers" in faults:
        assert len(recorded.batch_ends) == 60


def test_a_module_stream_ending_mid_time_and_two_cameras(tmp_path, monkeypatch):
    """The last time's module values come from the combiner's flush after the column; two
    Limelight cameras and the modules make three late inputs, put in place together."""
    config = parse_config({"inputs": {"module_state_topics": TOPICS},
                           "vision": [{"name": "front", "kind": "limelight"}, {"name": "back", "kind": "limelight"}]})
    path = tmp_path / "two.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(90):
            t = drive_loop(log, i)
            for m, topic in enumerate(TOPICS[: 3 if i == 89 else 4]):  # the last loop's last module never comes
                log.append_struct("NT:" + topic, t + 200, MODULE_STATE_TYPE, state(2.0, 0.1 * m))
            log.append_double_array("NT:/limelight-" + ("front" if i % 2 else "back") + "/botpose_wpiblue",
                                    t - 3_000, [0.04 * i, 0.1, 0.0, 0.0, 0.0, 3.0, 12.0, 2.0])
    assert_late_paths_agree(path, config, monkeypatch)


def test_module_events_go_beside_a_column_of_the_same_input(tmp_path, monkeypatch):
    """An extension topic giving ``module_states`` as an array (decoded as a column) beside the
    per-module entries: their late events go in ``events`` and are merged with that column."""
    config = parse_config({"inputs": {"module_state_topics": TOPICS}})
    path = tmp_path / "both.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(40):
            t = 1_000_000 + 20_000 * i
            log.append_struct("NT:/Catalyst/Swerve/Pose", t, "struct:Pose2d", (0.04 * i, 0.0, 0.0))
            log.append_struct("NT:/Other/ModuleStates", t + 50, "struct:SwerveModuleState[]", [(1.0, 0.0)] * 4)
            for m in range(4):
                log.append_struct("NT:" + TOPICS[m], t + 200, MODULE_STATE_TYPE, state(2.0, 0.1 * m))
    topics = {"/Other/ModuleStates": ("module_states", "struct:SwerveModuleState[]")}
    fast = read_inputs(path, config, extra_topics=topics)
    assert "module_states" in fast._columns and any(e is not None for e in fast._events)
    with monkeypatch.context() as patch:
        patch.setattr(wpilog, "_sets_aside", lambda entry: False)
        old = read_inputs(path, config, extra_topics=topics)
    reader = read_inputs(path, config, extra_topics=topics, scanner=False)
    columns = read_inputs(path, config, extra_topics=topics).input_columns()
    assert repr(sorted(columns.items())) == repr(sorted(old.input_columns().items()))
    for name in RECORDED_FIELDS:
        assert repr(getattr(fast, name)) == repr(getattr(old, name)) == repr(getattr(reader, name)), name


@pytest.mark.parametrize("size", [12, 20])
def test_a_limelight_array_of_a_partial_double_goes_to_the_reader(tmp_path, monkeypatch, size):
    """getDoubleArray refuses a payload that is not a whole number of doubles: the scanner hands
    the file to the reader, which names it damaged, as the one-by-one scanner did."""
    path = tmp_path / "partial.wpilog"
    with WpilogRecorder(path) as log:
        for i in range(30):
            t = drive_loop(log, i)
            raw = struct.pack("<8d", 0.1, 0.5, 0, 0, 0, 1.0, 20.0, 1.0)
            log._append(LIMELIGHT, "double[]", t + 300, raw[:size] if i == 10 else raw)
    assert wpilog._scan(path, wpilog._Plan(CONFIG, {}, True)) is None
    with monkeypatch.context() as patch:
        patch.setattr(wpilog, "_sets_aside", lambda entry: False)
        assert wpilog._scan(path, wpilog._Plan(CONFIG, {}, True)) is None
    with pytest.raises(RecordingError, match="damaged part-way through"):
        read_inputs(path, CONFIG)


# --- seeded: the column forms against the one-value forms ----------------------------------------

def test_decode_states_equals_decoding_each_value_bit_for_bit():
    """A column of 16-byte finite states unpacks in one call; a NaN, an infinity, two doubles whose
    sum overflows, a wrong size or another type anywhere in it: each value as ``push`` decodes it."""
    rng = random.Random(20261219)
    odd = (NAN, math.inf, -math.inf, 1e308, -0.0, 5e-324)
    columns = 0
    for trial in range(300):
        count = rng.randrange(1, 40)
        types = [MODULE_STATE_TYPE] * count
        payloads = [struct.pack("<2d", rng.uniform(-5, 5), rng.uniform(-4, 4)) for _ in range(count)]
        fault = trial % 5
        if fault:
            at = rng.randrange(count)
            if fault == 1:
                payloads[at] = struct.pack("<2d", rng.choice(odd), rng.choice(odd))
            elif fault == 2:
                payloads[at] = payloads[at][: rng.randrange(16)]
            elif fault == 3:
                types[at] = rng.choice(["double", "struct:SwerveModuleState[]"])
            else:
                payloads[at] = struct.pack("<2d", 1e308, 1e308)  # finite, their sum is not
        column = ModuleStateCombiner.decode_states(types, payloads)
        one_by_one = [ModuleStateCombiner._decode(t, p) for t, p in zip(types, payloads)]
        assert repr(column) == repr(one_by_one) and list(map(type, column)) == list(map(type, one_by_one))
        columns += 1
    assert columns == 300


@pytest.mark.parametrize("modules", [1, 2, 4])
def test_push_states_in_chunks_equals_push_value_by_value(modules):
    """Random arrival orders with repeated, out-of-order and bad values: the column form fed in
    random chunks gives the events ``push`` gives one value at a time, from the same values, and
    leaves the combiner in the same state (its flush)."""
    rng = random.Random(modules)
    topics = [f"/m{i}" for i in range(modules)]
    for _ in range(40):
        values = []
        t_s = 1.0
        for _ in range(rng.randrange(1, 120)):
            t_s += rng.choice([0.0, 0.0, 0.02, -0.02, 0.6])
            payload = state(rng.uniform(-3, 3), 0.1) if rng.random() > 0.1 else b"\x00" * 7
            values.append((rng.randrange(modules), t_s, payload))
        for name_missing in (True, False):
            single = ModuleStateCombiner(topics, name_missing=name_missing)
            expected = [(n, e) for n, (i, t, p) in enumerate(values) for e in single.push(i, t, MODULE_STATE_TYPE, p)]
            chunked = ModuleStateCombiner(topics, name_missing=name_missing)
            got, start = [], 0
            while start < len(values):
                chunk = values[start:start + rng.randrange(1, 30)]
                states = chunked.decode_states([MODULE_STATE_TYPE] * len(chunk), [p for _, _, p in chunk])
                got += [(start + n, e) for n, e in chunked.push_states([i for i, _, _ in chunk],
                                                                       [t for _, t, _ in chunk], states)]
                start += len(chunk)
            assert repr(got) == repr(expected)
            assert repr(chunked.flush()) == repr(single.flush())


def test_limelight_readings_equal_the_one_by_one_limelight_events_bit_for_bit():
    rng = random.Random(20261220)
    odd = (NAN, math.inf, -math.inf, 1e308, -1e308)
    times_us, payloads = [], []
    for trial in range(2000):
        values = [rng.uniform(-8, 8), rng.uniform(-4, 4), 0.0, 0.0, 0.0, rng.uniform(-180, 180),
                  rng.uniform(0, 60), float(rng.randrange(0, 4))] + [rng.uniform(0, 5) for _ in range(rng.randrange(12))]
        roll = rng.random()
        if roll < 0.05:
            values = values[: rng.randrange(8)]
        elif roll < 0.1:
            values[rng.randrange(len(values))] = rng.choice(odd)
        elif roll < 0.13:
            values[6] = -rng.uniform(0, 10)
        times_us.append(rng.randrange(1, 1 << 40))
        payloads.append(struct.pack(f"<{len(values)}d", *values))
    for column in (slice(0, 2000), slice(0, 40), slice(5, 6)):  # with a NaN among them and without
        readings = limelight_readings(times_us[column], payloads[column])
        for t_us, payload, reading in zip(times_us[column], payloads[column], readings):
            event = _limelight_event("vision:front", t_us / 1e6, struct.unpack(f"<{len(payload) // 8}d", payload))
            assert repr(reading) == repr(None if event is None else (event.timestamp_s, event.value)), payload
    kinds = {type(r[1]).__name__ if r else "None" for r in limelight_readings(times_us, payloads)}
    assert kinds == {"Pose2", "Invalid", "None"}


@pytest.mark.parametrize("first_id", [65_000, 65_530, 1 << 24])
def test_an_entry_id_past_the_scanners_list_goes_to_the_reader(tmp_path, first_id):
    """The scanner keeps its entries in a list of the 65,536 ids a 1 or 2-byte id holds; a file
    with a larger id (a start record, or a record of an entry never started) is read by WPILib's
    reader, with the same result."""
    path = tmp_path / "ids.wpilog"
    with WpilogRecorder(path) as log:
        log._next_id = first_id
        for i in range(40):
            t = drive_loop(log, i)
            log.append_double_array(LIMELIGHT, t + 300, [0.04 * i, 0.5, 0, 0, 0, 1.0, 20.0, 1.0])
    assert_fast_paths_agree(path, CONFIG, scanned=first_id == 65_000)  # (65,530: the limelight is 65,536)
    stray = tmp_path / "stray.wpilog"
    stray.write_bytes(path.read_bytes() + bytes((0x03 | 0x10,)) + (1 << 20).to_bytes(4, "little") + b"\x00\x01\x00")
    assert_fast_paths_agree(stray, CONFIG, scanned=False)
