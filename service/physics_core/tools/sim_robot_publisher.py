"""The robot side of NetworkTables, for ``demo``, ``sim``, the tests and the benchmark.

``RobotPublisher`` publishes every CONTRACT section 3 input the way the README tells robot code
to: WPILib struct publishers with ``keepDuplicates``, one capture time for the whole loop, vision
stamped with its capture time, and one ``flush()`` per loop. ``DemoScenario`` drives a
``SimulatedRobot`` (the issue-8 ground-truth simulator) through the demo's script: it drives, one
wheel slips, something hits it, the camera goes dark and comes back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import ntcore
from wpimath.geometry import Pose2d, Rotation2d, Translation2d
from wpimath.kinematics import ChassisSpeeds, SwerveModuleState

from physics_core.core.types import PhysicsSample, Pose2
from physics_core.simulation.robot import REALISTIC_SENSORS, SimulatedRobot

__all__ = ["DemoScenario", "RobotPublisher", "ScenarioStep", "robot_clock_us"]

#: What robot code should use for its inputs: every value sent, repeats included.
ROBOT_OPTIONS = ntcore.PubSubOptions(keepDuplicates=True, sendAll=True)


def robot_clock_us() -> int:
    """The robot's clock as ntcore sees it on the server (FPGA time on a roboRIO)."""
    return ntcore._now()


class RobotPublisher:
    """Publishes a ``PhysicsSample`` (and vision, power) on the configured input topics."""

    def __init__(self, inst: ntcore.NetworkTableInstance, config) -> None:
        self.inst = inst
        self.config = config
        opts = ROBOT_OPTIONS
        topic = config.input_topic
        self.pose = inst.getStructTopic(topic("pose"), Pose2d).publish(opts)
        self.speeds = inst.getStructTopic(topic("chassis_speeds"), ChassisSpeeds).publish(opts)
        self.modules = (
            inst.getStructArrayTopic(topic("module_states"), SwerveModuleState).publish(opts)
            if topic("module_states") else None
        )
        self.accel = (
            inst.getStructTopic(topic("acceleration"), Translation2d).publish(opts)
            if topic("acceleration") else None
        )
        self.yaw = inst.getDoubleTopic(topic("yaw_rate")).publish(opts) if topic("yaw_rate") else None
        self.voltage = (
            inst.getDoubleTopic(topic("battery_voltage")).publish(opts) if topic("battery_voltage") else None
        )
        self.current = (
            inst.getDoubleTopic(topic("total_current")).publish(opts) if topic("total_current") else None
        )
        self.cameras = {}
        for camera in config.vision:
            if camera.kind == "limelight":
                self.cameras[camera.name] = ("limelight", inst.getDoubleArrayTopic(camera.topic).publish(opts))
            else:
                self.cameras[camera.name] = ("pose2d", inst.getStructTopic(camera.topic, Pose2d).publish(opts))

    def publish(self, sample: PhysicsSample, t_us: int, *, battery_v: float | None = None,
                current_a: float | None = None) -> None:
        """One robot loop's inputs, all stamped ``t_us`` (the loop's capture time)."""
        p = sample.pose
        self.pose.set(Pose2d(p.x_m, p.y_m, Rotation2d(p.heading_rad)), t_us)
        s = sample.robot_speeds
        self.speeds.set(ChassisSpeeds(s.vx_mps, s.vy_mps, s.omega_rad_per_s), t_us)
        if self.modules is not None and sample.module_states is not None:
            self.modules.set(
                [SwerveModuleState(m.speed_mps, Rotation2d(m.angle_rad)) for m in sample.module_states], t_us
            )
        if self.accel is not None and sample.robot_acceleration_mps2 is not None:
            a = sample.robot_acceleration_mps2
            self.accel.set(Translation2d(a.x, a.y), t_us)
        if self.yaw is not None and sample.yaw_rate_rad_per_s is not None:
            self.yaw.set(sample.yaw_rate_rad_per_s, t_us)
        if self.voltage is not None and battery_v is not None:
            self.voltage.set(battery_v, t_us)
        if self.current is not None and current_a is not None:
            self.current.set(current_a, t_us)

    def publish_vision(self, camera: str, pose: Pose2, capture_us: int, latency_ms: float = 0.0) -> None:
        """A camera's pose: the NT time is the capture time (a Limelight array carries latency)."""
        kind, publisher = self.cameras[camera]
        if kind == "limelight":
            publisher.set(
                [pose.x_m, pose.y_m, 0.0, 0.0, 0.0, math.degrees(pose.heading_rad), latency_ms, 2.0],
                capture_us + int(latency_ms * 1000),
            )
        else:
            publisher.set(Pose2d(pose.x_m, pose.y_m, Rotation2d(pose.heading_rad)), capture_us)

    def flush(self) -> None:
        """The end of robotPeriodic(): send this loop now."""
        self.inst.flush()

    def close(self) -> None:
        for publisher in (self.pose, self.speeds, self.modules, self.accel, self.yaw, self.voltage, self.current):
            if publisher is not None:
                publisher.close()
        for _, publisher in self.cameras.values():
            publisher.close()
        self.cameras.clear()


