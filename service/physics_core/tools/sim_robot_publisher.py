"""The robot side of NetworkTables, for ``demo``, ``sim``, the tests and the benchmark.

``RobotPublisher`` publishes every CONTRACT section 3 input the way the README tells robot code
to: WPILib struct publishers with ``keepDuplicates``, one capture time for the whole loop, vision
stamped with its capture time, and one ``flush()`` per loop. ``DemoScenario`` drives a
``SimulatedRobot`` (the issue-8 ground-truth simulator) through the demo's script: it drives, one
wheel slips, something hits it, the camera goes dark and comes back.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import ntcore
from wpimath.geometry import Pose2d, Rotation2d, Translation2d
from wpimath.kinematics import ChassisSpeeds, SwerveModuleState

from physics_core.core.types import PhysicsSample, Pose2
from physics_core.simulation.robot import REALISTIC_SENSORS, SimulatedRobot

__all__ = [
    "DemoScenario", "DemoScript", "PerModuleStatePublisher", "RobotPublisher", "ScenarioStep", "battery_model",
    "play", "robot_clock_us",
]

#: What robot code should use for its inputs: every value sent, repeats included.
ROBOT_OPTIONS = ntcore.PubSubOptions(keepDuplicates=True, sendAll=True)


def robot_clock_us() -> int:
    """The robot's clock as ntcore sees it on the server (FPGA time on a roboRIO)."""
    return ntcore._now()


class PerModuleStatePublisher:
    """One ``struct:SwerveModuleState`` topic per module (``[inputs] module_state_topics``,
    kinematics order), set like the array publisher it replaces: every module at the same time."""

    def __init__(self, inst: ntcore.NetworkTableInstance, topics, opts: ntcore.PubSubOptions) -> None:
        self.topics = tuple(topics)
        self._publishers = [inst.getStructTopic(t, SwerveModuleState).publish(opts) for t in self.topics]

    def set(self, states, t_us: int) -> None:
        """Module ``i``'s state on topic ``i``, each stamped ``t_us``."""
        if len(states) != len(self._publishers):
            raise ValueError(f"PerModuleStatePublisher: got {len(states)} module states, "
                             f"expected {len(self._publishers)} (one per topic)")
        for publisher, state in zip(self._publishers, states):
            publisher.set(state, t_us)

    def close(self) -> None:
        for publisher in self._publishers:
            publisher.close()
        self._publishers = []


class RobotPublisher:
    """Publishes a ``PhysicsSample`` (and vision, power) on the configured input topics (the
    per-module state topics instead of the array when the config lists them, as the daemon reads)."""

    def __init__(self, inst: ntcore.NetworkTableInstance, config) -> None:
        self.inst = inst
        self.config = config
        opts = ROBOT_OPTIONS
        topic = config.input_topic
        self.pose = inst.getStructTopic(topic("pose"), Pose2d).publish(opts)
        self.speeds = inst.getStructTopic(topic("chassis_speeds"), ChassisSpeeds).publish(opts)
        if config.module_state_topics:  # what the daemon then subscribes to instead of the array
            self.modules = PerModuleStatePublisher(inst, config.module_state_topics, opts)
        elif topic("module_states"):
            self.modules = inst.getStructArrayTopic(topic("module_states"), SwerveModuleState).publish(opts)
        else:
            self.modules = None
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
        self.mechanisms = {
            m.name: (m.kind, inst.getDoubleTopic(m.position_topic).publish(opts)) for m in config.mechanisms
        }
        self.cameras = {}
        for camera in config.vision:
            if camera.kind == "limelight":
                self.cameras[camera.name] = ("limelight", inst.getDoubleArrayTopic(camera.topic).publish(opts))
            else:
                self.cameras[camera.name] = ("pose2d", inst.getStructTopic(camera.topic, Pose2d).publish(opts))

    def input_topics(self) -> list[str]:
        """The input topics this robot publishes (cameras and mechanisms aside), config order."""
        topics = []
        for key in self.config.inputs:
            if key == "module_states" and isinstance(self.modules, PerModuleStatePublisher):
                topics.extend(self.modules.topics)
            elif self.config.input_topic(key):
                topics.append(self.config.input_topic(key))
        return topics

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

    def publish_mechanisms(self, t_s: float, t_us: int) -> None:
        """Each ``[[mechanism]]`` moving slowly: metres for a linear one, degrees for a rotational."""
        for kind, publisher in self.mechanisms.values():
            wave = math.sin(0.8 * t_s)
            publisher.set(0.4 + 0.3 * wave if kind == "linear" else 45.0 * wave, t_us)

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
        for _, publisher in list(self.cameras.values()) + list(self.mechanisms.values()):
            publisher.close()
        self.cameras.clear()
        self.mechanisms.clear()


@dataclass(frozen=True, slots=True)
class ScenarioStep:
    """What the scenario did this loop, for the demo's narration."""

    timestamp_s: float
    sample: PhysicsSample
    vision: Pose2 | None
    event: str | None


