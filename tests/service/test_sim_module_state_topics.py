"""``physics-core sim --config FILE`` with ``[inputs] module_state_topics`` publishes each module on
its own ``struct:SwerveModuleState`` topic (the array otherwise), so the daemon run with the same
file gets module states: the ``sim`` process on a loopback port, the real ``Service`` against it."""

from __future__ import annotations

import ntcore
import pytest
from loopback import nt_client, sim_process
from physics_core.config import DEFAULT_INPUT_TOPICS, load_config, parse_config
from physics_core.tools.daemon import Service
from physics_core.tools.wiring import build_extensions
from physics_core.tools.sim_robot_publisher import (
    PerModuleStatePublisher,
    RobotPublisher,
)
from service_nt_helpers import (
    OutputRecorder,
    free_port,
    start_server,
    stop_server,
    wait_for,
)

MODULE_TOPICS = [
    "/Robot/Drive/FrontLeftState",
    "/Robot/Drive/FrontRightState",
    "/Robot/Drive/BackLeftState",
    "/Robot/Drive/BackRightState",
]
ARRAY_TOPIC = DEFAULT_INPUT_TOPICS["module_states"]


class SampleCollector:
    """A frame extension that keeps each frame's sample (the daemon's own frames, not a replay)."""

    name = "sample-collector"

    def __init__(self) -> None:
        self.samples = []

    def input_topics(self):
        return ()

    def step(self, frame):
        self.samples.append(frame.sample)
        return ()


def _per_module_file(tmp_path):
    path = tmp_path / "per-module.toml"
    listed = ", ".join(f'"{topic}"' for topic in MODULE_TOPICS)
    path.write_text(
        f"[inputs]\nmodule_state_topics = [{listed}]\n\n"
        f'[service]\nheartbeat_file = "{tmp_path / "heartbeat"}"\n'
    )
    return path


def test_the_sim_publishes_per_module_topics_the_daemon_combines_into_every_frame(tmp_path):
    config_path = _per_module_file(tmp_path)
    config = load_config(config_path)
    port = free_port()
    collector = SampleCollector()
    service = Service(config, server="127.0.0.1", port=port, strict=True,
                      extensions=build_extensions(config) + [collector])
    with sim_process(port, "--config", str(config_path)) as sim, \
            nt_client("sim-module-topics-test", port) as client:
        outputs = OutputRecorder(client)
        announced = ntcore.MultiSubscriber(client, ["/"], ntcore.PubSubOptions(topicsOnly=True))  # every topic
        try:
            assert wait_for(lambda: all(client.getTopic(t).exists() for t in MODULE_TOPICS), 10.0), (
                "the sim never announced its per-module topics")
            types = [client.getTopic(t).getTypeString() for t in MODULE_TOPICS]
            assert types == ["struct:SwerveModuleState"] * 4
            assert not client.getTopic(ARRAY_TOPIC).exists()  # the array is not published as well
            with service.run_in_thread():
                assert service.wait_connected(5.0), "the service never connected to the sim"
                assert wait_for(lambda: len(collector.samples) >= 100, 10.0), (
                    f"only {len(collector.samples)} frames from the sim")
                assert wait_for(lambda: outputs.last("Health/DegradedInputs") is not None, 2.0)
                degraded = outputs.last("Health/DegradedInputs")
            assert sim.process.poll() is None, sim.process.stderr.read()[-2000:]
        finally:
            outputs.close()
            announced.close()
    assert sim.returncode == 0, sim.stderr[-2000:]
    assert service.failure_count == 0
    # The first frames may come before every module's first value (the combiner waits for all four).
    later = collector.samples[10:]
    assert later and all(s.module_states is not None and len(s.module_states) == 4 for s in later)
    assert any(abs(m.speed_mps) > 0.5 for s in later for m in s.module_states), "the modules never moved"
    assert not any(entry.startswith("module states") for entry in degraded), degraded
    started = next(line for line in sim.stdout.splitlines() if '"sim_started"' in line)
    assert all(topic in started for topic in MODULE_TOPICS) and ARRAY_TOPIC not in started


def test_each_module_goes_on_its_own_topic_at_the_loops_time_and_the_array_stays_without_them():
    from wpimath.geometry import Rotation2d
    from wpimath.kinematics import SwerveModuleState

    port = free_port()
    server = start_server(port)
    opts = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True)
    try:
        per_module = RobotPublisher(server, parse_config({"inputs": {"module_state_topics": MODULE_TOPICS}}))
        assert isinstance(per_module.modules, PerModuleStatePublisher)
        assert per_module.input_topics()[2:6] == MODULE_TOPICS
        subs = [server.getStructTopic(t, SwerveModuleState).subscribe(SwerveModuleState(), opts)
                for t in MODULE_TOPICS]
        states = [SwerveModuleState(1.0 + i, Rotation2d(0.1 * i)) for i in range(4)]
        per_module.modules.set(states, 1_234_567)
        got = [sub.getAtomic() for sub in subs]
        assert [g.time for g in got] == [1_234_567] * 4
        assert [g.value.speed for g in got] == [1.0, 2.0, 3.0, 4.0]
        assert [g.value.angle.radians() for g in got] == pytest.approx([0.0, 0.1, 0.2, 0.3])
        with pytest.raises(ValueError, match="got 3 module states, expected 4"):
            per_module.modules.set(states[:3], 1_234_600)
        for sub in subs:
            sub.close()
        per_module.close()
        array = RobotPublisher(server, parse_config({}))
        assert not isinstance(array.modules, PerModuleStatePublisher)
        assert ARRAY_TOPIC in array.input_topics()
        assert server.getTopic(ARRAY_TOPIC).getTypeString() == "struct:SwerveModuleState[]"
        array.close()
    finally:
        stop_server(server)