@dataclass(frozen=True, slots=True)
class ScenarioStep:
    """What the scenario did this loop, for the demo's narration."""

    t_s: float
    sample: PhysicsSample
    vision: Pose2 | None
    event: str | None


class DemoScenario:
    """The demo's script on a ``SimulatedRobot`` with realistic sensors (seeded).

    0-2 s accelerate to 2 m/s; 3-4.5 s module 1 reads 1.5 m/s fast (a slipping wheel);
    6 s a 25 m/s^2 hit from the side; 8-11 s the camera sees nothing; the camera otherwise gives
    a pose at 10 Hz. ``period_s`` repeats the script (``sim``); None runs it once.
    """

    SLIP_START_S = 3.0
    SLIP_END_S = 4.5
    SLIP_MODULE = 1
    HIT_S = 6.0
    DARK_START_S = 8.0
    DARK_END_S = 11.0
    LENGTH_S = 14.0

    def __init__(self, config, *, seed: int = 20260805, period_s: float | None = None) -> None:
        self.config = config
        self.sim = SimulatedRobot(
            config.robot_model(), config.drivetrain.module_positions_m, seed=seed, sensors=REALISTIC_SENSORS
        )
        self.period_s = period_s
        self._loop = 0

    @property
    def loop_period_s(self) -> float:
        return self.sim.loop_period_s

    def step(self) -> ScenarioStep:
        """Advance one robot loop and say what happened."""
        sim = self.sim
        t = sim.timestamp_s
        phase = t % self.period_s if self.period_s else t
        event = None
        if phase < 0.5 * sim.loop_period_s and t > 0:
            event = "script restarts"
        sim.command(2.0 if phase < 12.0 else 0.0, 0.0, 0.3 if 2.0 <= phase < 12.0 else 0.0)
        if abs(phase - self.SLIP_START_S) < 0.5 * sim.loop_period_s:
            sim.set_module_slip_bias(self.SLIP_MODULE, 1.5)
            event = f"module {self.SLIP_MODULE} starts slipping"
        if abs(phase - self.SLIP_END_S) < 0.5 * sim.loop_period_s:
            sim.clear_module_slip_bias()
            event = f"module {self.SLIP_MODULE} grips again"
        if abs(phase - self.HIT_S) < 0.5 * sim.loop_period_s:
            heading = sim.true_pose.heading_rad
            sim.apply_impact(25.0 * -math.sin(heading), 25.0 * math.cos(heading))
            event = "hit from the side (25 m/s^2)"
        if abs(phase - self.DARK_START_S) < 0.5 * sim.loop_period_s:
            event = "camera goes dark"
        if abs(phase - self.DARK_END_S) < 0.5 * sim.loop_period_s:
            event = "camera sees tags again"
        sim.step()
        sample = sim.sample()
        self._loop += 1
        dark = self.DARK_START_S <= phase < self.DARK_END_S
        vision = sim.true_pose if (self._loop % 5 == 0 and not dark) else None
        return ScenarioStep(sample.timestamp_s, sample, vision, event)
