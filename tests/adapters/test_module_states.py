"""Per-module state topics (``[inputs] module_state_topics``): the ``ModuleStateCombiner`` the
daemon's NtInputs and the recording reader share, the assembler's health entry for a missing
module, the reader over per-module entries and the NT input specs for them."""

from __future__ import annotations

import pytest

from physics_core.adapters import structs
from physics_core.adapters.assembly import SampleAssembler
from physics_core.adapters.events import InputEvent, Invalid
from physics_core.adapters.module_states import (
    MODULE_MISSING_GRACE_S,
    MODULE_MISSING_REPEAT_S,
    ModuleStateCombiner,
)
from physics_core.adapters.nt.inputs import input_specs
from physics_core.adapters.recordings.wpilog_reader import read_inputs
from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder
from physics_core.config import parse_config
from physics_core.core.types import ModuleState

TOPICS = [f"/Catalyst/Swerve/Module{i}State" for i in range(4)]
TYPE = "struct:SwerveModuleState"


def state_bytes(speed_mps: float, angle_rad: float) -> bytes:
    return structs.encode_module_states([(speed_mps, angle_rad)])


# --- the shared combiner ------------------------------------------------------------------------


def test_the_combiner_gives_one_event_per_time_once_every_module_is_in():
    combiner = ModuleStateCombiner(TOPICS)
    assert [combiner.push(i, 1.0, TYPE, state_bytes(i, 0.1)) for i in range(3)] == [()] * 3
    (event,) = combiner.push(3, 1.0, TYPE, state_bytes(3.0, 0.1))
    assert event.key == "module_states" and event.timestamp_s == 1.0
    assert event.value == tuple(ModuleState(float(i), 0.1) for i in range(4))
    # a robot that logs a module only when it changes, each at its own time (team 302's log)
    assert combiner.push(1, 1.02, TYPE, state_bytes(9.0, -0.5)) == ()
    assert combiner.push(3, 1.02, TYPE, state_bytes(7.0, -0.5)) == ()  # same time: same event
    (changed,) = combiner.push(0, 1.0201, TYPE, state_bytes(5.0, 0.0))  # another time closes it
    assert changed.timestamp_s == 1.02
    assert changed.value == (ModuleState(0.0, 0.1), ModuleState(9.0, -0.5), ModuleState(2.0, 0.1), ModuleState(7.0, -0.5))
    (last,) = combiner.flush()
    assert last.timestamp_s == 1.0201 and last.value[0] == ModuleState(5.0, 0.0)
    assert combiner.flush() == ()


def test_a_silent_module_is_named_after_the_grace_and_again_every_repeat_period():
    combiner = ModuleStateCombiner(TOPICS)
    named = []
    for loop in range(61):  # 1.2 s at 50 Hz, the back-left module never sends
        t = 2.0 + 0.02 * loop
        for i in (0, 1, 3):
            for event in combiner.push(i, t, TYPE, state_bytes(1.0, 0.0)):
                assert isinstance(event.value, Invalid)
                named.append((event.timestamp_s, event.value.reason))
    assert named, "the missing module was never named"
    assert named[0][0] == pytest.approx(2.0 + MODULE_MISSING_GRACE_S)
    assert all(b[0] - a[0] >= MODULE_MISSING_REPEAT_S - 1e-9 for a, b in zip(named, named[1:]))
    assert [t for t, _ in named] == pytest.approx([2.1, 2.6, 3.1])
    assert named[0][1].startswith("missing back-left module: /Catalyst/Swerve/Module2State sent no usable value")
    assert combiner.missing() == [2]
    assert ModuleStateCombiner(TOPICS, name_missing=False).push(0, 1.0, TYPE, state_bytes(1.0, 0.0)) == ()
    # the clock going back (the robot restarted) starts the grace again, then names it again
    assert combiner.push(0, 0.5, TYPE, state_bytes(1.0, 0.0)) == ()
    assert combiner.push(0, 0.5 + MODULE_MISSING_GRACE_S, TYPE, state_bytes(1.0, 0.0)) == ()  # closes 0.5
    (again,) = combiner.push(0, 0.7, TYPE, state_bytes(1.0, 0.0))
    assert again.timestamp_s == pytest.approx(0.6) and "missing back-left module" in again.value.reason


