"""The service when things go wrong: bad values, the server going away, the robot clock going
back, SIGTERM, and the systemd notify protocol. Real loopback pyntcore servers throughout."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time

import ntcore
import pytest
import structlog
from structlog.testing import capture_logs

from physics_core.adapters import structs
from physics_core.config import parse_config
from physics_core.tools import daemon, sd_notify
from physics_core.tools.daemon import Service, team_addresses, team_to_address
from physics_core.tools.sim_robot_publisher import DemoScenario, DemoScript, RobotPublisher, play, robot_clock_us
from service_nt_helpers import OutputRecorder, free_port, start_server, stop_server, wait_for

QUIET = {"battery_voltage": "", "total_current": ""}


def small_config(tmp_path, **extra):
    doc = {"inputs": dict(QUIET), "service": {"heartbeat_file": str(tmp_path / "heartbeat")}}
    doc.update(extra)
    return parse_config(doc, source="test.toml")


GOOD_MODULES = [(1.0, 0.0)] * 4


class RawRobot:
    """Robot code that publishes exactly the bytes and types a test chooses."""

    def __init__(self, inst, config):
        opts = ntcore.PubSubOptions(keepDuplicates=True, sendAll=True)
        topic = config.input_topic
        self.inst = inst
        self.pose = inst.getRawTopic(topic("pose")).publish("struct:Pose2d", opts)
        self.speeds = inst.getRawTopic(topic("chassis_speeds")).publish("struct:ChassisSpeeds", opts)
        self.modules = inst.getRawTopic(topic("module_states")).publish("struct:SwerveModuleState[]", opts)
        self.accel = inst.getRawTopic(topic("acceleration")).publish("struct:Translation2d", opts)
        self.yaw = inst.getStringTopic(topic("yaw_rate")).publish(opts)  # the wrong type on purpose

    def loop(self, t_us, *, x=0.0, pose_bytes=None, modules=GOOD_MODULES, accel=(0.1, 0.0)):
        self.pose.set(pose_bytes if pose_bytes is not None else structs.encode_pose2d((x, 0.0, 0.0)), t_us)
        self.speeds.set(structs.encode_chassis_speeds((1.0, 0.0, 0.0)), t_us)
        self.modules.set(structs.encode_module_states(modules), t_us)
        self.accel.set(structs.encode_translation2d(accel), t_us)
        self.yaw.set("fast", t_us)
        self.inst.flush()

    def close(self):
        for publisher in (self.pose, self.speeds, self.modules, self.accel, self.yaw):
            publisher.close()


def run_loops(robot, count, start_us, **kwargs):
    for i in range(count):
        robot.loop(start_us + i * 20_000, x=0.02 * i, **kwargs)
        time.sleep(0.02)
    return start_us + count * 20_000


def test_bad_values_are_dropped_named_and_never_published_as_nan(tmp_path, nt_server):
    server, port = nt_server
    config = small_config(tmp_path)
    recorder = OutputRecorder(server)
    robot = RawRobot(server, config)
    service = Service(config, server="127.0.0.1", port=port, strict=True, extensions=[])
    try:
        with capture_logs() as logs, service.run_in_thread():
            assert service.wait_connected(5.0)
            time.sleep(0.3)
            t_us = run_loops(robot, 10, robot_clock_us())
            # NaN acceleration, three modules, a 16-byte pose every other loop
            for i in range(10):
                robot.loop(t_us, x=0.5, accel=(math.nan, 0.0), modules=GOOD_MODULES[:3],
                           pose_bytes=b"\0" * 16 if i % 2 else None)
                t_us += 20_000
                time.sleep(0.02)
            assert wait_for(lambda: "pose (invalid)" in (recorder.last("Health/DegradedInputs") or []), 2.0)
            during = set(recorder.last("Health/DegradedInputs"))
            frames_during = service.frames_published
            run_loops(robot, 30, t_us)  # bad values stay named for 0.5 s, then clear
            assert wait_for(lambda: "accelerometer (invalid)" not in (recorder.last("Health/DegradedInputs") or []), 2.0)
            after = set(recorder.last("Health/DegradedInputs"))
        assert {"accelerometer (invalid)", "module states (wrong count)", "yaw rate (wrong type)", "pose (invalid)"} <= during
        assert "yaw rate (wrong type)" in after and not after & {"accelerometer (invalid)", "module states (wrong count)", "pose (invalid)"}
        assert recorder.last("Health/Healthy") is False  # the yaw rate is still the wrong type
        # the estimate carried on: 10 + 5 good-pose loops + 30 published, the 5 bad poses dropped
        assert service.frames_published == 45 and frames_during >= 10
        for name, series in recorder.values.items():
            for _, value in series:
                values = value if isinstance(value, (list, tuple)) else [value]
                assert all(math.isfinite(v) for v in values if isinstance(v, float)), name
        assert "/Catalyst/Physics/Launch/MissRadiusMeters" not in recorder.types  # no flight time set
        dropped = [e for e in logs if e["event"] == "input_dropped"]
        named = {e["input"] for e in dropped}
        assert {"accelerometer", "module states", "yaw rate", "pose"} <= named
        wrong_type = next(e for e in dropped if e["input"] == "yaw rate")
        assert wrong_type["reason"] == "wrong NT type: expected double or float, got string"
    finally:
        robot.close()
        recorder.close()


def test_the_server_stopped_and_restarted_is_survived(tmp_path):
    port = free_port()
    config = small_config(tmp_path)
    server = start_server(port)
    robot = RobotPublisher(server, config)
    service = Service(config, server="127.0.0.1", port=port, strict=True, extensions=[])
    script = DemoScript(length_s=100.0)
    try:
        with service.run_in_thread():
            assert service.wait_connected(5.0)
            scenario = DemoScenario(config, script=script)
            play(scenario, robot, base_us=robot_clock_us(), until_s=0.4)
            frames_before = service.frames_published
            assert frames_before > 10
            robot.close()
            stop_server(server)
            server = None
            assert wait_for(lambda: not service.connected, 3.0)
            time.sleep(0.3)  # the robot is off: the service keeps running, saying stale
            refreshes = service.stale_refreshes
            assert refreshes >= 2
            server = start_server(port)
            recorder = OutputRecorder(server)
            robot = RobotPublisher(server, config)
            assert wait_for(lambda: service.connected, 5.0)
            time.sleep(0.3)
            play(scenario, robot, base_us=robot_clock_us() - int(0.4e6), until_s=1.0)
            assert wait_for(lambda: recorder.series("SampleTimestamp"), 2.0)
            assert service.frames_published > frames_before + 10
            assert recorder.last("Heartbeat") > service.heartbeat - 5
            assert service.clock_resets == 0
            recorder.close()
    finally:
        robot.close()
        if server is not None:
            stop_server(server)


def test_a_robot_clock_that_goes_back_resets_the_estimate(tmp_path):
    """A roboRIO reboot: the NT server restarts and its clock starts again far behind."""
    port = free_port()
    config = small_config(tmp_path)
    server = start_server(port)
    robot = RobotPublisher(server, config)
    service = Service(config, server="127.0.0.1", port=port, strict=True, extensions=[])
    recorder = None
    try:
        with capture_logs() as logs, service.run_in_thread():
            assert service.wait_connected(5.0)
            time.sleep(0.3)
            play(DemoScenario(config), robot, base_us=robot_clock_us() + 100_000_000, until_s=0.5)
            assert wait_for(lambda: service.frames_published >= 20, 2.0)
            before = service.core.state().timestamp_s
            robot.close()
            stop_server(server)
            server = start_server(port)
            recorder = OutputRecorder(server)
            robot = RobotPublisher(server, config)
            assert wait_for(lambda: service.connected, 5.0)
            time.sleep(0.3)
            play(DemoScenario(config, seed=7), robot, base_us=robot_clock_us(), until_s=0.5)
            assert wait_for(lambda: (recorder.last("SampleTimestamp") or before) < before, 2.0)
            statuses = [v for _, v in recorder.series("Health/Status")]
        assert service.clock_resets == 1 and service.core.clock_reset_count == 1
        assert "reset - robot clock went back" in statuses
        assert any(e["event"] == "robot_clock_reset" for e in logs)
        assert recorder.last("SampleTimestamp") < before - 90
    finally:
        robot.close()
        if recorder is not None:
            recorder.close()
        stop_server(server)


def test_sigterm_gives_exit_0_with_json_logs(tmp_path, nt_server):
    server, port = nt_server
    heartbeat = tmp_path / "heartbeat"
    config_file = tmp_path / "robot.toml"
    config_file.write_text(
        f'[network]\nserver = "127.0.0.1"\nport = {port}\n[service]\nheartbeat_file = "{heartbeat}"\n'
    )
    recorder = OutputRecorder(server)  # the server lists a client's topics once someone subscribes
    process = subprocess.Popen(
        [sys.executable, "-m", "physics_core.tools.cli", "run", "--config", str(config_file)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        assert wait_for(lambda: len(recorder.series("Heartbeat")) >= 3, 30.0), "never published"
        assert wait_for(heartbeat.exists, 5.0)
        process.send_signal(signal.SIGTERM)
        out, err = process.communicate(timeout=15)
    finally:
        recorder.close()
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 0, err
    events = [json.loads(line)["event"] for line in out.splitlines() if line.startswith("{")]
    assert "nt_connected" in events and "stop_requested" in events and events[-1] == "service_stopped"
    assert "terminate called" not in err


def test_ready_and_watchdog_reach_systemd_from_the_loop(tmp_path, nt_server, monkeypatch):
    server, port = nt_server
    address = str(tmp_path / "notify.sock")
    receiver = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    receiver.bind(address)
    receiver.settimeout(0.05)
    monkeypatch.setenv("NOTIFY_SOCKET", address)
    monkeypatch.setenv("WATCHDOG_USEC", "200000")
    monkeypatch.delenv("WATCHDOG_PID", raising=False)
    service = Service(small_config(tmp_path), server="127.0.0.1", port=port, strict=True, extensions=[])
    received = []
    try:
        with service.run_in_thread():
            deadline = time.monotonic() + 1.0
            while time.monotonic() < deadline:
                try:
                    received.append(receiver.recv(4096).decode())
                except TimeoutError:
                    pass
        while True:  # what stop() sent
            try:
                received.append(receiver.recv(4096).decode())
            except TimeoutError:
                break
    finally:
        receiver.close()
    assert received[0].startswith("READY=1\nSTATUS=")
    assert sum(message == "WATCHDOG=1" for message in received) >= 4  # every half interval
    assert "STOPPING=1" in received[-3:]


def test_sd_notify_is_a_no_op_without_systemd():
    assert sd_notify.notify("READY=1", environ={}) is False
    assert sd_notify.watchdog_interval_s({}) is None
    assert sd_notify.watchdog_interval_s({"WATCHDOG_USEC": "5000000", "WATCHDOG_PID": "1"}) is None
    assert sd_notify.watchdog_interval_s({"WATCHDOG_USEC": "5000000"}) == 5.0


def test_sd_notify_reaches_an_abstract_socket():
    name = f"physics-core-test-{os.getpid()}"
    receiver = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    receiver.bind("\0" + name)
    try:
        assert sd_notify.notify("WATCHDOG=1", environ={"NOTIFY_SOCKET": "@" + name})
        assert receiver.recv(100) == b"WATCHDOG=1"
    finally:
        receiver.close()


@pytest.mark.parametrize("team, address", [(12, "10.0.12.2"), (122, "10.1.22.2"), (1212, "10.12.12.2"),
                                           (3456, "10.34.56.2"), (25599, "10.255.99.2"), (1, "10.0.1.2")])
def test_team_to_address(team, address):
    assert team_to_address(team) == address


def test_team_addresses_and_bad_team_numbers():
    assert team_addresses(1234) == ["10.12.34.2", "172.22.11.2", "roboRIO-1234-FRC.local", "roboRIO-1234-FRC.lan"]
    for bad in (0, -5, 25600, 12.5, True, "1234"):
        with pytest.raises(ValueError, match="team: must be a team number from 1 to 25599"):
            team_to_address(bad)




def test_no_server_anywhere_is_a_one_line_config_error(tmp_path):
    config = parse_config({}, source="robot.toml")
    with pytest.raises(daemon.ConfigurationError, match=r"^robot.toml: network: no NT server; pass --server HOST or --team N"):
        Service(config, extensions=[])


def test_run_without_a_server_exits_2(tmp_path, capsys):
    config_file = tmp_path / "robot.toml"
    config_file.write_text("[robot]\nmass_kg = 50\n")
    from physics_core.tools.cli import main

    assert main(["run", "--config", str(config_file)]) == 2
    assert "no NT server" in capsys.readouterr().out
    structlog.reset_defaults()
