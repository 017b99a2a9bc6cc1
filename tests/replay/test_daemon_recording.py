"""Replaying a daemon recording reproduces what the daemon published, frame for frame.

A real pyntcore server on 127.0.0.1 plays the robot (the demo's slip, hit and camera blackout on
a seeded simulated robot), ``physics-core run --record`` publishes and records, and
``physics-core replay``'s loader and runner are then checked against the recorded outputs: every
core, extension and launch output of every frame, bit for bit.
"""

from __future__ import annotations

import time

import ntcore
import pytest

from physics_core.config import parse_config
from physics_core.tools.daemon import Service
from physics_core.tools.replay import load_recording, run_like_the_daemon
from physics_core.tools.sim_robot_publisher import DemoScenario, DemoScript, RobotPublisher, play, robot_clock_us
from loopback import free_port, start_server  # noqa: E402
from replay_check import compare_with_recording

@pytest.fixture(scope="module")
def daemon_recording(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("daemon")
    config = parse_config(
        {
            "vision": [{"name": "front"}],
            "launch": {"flight_time_s": 0.8},
            "service": {"heartbeat_file": str(tmp / "heartbeat")},
            "mechanism": [{"name": "Elevator", "kind": "linear", "mass_kg": 8.0, "mount_m": [0.1, 0.0, 0.2]}],
        },
        source="daemon-test.toml",
    )
    port = free_port()
    server = start_server(port)
    robot = RobotPublisher(server, config)
    script = DemoScript(slip_start_s=0.6, slip_end_s=1.0, hit_s=1.4, dark_start_s=1.7, dark_end_s=2.2,
                        stop_s=10.0, length_s=2.6)
    service = Service(config, server="127.0.0.1", port=port, record_dir=tmp / "rec", strict=True)
    try:
        with service.run_in_thread():
            assert service.wait_connected(5.0), "the service never connected to the loopback server"
            play(DemoScenario(config, script=script), robot, base_us=robot_clock_us())
            deadline = time.monotonic() + 2.0
            while time.monotonic() < deadline and service.frames_published < 120:
                time.sleep(0.02)
            time.sleep(0.3)
        path = service.recording_path
    finally:
        robot.close()
        server.stopServer()
        ntcore.NetworkTableInstance.destroy(server)
    return config, path, service.frames_published


def test_replaying_a_daemon_recording_reproduces_every_published_output(daemon_recording):
    config, path, published = daemon_recording
    loaded = load_recording(path, config)
    result = run_like_the_daemon(loaded.replay, config, keep_telemetry=True)
    assert loaded.replay.sample_count == published > 100
    stamps = sorted(dict(loaded.outputs["SampleTimestamp"]))
    assert [round(f.sample.timestamp_s * 1e6) for f in loaded.replay.frames] == stamps
    compared, suffixes = compare_with_recording(loaded, result)
    assert {"Quality/Confidence", "Slip/Peak", "Collision/Timestamp", "Mass/CenterOfMass",
            "Stability/TipMarginMeters", "Launch/Pose", "Constraints/SpeedScale"} <= suffixes
    assert compared > 100 * 30
    assert result.collisions == 1  # the scripted hit, once

