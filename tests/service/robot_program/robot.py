"""A WPILib robot program for the end-to-end test: it drives a swerve base with WPILib's own
kinematics and odometry, publishes the Physics Core inputs the way the README says (keepDuplicates,
one capture time, flush at the end of robotPeriodic), and reads the service back through
``physics_core.adapters.client``, writing what it saw to ``$PHYSICS_CORE_E2E_RESULT`` as JSON lines.
"""

import json
import math
import os

import ntcore
import wpilib
from wpimath.geometry import Pose2d, Rotation2d, Translation2d
from wpimath.kinematics import ChassisSpeeds, SwerveDrive4Kinematics, SwerveDrive4Odometry, SwerveModulePosition

from physics_core.adapters.client import PhysicsClient

HALF = 0.37


class Robot(wpilib.TimedRobot):
    def robotInit(self):
        nt = ntcore.NetworkTableInstance.getDefault()
        port = int(os.environ["PHYSICS_CORE_E2E_PORT"])
        nt.stopServer()
        nt.startServer("", "127.0.0.1", 0, port)  # loopback only, a free port, NT3 off
        self.nt = nt
        opts = ntcore.PubSubOptions(keepDuplicates=True)
        self.pose_pub = nt.getStructTopic("/Catalyst/Swerve/Pose", Pose2d).publish(opts)
        self.speeds_pub = nt.getStructTopic("/Catalyst/Swerve/ChassisSpeeds", ChassisSpeeds).publish(opts)
        from wpimath.kinematics import SwerveModuleState

        self.modules_pub = nt.getStructArrayTopic("/Catalyst/Swerve/ModuleStates", SwerveModuleState).publish(opts)
        self.accel_pub = nt.getStructTopic("/Catalyst/IMU/Acceleration", Translation2d).publish(opts)
        self.yaw_pub = nt.getDoubleTopic("/Catalyst/IMU/YawRate").publish(opts)
        self.kinematics = SwerveDrive4Kinematics(
            Translation2d(HALF, HALF), Translation2d(HALF, -HALF), Translation2d(-HALF, HALF), Translation2d(-HALF, -HALF)
        )
        self.positions = [SwerveModulePosition() for _ in range(4)]
        self.heading = 0.0
        self.odometry = SwerveDrive4Odometry(self.kinematics, Rotation2d(), tuple(self.positions))
        self.client = PhysicsClient(nt)
        self.out = open(os.environ["PHYSICS_CORE_E2E_RESULT"], "w")
        self.last_v = (0.0, 0.0)
        self.t = 0.0

    def robotPeriodic(self):
        dt = 0.02
        self.t += dt
        vx = min(1.5, 1.5 * self.t)  # ramp up, then hold, while turning gently
        omega = 0.4
        speeds = ChassisSpeeds(vx, 0.0, omega)
        states = self.kinematics.toSwerveModuleStates(speeds)
        for i, state in enumerate(states):
            self.positions[i] = SwerveModulePosition(self.positions[i].distance + state.speed * dt, state.angle)
        self.heading += omega * dt
        pose = self.odometry.update(Rotation2d(self.heading), tuple(self.positions))
        measured = self.kinematics.toChassisSpeeds(states)
        # what an IMU feels, robot frame: the change of the robot-relative speed plus the
        # centripetal term of turning (omega x v)
        ax = (measured.vx - self.last_v[0]) / dt - measured.omega * measured.vy
        ay = (measured.vy - self.last_v[1]) / dt + measured.omega * measured.vx
        self.last_v = (measured.vx, measured.vy)
        now = ntcore._now()  # one capture time for the whole sample (FPGA time on a roboRIO)
        self.pose_pub.set(pose, now)
        self.speeds_pub.set(measured, now)
        self.modules_pub.set(list(states), now)
        self.accel_pub.set(Translation2d(ax, ay), now)
        self.yaw_pub.set(omega, now)
        self.nt.flush()
        state = self.client.state()
        health = self.client.health()
        self.out.write(json.dumps({
            "t": self.t,
            "lost": self.client.lost_reason(),
            "status": self.client.status(),
            "speed": None if state is None else state.speed_mps,
            "true_speed": math.hypot(measured.vx, measured.vy),
            "pose": None if state is None else list(state.pose),
            "odometry": [pose.X(), pose.Y(), pose.rotation().radians()],
            "confidence": None if state is None else state.quality.confidence,
            "degraded": list(health.degraded_inputs),
            "age": health.sample_age_s if math.isfinite(health.sample_age_s) else None,
        }) + "\n")
        self.out.flush()
