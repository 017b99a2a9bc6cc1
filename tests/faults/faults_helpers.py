"""Helpers for the fault suite: loopback servers on free ports, bounded waits, and a robot side
that publishes hand-made values (wrong types, odd bytes, chosen timestamps) and reads every
output back."""

from __future__ import annotations

import math
import threading
import time
from pathlib import Path

import ntcore
from wpimath.geometry import Pose2d, Rotation2d, Translation2d
from wpimath.kinematics import ChassisSpeeds, SwerveModuleState

from loopback import OutputRecorder, free_port, start_server, stop_server, wait_for  # noqa: F401 (re-exported for the fault tests)

ROOT = "/Catalyst/Physics/"
ROBOT_OPTIONS = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True)


def non_finite(value) -> bool:
    values = value if isinstance(value, (list, tuple)) else [value]
    return any(isinstance(v, float) and not math.isfinite(v) for v in values)


class Outputs(OutputRecorder):
    """Every value the service publishes under its root: the recorder's listener, read as values
    without their server times (the fault tests ask what was published, not when)."""

    def __init__(self, inst: ntcore.NetworkTableInstance, prefix: str = ROOT) -> None:
        super().__init__(inst, prefix)

    def series(self, suffix: str) -> list:
        return [v for _, v in super().series(suffix)]

    def last(self, suffix: str):
        series = self.series(suffix)
        return series[-1] if series else None

    def non_finite(self) -> list[str]:
        with self.lock:
            return sorted({name for name, series in self.values.items() for _, v in series if non_finite(v)})


class HandRobot:
    """Robot code publishing the drivetrain (and whatever else a test asks for) with explicit
    capture times on the server's own clock, one flush per loop."""

    CAMERA_TOPIC = "/Catalyst/Vision/front/Pose"

    def __init__(self, inst: ntcore.NetworkTableInstance, *,
                 modules_topic: str = "/Catalyst/Swerve/ModuleStates", yaw: bool = True) -> None:
        self.inst = inst
        self.pose = inst.getStructTopic("/Catalyst/Swerve/Pose", Pose2d).publish(ROBOT_OPTIONS)
        self.speeds = inst.getStructTopic("/Catalyst/Swerve/ChassisSpeeds", ChassisSpeeds).publish(ROBOT_OPTIONS)
        self.modules = inst.getStructArrayTopic(modules_topic, SwerveModuleState).publish(ROBOT_OPTIONS)
        self.accel = inst.getStructTopic("/Catalyst/IMU/Acceleration", Translation2d).publish(ROBOT_OPTIONS)
        self.yaw = inst.getDoubleTopic("/Catalyst/IMU/YawRate").publish(ROBOT_OPTIONS) if yaw else None
        self.camera = inst.getStructTopic(self.CAMERA_TOPIC, Pose2d).publish(ROBOT_OPTIONS)
        self._extra: dict[str, object] = {}
        self.x_m = 0.0

    def generic(self, topic: str, type_string: str):
        """A publisher of any type on any topic (kept for the life of the robot)."""
        key = topic + "|" + type_string
        if key not in self._extra:
            self._extra[key] = self.inst.getTopic(topic).genericPublish(type_string, ROBOT_OPTIONS)
        return self._extra[key]

    def loop(self, t_us: int, *, vx_mps: float = 1.0, accel=(0.0, 0.0), yaw: float | None = 0.0,
             camera: bool = False, modules: bool = True, flush: bool = True) -> None:
        self.x_m += vx_mps * 0.02
        self.pose.set(Pose2d(self.x_m, 0.0, Rotation2d(0.0)), t_us)
        self.speeds.set(ChassisSpeeds(vx_mps, 0.0, 0.0), t_us)
        if modules:
            self.modules.set([SwerveModuleState(vx_mps, Rotation2d(0.0))] * 4, t_us)
        if accel is not None:
            self.accel.set(Translation2d(*accel), t_us)
        if yaw is not None and self.yaw is not None:
            self.yaw.set(yaw, t_us)
        if camera and self.camera is not None:
            self.camera.set(Pose2d(self.x_m, 0.0, Rotation2d(0.0)), t_us - 20_000)
        if flush:
            self.inst.flush()

    def unplug_camera(self) -> None:
        """The camera's publisher goes away (a coprocessor or camera unplugged)."""
        self.camera.close()
        self.camera = None

    def plug_camera(self) -> None:
        self.camera = self.inst.getStructTopic(self.CAMERA_TOPIC, Pose2d).publish(ROBOT_OPTIONS)

    def close(self) -> None:
        for publisher in (self.pose, self.speeds, self.modules, self.accel, self.yaw, self.camera):
            if publisher is not None:
                publisher.close()
        self._extra.clear()


def write_config(tmp, **sections) -> Path:
    """A config file for ``physics-core run``: a front camera, the heartbeat file in ``tmp``."""

    lines = ['[[vision]]', 'name = "front"', '', '[service]', f'heartbeat_file = "{Path(tmp) / "heartbeat"}"']
    for key, value in sections.get("service", {}).items():
        lines.append(f"{key} = {value!r}" if not isinstance(value, str) else f'{key} = "{value}"')
    path = Path(tmp) / "physics-core.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


class ServiceProcess:
    """``physics-core run`` as a subprocess (the way systemd runs it), its stdout kept line by line."""

    def __init__(self, config_path, port: int, *, record=None, preexec_fn=None, extra=()) -> None:
        import subprocess
        import sys

        argv = [sys.executable, "-m", "physics_core.tools.cli", "run", "--config", str(config_path),
                "--server", "127.0.0.1", "--port", str(port), *extra]
        if record is not None:
            argv += ["--record", str(record)]
        self.proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     preexec_fn=preexec_fn)
        self.lines: list[str] = []
        self.stderr: list[str] = []
        self._threads = [threading.Thread(target=self._read, args=(self.proc.stdout, self.lines), daemon=True),
                         threading.Thread(target=self._read, args=(self.proc.stderr, self.stderr), daemon=True)]
        for thread in self._threads:
            thread.start()

    @staticmethod
    def _read(stream, into: list) -> None:
        for line in stream:
            into.append(line.rstrip("\n"))

    def events(self) -> list[dict]:
        """Every stdout line as JSON (a line that is not JSON fails the caller's parse)."""
        import json

        return [json.loads(line) for line in list(self.lines) if line.strip()]

    def stop(self, signum=None, timeout_s: float = 10.0) -> int:
        import signal
        import subprocess

        if self.proc.poll() is None:
            self.proc.send_signal(signum or signal.SIGTERM)
        try:
            code = self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = self.proc.wait()
        for thread in self._threads:
            thread.join(timeout=2.0)
        return code


class RobotLoop:
    """``HandRobot`` driven in a thread at ``period_s``, stamped with the server's own clock."""

    def __init__(self, robot: HandRobot, period_s: float = 0.01) -> None:
        self.robot = robot
        self.period_s = period_s
        self.loops = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        next_t = time.monotonic()
        while not self._stop.is_set():
            self.robot.loop(ntcore._now(), vx_mps=1.0 + 0.5 * math.sin(self.loops * 0.05),
                            camera=self.loops % 5 == 0)
            self.loops += 1
            next_t += self.period_s
            delay = next_t - time.monotonic()
            if delay > 0:
                time.sleep(delay)

    def __enter__(self) -> "RobotLoop":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
