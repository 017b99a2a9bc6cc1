"""An emulated roboRIO for the fault suite and the soak: its own FPGA clock, an NT4 server on
loopback that can be killed and restarted, a simulated Catalyst drive published every 20 ms, and
a robot-side reader of everything the service publishes.

The clock is the point: on a real robot a reboot restarts the FPGA clock, and the NT server's
time (what the service stamps samples with) restarts with it. ``RobotClock`` makes this
process's NT clock the emulated one (robotpy's simulated HAL: the time sync follows it too), and it
cannot be undone, so this module runs in its own process (``python faults_roborio.py restarts
...``) or in a benchmark process, never inside pytest.

Run as a script it plays the restart scenario: ``ROUNDS`` reboots, each a server stopped and
started again on the same port with the FPGA clock back at zero, printing one JSON line per
round (how long until the service's frames for the new boot came back, how many, any non-finite
value) and a final ``{"done": ...}`` line.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import threading
import time
from collections import deque
from dataclasses import dataclass, field

import ntcore

from physics_core.adapters.client import PhysicsClient
from physics_core.config import parse_config
from physics_core.core.types import PhysicsSample, Pose2, Vector2
from physics_core.tools.sim_robot_publisher import DemoScenario, RobotPublisher, battery_model

#: The config both ends use: a front camera, the default topics, a flight time for Launch/*.
FAULT_CONFIG_DOC = {"vision": [{"name": "front"}], "launch": {"flight_time_s": 0.8}}
OUTPUT_ROOT = "/Catalyst/Physics/"
#: How much earlier each emulated boot's clock starts than the previous one's (s).
REBOOT_STEP_S = 5.0


def fault_config(**extra):
    doc = dict(FAULT_CONFIG_DOC)
    doc.update(extra)
    return parse_config(doc, source="faults.toml")


class RobotClock:
    """The emulated FPGA clock: robotpy's simulated HAL, which makes ntcore's clock (value times
    and the time sync both) the HAL's FPGA time, and can restart it at zero like a reboot."""

    def __init__(self) -> None:
        import hal
        import hal.simulation

        self._sim = hal.simulation
        if not hal.initialize(500, 0):
            raise RuntimeError("RobotClock: the simulated HAL did not initialize")

    def now_us(self) -> int:
        return ntcore._now()

    def reboot(self, uptime_us: int = 0) -> None:
        """The roboRIO restarted: FPGA time starts again, ``uptime_us`` after its boot (robot
        code publishes some seconds in). Call it while the server is down, as a reboot is."""
        self._sim.restartTiming()
        if uptime_us:
            self._sim.pauseTiming()
            self._sim.stepTiming(uptime_us)
            self._sim.resumeTiming()

    def close(self) -> None:
        pass


@dataclass
class OutputWatch:
    """Robot side: counts what the service publishes under its root, without keeping it all."""

    frames: int = 0
    heartbeats: int = 0
    last_heartbeat: int | None = None
    last_sample_s: float | None = None
    last_status: str = ""
    statuses_seen: set = field(default_factory=set)
    nonfinite: list = field(default_factory=list)
    topics: set = field(default_factory=set)
    values: int = 0
    dropped_inputs: int | None = None
    #: the recent SampleTimestamp values (s), to tell this boot's frames from values re-sent
    sample_times: deque = field(default_factory=lambda: deque(maxlen=2000))

    def __post_init__(self) -> None:
        self.lock = threading.Lock()

    def on_value(self, name: str, value: object) -> None:
        with self.lock:
            self.values += 1
            self.topics.add(name)
            suffix = name[len(OUTPUT_ROOT):]
            numbers = value if isinstance(value, (list, tuple)) else (value,)
            for number in numbers:
                if isinstance(number, float) and not math.isfinite(number) and len(self.nonfinite) < 20:
                    self.nonfinite.append((name, number))
            if suffix == "SampleTimestamp":
                self.frames += 1
                self.last_sample_s = value
                self.sample_times.append(value)
            elif suffix == "Heartbeat":
                self.heartbeats += 1
                self.last_heartbeat = value
            elif suffix == "Health/Status":
                self.last_status = value
                self.statuses_seen.add(value.split(" - ")[0])
            elif suffix == "Health/DroppedInputs":
                self.dropped_inputs = value


