"""One drive through the in-process service against a loopback server, with the inputs going
wrong the ways they do at an event: the module states renamed in a new deploy, the yaw rate
published as a string, the camera unplugged and plugged back, the accelerometer frozen at zero,
loops duplicated, reordered and stamped backwards, then the robot silent for 10 s. The rest keeps
working, each fault is named in Health/DegradedInputs and counted in Health/RejectedInputs, the
client calls the silent service lost, and nothing non-finite is ever published."""

from __future__ import annotations

import math
import time

import ntcore
import pytest

from faults_helpers import HandRobot, Outputs, free_port, start_server, stop_server, wait_for
from physics_core.adapters.client import PhysicsClient
from physics_core.config import parse_config
from physics_core.tools.daemon import Service

PERIOD_S = 0.02
SILENCE_S = 10.0


class Drive:
    """Robot loops at 50 Hz on the server's clock; the speed swings so the wheels accelerate."""

    def __init__(self, robot: HandRobot) -> None:
        self.robot = robot
        self.loops = 0
        self.t_us = ntcore._now()
        self.published: list[int] = []

    def speed(self) -> tuple[float, float]:
        phase = 2 * math.pi * 0.5 * self.loops * PERIOD_S
        return 1.5 + 1.0 * math.sin(phase), math.pi * math.cos(phase)  # m/s, m/s^2

    def run(self, seconds: float, *, frozen: bool = False, camera: bool = True) -> None:
        for _ in range(int(round(seconds / PERIOD_S))):
            self.one(frozen=frozen, camera=camera)
            time.sleep(PERIOD_S)

    def one(self, *, frozen: bool = False, camera: bool = True, t_us: int | None = None, flush: bool = True) -> int:
        vx, ax = self.speed()
        self.t_us = max(ntcore._now(), self.t_us + 1000) if t_us is None else t_us
        self.robot.loop(self.t_us, vx_mps=vx, accel=(0.0, 0.0) if frozen else (ax, 0.0), yaw=None,
                        camera=camera and self.loops % 5 == 0, flush=flush)
        self.loops += 1
        self.published.append(self.t_us)
        return self.t_us


