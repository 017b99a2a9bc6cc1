"""``physics-core demo``: the embedded default, with no config, robot or network.

An NT4 server on a free loopback port stands in for the roboRIO; a simulated Catalyst robot
(``SimulatedRobot`` with realistic sensors) publishes every input on it the way the README tells
robot code to; the service runs against it as on a coprocessor; and a robot-side reader
(``physics_core.adapters.client``) watches what comes back. It prints, in a few lines, what the
service saw and when: the wheel it named, the hit, the confidence falling while the camera is
dark and recovering when it returns.
"""

from __future__ import annotations

import argparse
import socket
import threading
import time

import ntcore

from physics_core.adapters.client import PhysicsClient
from physics_core.config import parse_config

DEFAULT_SECONDS = 14.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--seconds", type=float, default=DEFAULT_SECONDS, metavar="S",
        help=f"how long the simulated robot drives (default {DEFAULT_SECONDS:g}; the whole script)",
    )


def demo_config():
    """The guide's example robot with one camera, a flight time and an elevator."""
    return parse_config(
        {
            "vision": [{"name": "front"}],
            "launch": {"flight_time_s": 0.8},
            "mechanism": [{"name": "Elevator", "kind": "linear", "mass_kg": 8.0, "mount_m": [0.1, 0.0, 0.2]}],
            "service": {"summary_interval_s": 3600.0},
        },
        source="<demo>",
    )


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class _Narrator:
    """Watches the robot-side client every loop and prints the moments worth a line."""

    def __init__(self, client: PhysicsClient, t0_s: float) -> None:
        self.client = client
        self.t0_s = t0_s
        self.lines: list[str] = []
        self._named_slip = False
        self._collision_t: float | None = None
        self._dark = False
        self._dark_start_conf: float | None = None
        self._dark_low: float | None = None
        self._recovering = False
        self._last_periodic = -1.0

    def say(self, text: str) -> None:
        self.lines.append(text)
        print(text, flush=True)

    def watch(self, step) -> None:
        t = step.timestamp_s
        if step.event:
            self.say(f"  t={t:5.2f} s  robot: {step.event}")
            if step.event.startswith("camera goes dark"):
                self._dark = True
                state = self.client.state()
                self._dark_start_conf = state.quality.confidence if state else None
                self._dark_low = self._dark_start_conf
            if step.event.startswith("camera sees tags again"):
                self._dark = False
                self._recovering = True
                if self._dark_start_conf is not None and self._dark_low is not None:
                    self.say(
                        f"  t={t:5.2f} s  service: confidence fell from {self._dark_start_conf:.2f} "
                        f"to {self._dark_low:.2f} while the camera was dark"
                    )
        state = self.client.state()
        analysis = self.client.analysis()
        if state is None or analysis is None:
            return
        if analysis.worst_module >= 0 and analysis.is_slipping and not self._named_slip:
            self._named_slip = True
            self.say(f"  t={t:5.2f} s  service: {analysis.describe()} (Slip/WorstModule = {analysis.worst_module})")
        if not analysis.is_slipping and self._named_slip and analysis.peak_slip < 0.3:
            self._named_slip = False
            self.say(f"  t={t:5.2f} s  service: wheels agree again (Status {analysis.describe()!r})")
        collision = analysis.last_collision
        if collision is not None and collision.timestamp_s != self._collision_t:
            self._collision_t = collision.timestamp_s
            self.say(
                f"  t={t:5.2f} s  service: collision {collision.magnitude_mps2:.1f} m/s^2 "
                f"({collision.peak_force_n:.0f} N) at t={collision.timestamp_s - self.t0_s:.2f} s"
            )
        confidence = state.quality.confidence
        if self._dark and self._dark_low is not None:
            self._dark_low = min(self._dark_low, confidence)
        if self._recovering and confidence >= 0.9:
            self._recovering = False
            self.say(f"  t={t:5.2f} s  service: confidence back to {confidence:.2f} ({state.quality.level.value})")
        if t - self._last_periodic >= 2.0:
            self._last_periodic = t
            launch = self.client.launch_state()
            miss = self.client.miss_radius_m()
            self.say(
                f"  t={t:5.2f} s  service: {state.speed_mps:.2f} m/s, confidence {confidence:.2f} "
                f"{state.quality.level.value}, {self.client.status()}"
                + (f", launch miss radius {miss:.2f} m" if launch is not None and miss is not None else "")
            )


def run(args: argparse.Namespace) -> int:
    from physics_core.tools import logging_setup
    from physics_core.tools.daemon import Service
    from physics_core.tools.sim_robot_publisher import DemoScenario, DemoScript, RobotPublisher, play, robot_clock_us

    if not (args.seconds > 0):
        print(f"--seconds: must be a positive number of seconds, got {args.seconds:g}")
        return 2
    logging_setup.configure("error")  # the demo's own lines are the output; the service logs only errors
    config = demo_config()
    port = _free_port()
    server = ntcore.NetworkTableInstance.create()
    server.startServer("", "127.0.0.1", 0, port)
    robot = RobotPublisher(server, config)
    client = PhysicsClient(server)
    service = Service(config, server="127.0.0.1", port=port, heartbeat_file=_heartbeat_path())
    script = DemoScript()
    print(f"physics-core demo: a simulated robot on an NT server at 127.0.0.1:{port}, the service against it")
    print(f"  script: module {script.slip_module} slips {script.slip_start_s:g}-{script.slip_end_s:g} s, "
          f"a hit at {script.hit_s:g} s, the camera dark {script.dark_start_s:g}-{script.dark_end_s:g} s")
    try:
        with service.run_in_thread():
            started = time.monotonic()
            if not service.wait_connected(10.0):
                print("the service did not connect to the in-process server within 10 s")
                return 1
            print(f"  service connected in {time.monotonic() - started:.1f} s; driving for {args.seconds:g} s")
            time.sleep(0.3)
            scenario = DemoScenario(config, script=script)
            base_us = robot_clock_us()
            narrator = _Narrator(client, base_us / 1e6)
            stop = threading.Event()
            play(scenario, robot, base_us=base_us, until_s=min(args.seconds, script.length_s),
                 stop_event=stop, on_step=lambda step, _t_us: narrator.watch(step))
            status = client.status()
            latency = service.latency_percentiles_ms()
            print(
                f"done: {service.frames_published} frames published, "
                + (f"sample-to-publish latency median {latency[0]:.2f} ms, p99 {latency[1]:.2f} ms, " if latency else "")
                + f"{service.problem_count} bad inputs dropped; health at the end: {status}"
            )
    finally:
        client.close()
        robot.close()
        server.stopServer()
        ntcore.NetworkTableInstance.destroy(server)
    return 0


def _heartbeat_path():
    import tempfile
    from pathlib import Path

    return Path(tempfile.gettempdir()) / "physics-core-demo-heartbeat"