@dataclass(frozen=True, slots=True)
class DemoScript:
    """When things happen in the demo (robot-clock seconds from the script's start)."""

    slip_start_s: float = 3.0
    slip_end_s: float = 4.5
    slip_module: int = 1
    slip_extra_mps: float = 1.5
    hit_s: float = 6.0
    hit_mps2: float = 25.0
    dark_start_s: float = 8.0
    dark_end_s: float = 11.0
    stop_s: float = 12.0
    length_s: float = 14.0
    vision_every_loops: int = 5
    vision_latency_s: float = 0.03


class DemoScenario:
    """The demo's script on a ``SimulatedRobot`` with realistic sensors (seeded): it drives at
    2 m/s while turning, one module reads fast (a slipping wheel), a hit from the side, the camera
    goes dark and comes back; otherwise the camera gives the true pose at 10 Hz. ``repeat``
    restarts the script when it ends (``sim``)."""

    def __init__(self, config, *, seed: int = 20260805, script: DemoScript = DemoScript(),
                 repeat: bool = False) -> None:
        self.config = config
        self.script = script
        self.sim = SimulatedRobot(
            config.robot_model(), config.drivetrain.module_positions_m, seed=seed, sensors=REALISTIC_SENSORS
        )
        self.repeat = repeat
        self._loop = 0

    @property
    def loop_period_s(self) -> float:
        return self.sim.loop_period_s

    @property
    def done(self) -> bool:
        return not self.repeat and self.sim.timestamp_s >= self.script.length_s - 1e-9

    def step(self) -> ScenarioStep:
        """Advance one robot loop and say what happened."""
        sim, sc = self.sim, self.script
        half = 0.5 * sim.loop_period_s
        t = sim.timestamp_s
        phase = t % sc.length_s if self.repeat else t
        at = lambda when: abs(phase - when) < half  # noqa: E731
        event = None
        if self.repeat and t > half and at(0.0):
            event = "script restarts"
        driving = phase < sc.stop_s
        sim.command(2.0 if driving else 0.0, 0.0, 0.3 if (driving and phase >= 2.0) else 0.0)
        if at(sc.slip_start_s):
            sim.set_module_slip_bias(sc.slip_module, sc.slip_extra_mps)
            event = f"module {sc.slip_module} starts slipping"
        if at(sc.slip_end_s):
            sim.clear_module_slip_bias()
            event = f"module {sc.slip_module} grips again"
        if at(sc.hit_s):
            heading = sim.true_pose.heading_rad
            sim.apply_impact(sc.hit_mps2 * -math.sin(heading), sc.hit_mps2 * math.cos(heading))
            event = f"hit from the side ({sc.hit_mps2:g} m/s^2)"
        if at(sc.dark_start_s):
            event = "camera goes dark"
        if at(sc.dark_end_s):
            event = "camera sees tags again"
        if at(sc.stop_s):
            event = "robot stops"
        sim.step()
        sample = sim.sample()
        self._loop += 1
        dark = sc.dark_start_s <= phase < sc.dark_end_s
        vision = sim.true_pose if (self._loop % sc.vision_every_loops == 0 and not dark) else None
        return ScenarioStep(sample.timestamp_s, sample, vision, event)


def battery_model(sample: PhysicsSample) -> tuple[float, float]:
    """A plausible (battery V, total current A) for the demo: current grows with speed."""
    s = sample.robot_speeds
    current_a = 12.0 + 9.0 * math.hypot(s.vx_mps, s.vy_mps)
    return 12.6 - 0.02 * current_a, current_a


def play(
    scenario: DemoScenario,
    publisher: RobotPublisher,
    *,
    base_us: int,
    until_s: float | None = None,
    stop_event=None,
    on_step=None,
) -> None:
    """Run the scenario in real time, one robot loop per ``loop_period_s``, publishing every
    input stamped ``base_us`` + the simulated time (the robot's clock), flushing each loop."""
    cameras = [c.name for c in publisher.config.vision]
    latency_s = scenario.script.vision_latency_s
    start_mono = time.monotonic()
    start_t = scenario.sim.timestamp_s
    while not scenario.done:
        if stop_event is not None and stop_event.is_set():
            return
        if until_s is not None and scenario.sim.timestamp_s >= until_s - 1e-9:
            return
        step = scenario.step()
        t_us = base_us + int(round(step.timestamp_s * 1e6))
        battery_v, current_a = battery_model(step.sample)
        if step.vision is not None:  # first, so it travels ahead of the loop it belongs to
            for camera in cameras:
                publisher.publish_vision(camera, step.vision, t_us - int(latency_s * 1e6), latency_s * 1000)
        publisher.publish(step.sample, t_us, battery_v=battery_v, current_a=current_a)
        publisher.publish_mechanisms(step.timestamp_s, t_us)
        publisher.flush()
        if on_step is not None:
            on_step(step, t_us)
        delay = start_mono + (step.timestamp_s - start_t) - time.monotonic()
        if delay > 0:
            time.sleep(delay)