@pytest.fixture(scope="module")
def event(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("inputs")
    config = parse_config({"vision": [{"name": "front"}], "service": {"heartbeat_file": str(tmp / "hb")}},
                          source="faults.toml")
    port = free_port()
    server = start_server(port)
    outputs = Outputs(server)
    # the new deploy renamed the module states, and publishes the yaw rate as a string
    robot = HandRobot(server, modules_topic="/Catalyst/Swerve/ModuleStatesV2", yaw=False)
    yaw_as_text = robot.generic("/Catalyst/IMU/YawRate", "string")
    client = PhysicsClient(server)
    service = Service(config, server="127.0.0.1", port=port, strict=True)
    drive = Drive(robot)
    seen: dict = {}

    def degraded():
        return set(outputs.last("Health/DegradedInputs") or [])

    def frames_at(t_us: int) -> int:
        return outputs.series("SampleTimestamp").count(t_us / 1e6)

    with service.run_in_thread():
        assert service.wait_connected(5.0)
        for _ in range(5):
            yaw_as_text.setString("0.0", ntcore._now())
            drive.run(0.2)
        assert wait_for(lambda: frames_at(drive.t_us) == 1, 2.0)
        seen["degraded_start"] = degraded()
        seen["confidence_start"] = outputs.last("Quality/Confidence")

        robot.unplug_camera()  # the camera goes ...
        drive.run(1.0, camera=False)
        wait_for(lambda: frames_at(drive.t_us) == 1, 2.0)
        seen["confidence_dark"] = outputs.last("Quality/Confidence")
        seen["degraded_dark"] = degraded()
        robot.plug_camera()  # ... and comes back
        drive.run(0.6)
        wait_for(lambda: frames_at(drive.t_us) == 1, 2.0)
        seen["confidence_back"] = outputs.last("Quality/Confidence")

        drive.run(0.6, frozen=True)  # the accelerometer reads exactly zero while the wheels accelerate
        wait_for(lambda: frames_at(drive.t_us) == 1, 2.0)
        seen["degraded_frozen"] = degraded()
        drive.run(0.4)
        wait_for(lambda: frames_at(drive.t_us) == 1, 2.0)
        seen["degraded_unfrozen"] = degraded()

        rejected_before = outputs.last("Health/RejectedInputs")
        t_dup = drive.one()
        drive.loops -= 1
        drive.robot.x_m -= drive.speed()[0] * PERIOD_S
        drive.one(t_us=t_dup)  # the same loop delivered twice
        time.sleep(PERIOD_S)
        t_conflict = drive.one()
        drive.one(t_us=t_conflict)  # a second, different loop with the same time
        time.sleep(PERIOD_S)
        t_back = drive.one(t_us=t_dup - 40_000)  # stamped 40 ms before the last one
        time.sleep(PERIOD_S)
        t_late = drive.one(t_us=ntcore._now() + 20_000, flush=False)
        t_early = drive.one(t_us=t_late - 20_000)  # two loops arriving in the wrong order
        drive.run(0.3)
        wait_for(lambda: frames_at(drive.t_us) == 1, 2.0)
        seen["frames_dup"] = frames_at(t_dup)
        seen["frames_conflict"] = frames_at(t_conflict)
        seen["frames_back"] = frames_at(t_back)
        seen["frames_late_early"] = (frames_at(t_late), frames_at(t_early))
        seen["rejected_step"] = outputs.last("Health/RejectedInputs") - rejected_before
        seen["client_alive_before_silence"] = client.lost_reason()

        frames_before_silence = len(outputs.series("SampleTimestamp"))
        beats_before = len(outputs.series("Heartbeat"))
        time.sleep(SILENCE_S)  # the robot stops sending anything
        seen["silent_frames"] = len(outputs.series("SampleTimestamp")) - frames_before_silence
        seen["silent_beats"] = len(outputs.series("Heartbeat")) - beats_before
        seen["silent_status"] = outputs.last("Health/Status")
        seen["silent_healthy"] = outputs.last("Health/Healthy")
        seen["client_silent"] = client.lost_reason()
        seen["client_state_silent"] = client.state()

        drive.run(0.5)
        wait_for(lambda: frames_at(drive.t_us) == 1, 2.0)
        time.sleep(0.1)
        seen["client_after"] = client.lost_reason()
        seen["rejected_series"] = outputs.series("Health/RejectedInputs")
        seen["sample_times"] = outputs.series("SampleTimestamp")
        seen["non_finite"] = outputs.non_finite()
        seen["failures"] = service.failure_count
    client.close()
    robot.close()
    outputs.close()
    stop_server(server)
    return seen


def test_a_renamed_and_a_wrongly_typed_input_are_named_and_the_rest_keeps_working(event):
    assert {"module states", "yaw rate (wrong type)"} <= event["degraded_start"]
    assert "yaw rate" not in event["degraded_start"]  # one entry per input, the one that says why
    assert event["confidence_start"] is not None and event["confidence_start"] > 0.5
    assert event["failures"] == 0


def test_a_camera_that_comes_and_goes(event):
    # silence from a camera is not a fault; the confidence falls without fixes and recovers
    assert not any(name.startswith("vision") for name in event["degraded_dark"])
    assert event["confidence_dark"] < event["confidence_start"]
    assert event["confidence_back"] > event["confidence_dark"]


def test_an_accelerometer_frozen_at_zero_is_named_and_clears(event):
    assert "accelerometer (frozen)" in event["degraded_frozen"]
    assert not any(name.startswith("accelerometer") for name in event["degraded_unfrozen"])


def test_duplicated_reordered_and_backwards_timestamps(event):
    """ntcore itself discards a value stamped before its topic's current one, so a backwards or
    overtaken loop never reaches the service (the assembler rejects those in recordings); a
    repeated time with different values does arrive, and is rejected and counted."""
    assert event["frames_dup"] == 1  # a duplicate is not a second sample
    assert event["frames_conflict"] == 1  # nor is a different loop claiming the same time
    assert event["frames_back"] == 0  # a loop stamped backwards gives no frame ...
    assert event["frames_late_early"] == (1, 0)  # ... nor does one overtaken by the next
    assert event["rejected_step"] >= 2  # the conflicting pose and speeds, counted in health
    times = event["sample_times"]
    assert all(b > a for a, b in zip(times, times[1:]))  # frames never go back in time


def test_ten_seconds_of_silence_says_stale_and_the_client_calls_the_service_lost(event):
    assert event["client_alive_before_silence"] is None
    assert event["silent_frames"] == 0
    assert event["silent_beats"] >= 0.8 * SILENCE_S * 10  # Health/* and Heartbeat at 10 Hz
    status = event["silent_status"]
    assert status.startswith("stale - no drivetrain sample for ")
    assert float(status.split(" for ")[1].split()[0]) >= SILENCE_S - 0.5
    assert event["silent_healthy"] is False
    assert event["client_silent"].startswith("lost - sample ")
    assert event["client_state_silent"] is None
    assert event["client_after"] is None  # and it comes back


def test_rejections_are_counted_and_nothing_non_finite_is_published(event):
    series = event["rejected_series"]
    assert series == sorted(series) and series[-1] > 0
    assert event["non_finite"] == []
