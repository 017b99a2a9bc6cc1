"""Per-module state topics (``[inputs] module_state_topics``): the daemon against a real pyntcore
server on 127.0.0.1 (four per-module publishers -> the slip outputs; three of four -> the missing
module named), and each daemon recording replayed to exactly what was published. The combiner
itself: tests/adapters/test_module_states.py."""

from __future__ import annotations

import time

import ntcore
import pytest
from wpimath.kinematics import SwerveModuleState
from wpimath.geometry import Rotation2d

from physics_core.adapters.recordings.wpilog_reader import read_entries
from physics_core.config import parse_config
from physics_core.tools.daemon import Service
from physics_core.tools.replay import load_recording, run_like_the_daemon
from physics_core.tools.sim_robot_publisher import DemoScenario, DemoScript, RobotPublisher, play, robot_clock_us

from replay_check import compare_with_recording
from service_nt_helpers import OutputRecorder, free_port, start_server, stop_server, wait_for

TOPICS = [f"/Catalyst/Swerve/Module{i}State" for i in range(4)]
TYPE = "struct:SwerveModuleState"
SCRIPT = DemoScript(slip_start_s=0.6, slip_end_s=1.2, hit_s=1.6, dark_start_s=10.0, dark_end_s=10.5,
                    stop_s=10.0, length_s=2.2)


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