class EmulatedRobot:
    """A roboRIO: server, clock, publishers and reader; ``boot()`` / ``shutdown()`` may repeat."""

    def __init__(self, config, port: int, *, clock: RobotClock | None = None, seed: int = 7) -> None:
        self.config = config
        self.port = port
        self.clock = clock
        self.scenario = DemoScenario(config, seed=seed, repeat=True)
        self.server: ntcore.NetworkTableInstance | None = None
        self.publisher: RobotPublisher | None = None
        self.watch = OutputWatch()
        self.camera_on = True
        self.freeze_accelerometer = False
        self._sub = None
        self._listener = None
        self._raw_pose = None
        self.client: PhysicsClient | None = None
        self._loop = 0
        self.last_t_us: int | None = None

    def now_us(self) -> int:
        return self.clock.now_us() if self.clock is not None else ntcore._now()

    def boot(self) -> None:
        server = ntcore.NetworkTableInstance.create()
        server.startServer("", "127.0.0.1", 0, self.port)
        self.server = server
        self.publisher = RobotPublisher(server, self.config)
        self._raw_pose = server.getTopic(self.config.input_topic("pose")).genericPublish(
            "struct:Pose2d", ntcore.PubSubOptions(sendAll=True, keepDuplicates=True)
        )
        self._sub = ntcore.MultiSubscriber(
            server, [OUTPUT_ROOT], ntcore.PubSubOptions(sendAll=True, keepDuplicates=True, pollStorage=1000)
        )
        self._listener = ntcore.NetworkTableListener.createListener(
            self._sub, ntcore.EventFlags.kValueRemote, self._on_value
        )
        self.client = PhysicsClient(server)

    def _on_value(self, event: ntcore.Event) -> None:
        data = event.data
        self.watch.on_value(data.topic.getName(), data.value.value())

    def shutdown(self) -> None:
        """The robot goes away: listener closed first (a live one aborts the process at exit)."""
        if self._listener is not None:
            self._listener.close()
            self._listener = None
        if self.client is not None:
            self.client.close()
            self.client = None
        if self.publisher is not None:
            self.publisher.close()
            self.publisher = None
        self._raw_pose = None
        self._sub = None
        if self.server is not None:
            self.server.stopServer()
            ntcore.NetworkTableInstance.destroy(self.server)
            self.server = None

    def service_connected(self) -> bool:
        return self.server is not None and any(
            c.remote_id.startswith("physics-core") for c in self.server.getConnections()
        )

    def loop(self, *, bad: str | None = None, t_us: int | None = None) -> int:
        """One robotPeriodic(): every input stamped with one capture time, then flush.
        ``bad``: ``"nan_pose"`` (a NaN x), ``"short_pose"`` (a Pose2d struct of 10 bytes),
        ``"nan_accel"`` (the accelerometer only). Returns the capture time (us)."""
        step = self.scenario.step()
        self._loop += 1
        t_us = self.now_us() if t_us is None else t_us
        sample = step.sample
        if self.freeze_accelerometer:
            sample = _with(sample, robot_acceleration_mps2=Vector2(0.0, 0.0))
        if bad == "nan_pose":
            sample = _with(sample, pose=Pose2(math.nan, sample.pose.y_m, sample.pose.heading_rad))
        elif bad == "nan_accel":
            sample = _with(sample, robot_acceleration_mps2=Vector2(math.nan, 0.0))
        battery_v, current_a = battery_model(sample)
        if step.vision is not None and self.camera_on:
            latency_us = 30_000
            self.publisher.publish_vision("front", step.vision, t_us - latency_us, 30.0)
        pose_publisher = self.publisher.pose
        if bad == "short_pose":  # this loop's pose goes out as 10 bytes under struct:Pose2d
            self.publisher.pose = _ShortStruct(self._raw_pose)
        try:
            self.publisher.publish(sample, t_us, battery_v=battery_v, current_a=current_a)
        finally:
            self.publisher.pose = pose_publisher
        self.publisher.flush()
        self.last_t_us = t_us
        self._last = (sample, t_us, battery_v, current_a)
        return t_us

    def repeat_last(self) -> None:
        """The last loop's inputs published again, same values and time (a duplicate)."""
        sample, t_us, battery_v, current_a = self._last
        self.publisher.publish(sample, t_us, battery_v=battery_v, current_a=current_a)
        self.publisher.flush()


