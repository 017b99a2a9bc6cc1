"""The robot reboots 20 times while the service runs: an emulated roboRIO in its own process
(its FPGA clock restarting each time, the NT server on the same loopback port killed and started
again) against the in-process service. Each time the service reconnects, says the robot clock went
back, resets its estimate, and its frames for the new boot reach the robot within 2 s; robot code
is never handed an estimate from before the reboot as current, and nothing is NaN."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from faults_helpers import free_port
from faults_roborio import fault_config
from physics_core.tools.daemon import Service

ROUNDS = 20
ROBOT = Path(__file__).with_name("faults_roborio.py")


@pytest.fixture(scope="module")
def restarts(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("restarts")
    config = fault_config(service={"heartbeat_file": str(tmp / "heartbeat")})
    port = free_port()
    service = Service(config, server="127.0.0.1", port=port, strict=True, extensions=[])
    lines: list[dict] = []
    with service.run_in_thread():
        robot = subprocess.Popen(
            [sys.executable, str(ROBOT), "restarts", "--port", str(port), "--rounds", str(ROUNDS), "--min-frames", "5"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )
        timer = threading.Timer(75.0, robot.kill)  # bounded: a hang fails instead of blocking CI
        timer.start()
        try:
            for line in robot.stdout:
                if line.startswith("{"):
                    lines.append(json.loads(line))
            robot.wait(timeout=10)
        finally:
            timer.cancel()
        stderr = robot.stderr.read()
        thread_alive = service.started
        result = {
            "rc": robot.returncode, "stderr": stderr, "rounds": [x for x in lines if "round" in x],
            "done": any("done" in x for x in lines), "resets": service.clock_resets,
            "core_resets": service.core.clock_reset_count, "failures": service.failure_count,
            "frames": service.frames_published, "alive": thread_alive,
        }
    return result


def test_the_robot_side_ran_every_round(restarts):
    assert restarts["rc"] == 0, restarts["stderr"][-2000:]
    assert restarts["done"] and len(restarts["rounds"]) == ROUNDS


def test_the_service_survives_and_reconnects_every_time(restarts):
    assert restarts["alive"] and restarts["failures"] == 0
    assert all(r["frames"] >= 5 for r in restarts["rounds"]), [r["frames"] for r in restarts["rounds"]]


def test_publishing_resumes_within_2_s_of_each_restart(restarts):
    resumed = [r["resumed_s"] for r in restarts["rounds"]]
    assert all(r is not None and r < 2.0 for r in resumed), resumed


def test_each_reboot_resets_the_estimate_and_says_so(restarts):
    # the first boot is not a reset; every later one is, in the assembler and in the core
    assert restarts["resets"] == ROUNDS - 1
    assert restarts["core_resets"] == ROUNDS - 1
    assert all("reset" in r["statuses"] for r in restarts["rounds"][1:])


def test_robot_code_never_gets_an_estimate_from_before_the_reboot(restarts):
    """After a reconnect the service's last values are re-sent from the old boot: the client
    must count a sample stamped after its own clock's now as lost, not as fresh."""
    assert [r["false_states"] for r in restarts["rounds"]] == [0] * ROUNDS


def test_nothing_non_finite_reaches_the_robot(restarts):
    assert [r["nonfinite"] for r in restarts["rounds"]] == [[]] * ROUNDS
    assert all(math.isfinite(r["last_sample_s"]) for r in restarts["rounds"])


def test_a_robot_process_killed_outright_and_a_new_one_on_the_same_port(tmp_path):
    """SIGKILL: no clean NT goodbye, the socket closed by the kernel. A new robot process (its
    clock started again) on the same port gets frames back, and the reboot is a reset."""
    import signal
    import time

    config = fault_config(service={"heartbeat_file": str(tmp_path / "heartbeat")})
    port = free_port()
    service = Service(config, server="127.0.0.1", port=port, strict=True, extensions=[])
    argv = [sys.executable, str(ROBOT), "restarts", "--port", str(port), "--rounds", "1"]
    with service.run_in_thread():
        first = subprocess.Popen(argv + ["--min-frames", "100000", "--resume-timeout-s", "30"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 20.0
            while service.frames_published < 20 and time.monotonic() < deadline:
                time.sleep(0.05)
            assert service.frames_published >= 20, "the first robot never got frames"
        finally:
            first.send_signal(signal.SIGKILL)
            first.wait(timeout=10)
        frames_before = service.frames_published
        second = subprocess.run(argv + ["--min-frames", "5"], capture_output=True, text=True, timeout=30)
        assert second.returncode == 0, second.stderr[-2000:]
        round_line = json.loads(next(line for line in second.stdout.splitlines() if '"round"' in line))
        assert round_line["resumed_s"] is not None and round_line["resumed_s"] < 2.0
        assert round_line["false_states"] == 0 and round_line["nonfinite"] == []
        assert service.frames_published >= frames_before + 5
        assert service.clock_resets == 1 and service.failure_count == 0
