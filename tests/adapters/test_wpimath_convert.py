"""The wpimath edge: objects robot code holds become the core's plain values, and back."""

import math

import pytest
from wpimath.geometry import Pose2d, Rotation2d, Translation2d
from wpimath.kinematics import ChassisSpeeds, SwerveModuleState

from physics_core.adapters import wpimath_convert as wc
from physics_core.core.physics_core import PhysicsCore
from physics_core.models.robot import RobotModel


def test_sample_from_wpimath_keeps_every_field():
    sample = wc.sample_from_wpimath(
        1.25,
        Pose2d(1.0, 2.0, Rotation2d(0.5)),
        ChassisSpeeds(3.0, -1.0, 0.25),
        [SwerveModuleState(3.0, Rotation2d(0.1))] * 4,
        Translation2d(0.5, -0.5),
        0.3,
    )
    assert sample.timestamp_s == 1.25
    assert sample.pose == pytest.approx((1.0, 2.0, 0.5))
    assert sample.robot_speeds == (3.0, -1.0, 0.25)
    assert len(sample.module_states) == 4 and sample.module_states[0] == pytest.approx((3.0, 0.1))
    assert sample.robot_acceleration_mps2 == (0.5, -0.5)
    assert sample.yaw_rate_rad_per_s == 0.3


def test_optional_inputs_stay_absent():
    sample = wc.sample_from_wpimath(0.0, Pose2d(), ChassisSpeeds())
    assert sample.module_states is None
    assert sample.robot_acceleration_mps2 is None
    assert sample.yaw_rate_rad_per_s is None


def test_a_core_fed_wpimath_objects_gives_wpimath_objects_back():
    core = PhysicsCore(RobotModel(mass_kg=60.0), release_delay_s=0.12)
    core.update(wc.sample_from_wpimath(0.0, Pose2d(1.0, 0.0, Rotation2d(0.0)), ChassisSpeeds(4.0, 0.0, 0.0)))
    launch = core.predict_launch_state()
    pose = wc.state_pose(launch)
    assert isinstance(pose, Pose2d)
    assert pose.X() == pytest.approx(1.48)
    velocity = wc.state_field_velocity(launch)
    assert velocity.X() == pytest.approx(4.0)
    assert wc.state_field_speeds(core.state()).vx == pytest.approx(4.0)


def test_observations_from_wpimath():
    obs = wc.pose_observation_from_wpimath(Pose2d(3.0, 4.0, Rotation2d(math.pi / 2)), 2.5, source="front")
    assert obs.pose == pytest.approx((3.0, 4.0, math.pi / 2)) and obs.timestamp_s == 2.5
    vel = wc.velocity_observation_from_wpimath(Translation2d(1.0, 1.0), 2.0, 0.1, "flow")
    assert vel.speed_mps == pytest.approx(math.sqrt(2))