def test_a_bad_module_value_is_named_with_its_module_and_the_last_good_one_stays():
    combiner = ModuleStateCombiner(TOPICS)
    for i in range(4):
        combiner.push(i, 1.0, TYPE, state_bytes(1.0, 0.0))
    for i in (0, 1, 3):
        combiner.push(i, 1.02, TYPE, state_bytes(1.0, 0.0))
    assert combiner.push(2, 1.02, "double", 3.0) == ()
    (wrong_type,) = combiner.push(2, 1.04, TYPE, b"\x00" * 8)
    assert wrong_type.timestamp_s == 1.02 and wrong_type.value.reason == (
        "wrong NT type: expected struct:SwerveModuleState, got double (back-left module, /Catalyst/Swerve/Module2State)")
    (short,) = combiner.push(2, 1.06, TYPE, structs.encode_module_states([(float("nan"), 0.0)]))
    assert "expected 16 bytes, got 8" in short.value.reason and "back-left module" in short.value.reason
    (nan,) = combiner.push(0, 1.08, TYPE, state_bytes(2.0, 0.0))
    assert isinstance(nan.value, Invalid) and "back-left module" in nan.value.reason
    (good,) = combiner.flush()
    assert good.value[2] == ModuleState(1.0, 0.0) and good.value[0] == ModuleState(2.0, 0.0)


def test_the_assembler_names_the_missing_module_in_its_health_entry():
    assembler = SampleAssembler(module_count=4)
    combiner = ModuleStateCombiner(TOPICS)
    for loop in range(20):
        t = 0.02 * loop
        assembler.push(_event("pose", t, (0.0, 0.0, 0.0)))
        assembler.push(_event("chassis_speeds", t, (1.0, 0.0, 0.0)))
        for i in (0, 1, 3):
            assembler.push_all(combiner.push(i, t, TYPE, state_bytes(1.0, 0.0)))
    frames = assembler.assemble().frames
    assert frames and all(frame.sample.module_states is None for frame in frames)
    degraded = [entry.text for entry in frames[-1].degraded]
    assert "module states (missing back-left module)" in degraded
    assert "module states" not in degraded  # one entry, the qualified one


def _event(key, t, value):
    return InputEvent(key, t, value)


def test_the_reader_combines_per_module_entries_in_file_order(tmp_path):
    config = parse_config({"inputs": {"module_state_topics": TOPICS}})
    path = tmp_path / "modules.wpilog"
    with WpilogRecorder(path) as recorder:
        for loop in range(5):
            t_us = 1_000_000 + 20_000 * loop
            recorder.append_struct("NT:/Catalyst/Swerve/Pose", t_us, "struct:Pose2d", (0.0, 0.0, 0.0))
            for i, topic in enumerate(TOPICS):
                recorder.append_struct("NT:" + topic, t_us, TYPE, state_bytes(loop + i, 0.2))
    events = [e for e in read_inputs(path, config).events if e.key == "module_states"]
    assert [e.timestamp_s for e in events] == pytest.approx([1.0 + 0.02 * n for n in range(5)])
    assert events[-1].value == tuple(ModuleState(4.0 + i, 0.2) for i in range(4))


def test_input_specs_subscribe_each_module_topic_instead_of_the_array():
    config = parse_config({"inputs": {"module_state_topics": TOPICS}})
    modules = [s for s in input_specs(config) if s.key == "module_states"]
    assert [(s.topic, s.module_index) for s in modules] == list(zip(TOPICS, range(4)))