class _ShortStruct:
    """Stands in for a struct publisher and sends 10 bytes instead of the value."""

    def __init__(self, raw) -> None:
        self.raw = raw

    def set(self, _value, t_us: int) -> None:
        self.raw.setRaw(b"\x00" * 10, t_us)


def _with(sample: PhysicsSample, **changes) -> PhysicsSample:
    fields = {
        "timestamp_s": sample.timestamp_s,
        "pose": sample.pose,
        "robot_speeds": sample.robot_speeds,
        "module_states": sample.module_states,
        "robot_acceleration_mps2": sample.robot_acceleration_mps2,
        "yaw_rate_rad_per_s": sample.yaw_rate_rad_per_s,
    }
    fields.update(changes)
    return PhysicsSample(**fields)


# --- the restart scenario, as a subprocess -------------------------------------------------------


def play_restarts(port: int, rounds: int, *, min_frames: int, resume_timeout_s: float, down_s: float) -> int:
    """Reboot ``rounds`` times; print one JSON line per round. Exit 0 when it ran to the end.

    Each boot's clock starts ``REBOOT_STEP_S`` earlier than the last one's did, so the clock
    seen after a reconnect is always well behind the last one before it, as after a real reboot
    (minutes of uptime lost, a second or so to reconnect)."""
    config = fault_config()
    clock = RobotClock()
    robot = EmulatedRobot(config, port, clock=clock)
    period_s = 0.02
    for index in range(rounds):
        if index:
            robot.shutdown()
            time.sleep(down_s)
        clock.reboot(int((rounds - index) * REBOOT_STEP_S * 1e6))
        robot.boot()
        started = time.monotonic()
        first_t_us = None
        published: set[int] = set()
        ours = 0  # frames of this boot's samples (a re-sent value from before is not one)
        resumed_s = None
        statuses = set()
        false_states = 0  # robot code handed an estimate from before this boot as current
        next_loop = started
        while True:
            now = time.monotonic()
            if now >= next_loop:
                t_us = robot.loop()
                published.add(t_us)
                first_t_us = first_t_us or t_us
                next_loop += period_s
                state = robot.client.state()
                if state is not None and round(state.timestamp_s * 1e6) not in published:
                    false_states += 1
            with robot.watch.lock:
                fresh = list(robot.watch.sample_times)
                robot.watch.sample_times.clear()
                statuses.add(robot.watch.last_status.split(" - ")[0])
            mine = sum(1 for v in fresh if round(v * 1e6) in published)
            ours += mine
            if resumed_s is None and mine:
                resumed_s = now - started
            elapsed = now - started
            if resumed_s is not None and ours >= min_frames:
                break
            if elapsed >= resume_timeout_s:
                break
            time.sleep(0.002)
        with robot.watch.lock:
            line = {
                "round": index,
                "resumed_s": resumed_s,
                "frames": ours,
                "loops": len(published),
                "boot_clock_s": first_t_us / 1e6,
                "last_sample_s": robot.watch.last_sample_s,
                "statuses": sorted(s for s in statuses if s),
                "false_states": false_states,
                "nonfinite": [list(x) for x in robot.watch.nonfinite],
            }
        print(json.dumps(line), flush=True)
    robot.shutdown()
    clock.close()
    print(json.dumps({"done": rounds}), flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="scenario", required=True)
    restarts = sub.add_parser("restarts", help="reboot the robot ROUNDS times")
    restarts.add_argument("--port", type=int, required=True)
    restarts.add_argument("--rounds", type=int, default=20)
    restarts.add_argument("--min-frames", type=int, default=10)
    restarts.add_argument("--resume-timeout-s", type=float, default=4.0)
    restarts.add_argument("--down-s", type=float, default=0.05)
    args = parser.parse_args(argv)
    return play_restarts(args.port, args.rounds, min_frames=args.min_frames,
                         resume_timeout_s=args.resume_timeout_s, down_s=args.down_s)


if __name__ == "__main__":
    sys.exit(main())
