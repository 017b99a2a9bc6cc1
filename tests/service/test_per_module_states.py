"""Per-module state topics (``[inputs] module_state_topics``): the combiner the daemon and the
recording reader share, then the daemon against a real pyntcore server on 127.0.0.1 (four
per-module publishers -> the slip outputs; three of four -> the missing module named), and each
daemon recording replayed to exactly what was published."""

from __future__ import annotations

import time

import ntcore
import pytest
from wpimath.kinematics import SwerveModuleState
from wpimath.geometry import Rotation2d

from physics_core.adapters import structs
from physics_core.adapters.assembly import (
    MODULE_MISSING_GRACE_S,
    MODULE_MISSING_REPEAT_S,
    Invalid,
    ModuleStateCombiner,
    SampleAssembler,
)
from physics_core.adapters.nt.inputs import input_specs
from physics_core.adapters.recordings.wpilog import WpilogRecorder, read_entries, read_inputs
from physics_core.config import parse_config
from physics_core.core.types import ModuleState
from physics_core.tools.daemon import Service
from physics_core.tools.replay import load_recording, run_like_the_daemon
from physics_core.tools.sim_robot_publisher import DemoScenario, DemoScript, RobotPublisher, play, robot_clock_us

from replay_check import compare_with_recording
from service_nt_helpers import OutputRecorder, free_port, start_server, stop_server, wait_for

TOPICS = [f"/Catalyst/Swerve/Module{i}State" for i in range(4)]
TYPE = "struct:SwerveModuleState"
SCRIPT = DemoScript(slip_start_s=0.6, slip_end_s=1.2, hit_s=1.6, dark_start_s=10.0, dark_end_s=10.5,
                    stop_s=10.0, length_s=2.2)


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
    from physics_core.adapters.assembly import InputEvent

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


# --- the daemon over a real NT server -----------------------------------------------------------


class PerModulePublisher(RobotPublisher):
    """The demo robot, publishing each module on its own ``SwerveModuleState`` topic (only the
    modules in ``present``) instead of the array."""

    def __init__(self, inst, config, present=(0, 1, 2, 3)) -> None:
        super().__init__(inst, config)
        if self.modules is not None:
            self.modules.close()
            self.modules = None
        self.per_module = {
            i: inst.getStructTopic(config.module_state_topics[i], SwerveModuleState).publish(
                ntcore.PubSubOptions(keepDuplicates=True, sendAll=True))
            for i in present
        }

    def publish(self, sample, t_us, **power) -> None:
        super().publish(sample, t_us, **power)
        if sample.module_states is not None:
            for i, publisher in self.per_module.items():
                m = sample.module_states[i]
                publisher.set(SwerveModuleState(m.speed_mps, Rotation2d(m.angle_rad)), t_us)

    def close(self) -> None:
        super().close()
        for publisher in self.per_module.values():
            publisher.close()
        self.per_module.clear()


def _drive(tmp, present, *, array_topic_off=False):
    inputs = {"module_state_topics": TOPICS}
    if array_topic_off:
        inputs["module_states"] = ""  # only the per-module topics: they alone must carry the modules
    config = parse_config(
        {
            "inputs": inputs,
            "service": {"heartbeat_file": str(tmp / "heartbeat")},
        },
        source="per-module.toml",
    )
    port = free_port()
    server = start_server(port)
    recorder = OutputRecorder(server)
    robot = PerModulePublisher(server, config, present)
    steps = []
    service = Service(config, server="127.0.0.1", port=port, record_dir=tmp / "rec", strict=True)
    try:
        with service.run_in_thread():
            assert service.wait_connected(5.0), "the service never connected to the loopback server"
            time.sleep(0.3)  # the subscriptions reach the server before robot code starts
            play(DemoScenario(config, script=SCRIPT), robot, base_us=robot_clock_us(),
                 on_step=lambda step, t_us: steps.append(t_us))
            assert wait_for(lambda: recorder.last("SampleTimestamp") == steps[-1] / 1e6, 2.0)
            time.sleep(0.2)
        return {"config": config, "service": service, "recorder": recorder, "path": service.recording_path,
                "steps": steps}
    finally:
        robot.close()
        recorder.close()
        stop_server(server)


@pytest.fixture(scope="module")
def four_modules(tmp_path_factory):
    return _drive(tmp_path_factory.mktemp("four"), (0, 1, 2, 3))


@pytest.fixture(scope="module")
def three_modules(tmp_path_factory):
    return _drive(tmp_path_factory.mktemp("three"), (0, 1, 3), array_topic_off=True)


def _status_by_time(rec):
    return dict(zip((v for _, v in rec.series("SampleTimestamp")), (v for _, v in rec.series("Status"))))


def test_four_per_module_topics_reach_the_slip_outputs(four_modules):
    rec, service = four_modules["recorder"], four_modules["service"]
    assert service.failure_count == 0 and service.frames_published >= 0.9 * len(four_modules["steps"])
    scores = [v for _, v in rec.series("Slip/ModuleScores")]
    assert scores and all(len(v) == 4 for v in scores)
    status = _status_by_time(rec)
    t0 = min(status) - 0.02
    slipping = [t - t0 for t, s in status.items() if s.startswith("module 1 slipping")]
    assert slipping and SCRIPT.slip_start_s <= min(slipping) <= SCRIPT.slip_start_s + 0.2
    assert max(v for _, v in rec.series("Slip/Peak")) > 0.3
    degraded = rec.last("Health/DegradedInputs")
    assert not any(entry.startswith("module states") for entry in degraded), degraded


def test_three_of_four_names_the_missing_module_and_invents_none(three_modules):
    rec, service = three_modules["recorder"], three_modules["service"]
    assert service.failure_count == 0 and service.frames_published >= 0.9 * len(three_modules["steps"])
    degraded = rec.last("Health/DegradedInputs")
    assert "module states (missing back-left module)" in degraded, degraded
    assert "module states" not in degraded  # one entry per input
    assert not any(s.startswith("module ") for s in _status_by_time(rec).values())
    assert all(len(v) == 0 or max(abs(x) for x in v) == 0.0 for _, v in rec.series("Slip/ModuleScores"))


@pytest.mark.parametrize("drive", ["four_modules", "three_modules"])
def test_a_per_module_daemon_recording_replays_to_exactly_what_was_published(drive, request):
    run = request.getfixturevalue(drive)
    config, path = run["config"], run["path"]
    counts = {e.name: e.count for e in read_entries(path)}
    present = 4 if drive == "four_modules" else 3
    assert sum(counts.get("NT:" + topic, 0) > 100 for topic in TOPICS) == present  # recorded raw
    loaded = load_recording(path, config)
    result = run_like_the_daemon(loaded.replay, config, keep_telemetry=True)
    assert loaded.replay.sample_count == run["service"].frames_published
    with_modules = sum(f.sample.module_states is not None for f in loaded.replay.frames)
    assert with_modules > 100 if present == 4 else with_modules == 0
    compared, _ = compare_with_recording(loaded, result)
    assert compared > 100 * 20
