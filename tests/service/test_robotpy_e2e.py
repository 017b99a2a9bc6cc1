"""End to end against a real WPILib robot program in simulation (``python -m robotpy sim``).

The robot program (``robot_program/robot.py``) drives with WPILib's own swerve kinematics and
odometry, publishes the inputs as the README says, and reads the service's outputs back through
``physics_core.adapters.client``. Needs the test extra's ``wpilib`` and ``pyfrc`` (skipped, with the reason,
when they are not installed).
"""

from __future__ import annotations

import json
import math
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from physics_core.config import parse_config
from physics_core.tools.daemon import Service
from service_nt_helpers import free_port, wait_for

pytest.importorskip("wpilib", reason="the robotpy e2e test needs wpilib (pip install -e '.[test]')")
pytest.importorskip("pyfrc", reason="'python -m robotpy sim' needs pyfrc (pip install -e '.[test]')")

ROBOT = Path(__file__).parent / "robot_program" / "robot.py"


def port_open(port: int) -> bool:
    with socket.socket() as sock:
        sock.settimeout(0.2)
        return sock.connect_ex(("127.0.0.1", port)) == 0


def test_a_wpilib_robot_program_reads_the_service_back_through_the_client(tmp_path):
    port = free_port()
    result = tmp_path / "robot.jsonl"
    env = dict(os.environ, PHYSICS_CORE_E2E_PORT=str(port), PHYSICS_CORE_E2E_RESULT=str(result))
    robot = subprocess.Popen(
        [sys.executable, "-m", "robotpy", "--main", str(ROBOT), "sim", "--nogui"],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    config = parse_config(
        {"inputs": {"battery_voltage": "", "total_current": ""},
         "service": {"heartbeat_file": str(tmp_path / "heartbeat")}},
        source="e2e.toml",
    )
    try:
        assert wait_for(lambda: port_open(port) or robot.poll() is not None, 30.0), "the robot never listened"
        assert robot.poll() is None, robot.communicate()[0][-2000:]
        service = Service(config, server="127.0.0.1", port=port, strict=True, extensions=[])
        with service.run_in_thread():
            assert service.wait_connected(10.0)
            assert wait_for(lambda: service.frames_published >= 150, 20.0)
    finally:
        robot.terminate()
        try:
            log = robot.communicate(timeout=10)[0]
        except subprocess.TimeoutExpired:
            robot.kill()
            log = robot.communicate()[0]
    seen = [json.loads(line) for line in result.read_text().splitlines() if line.strip()]
    alive = [row for row in seen if row["lost"] is None]
    assert len(alive) >= 100, log[-2000:]
    late = alive[len(alive) // 2:]
    for row in late:
        assert row["speed"] == pytest.approx(row["true_speed"], abs=0.05)
        # the estimate read back is a few loops old at most (1.5 m/s is 0.03 m a loop)
        assert math.dist(row["pose"][:2], row["odometry"][:2]) < 0.25
        assert 0.0 < row["age"] < 0.5
    assert sum(row["status"] == "healthy (BALANCED)" for row in late) >= 0.9 * len(late)
    assert seen[-1]["lost"] is not None or seen[-1] is alive[-1]  # the service stopped first
    assert "Traceback" not in log
