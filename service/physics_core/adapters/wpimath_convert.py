"""WPILib geometry at the edge: wpimath objects in, the core's plain tuples out, and back.

Robot code written with robotpy holds ``Pose2d``, ``ChassisSpeeds``, ``SwerveModuleState`` and
``Translation2d``; the core's hot path takes plain floats. These functions are the only place the
two meet, so the core never imports wpimath.
"""

from __future__ import annotations

from typing import Any, Iterable

from wpimath.geometry import Pose2d, Pose3d, Quaternion, Rotation2d, Rotation3d, Translation2d, Translation3d
from wpimath.kinematics import ChassisSpeeds as WpiChassisSpeeds
from wpimath.kinematics import SwerveModuleState

from physics_core.core.types import (
    ChassisSpeeds,
    LaunchState,
    ModuleState,
    PhysicalRobotState,
    PhysicsSample,
    Pose2,
    PoseObservation,
    Vector2,
    VelocityObservation,
)


def pose_from_wpimath(pose: Pose2d) -> Pose2:
    return Pose2(pose.X(), pose.Y(), pose.rotation().radians())


def pose_to_wpimath(pose: Pose2) -> Pose2d:
    return Pose2d(pose.x_m, pose.y_m, Rotation2d(pose.heading_rad))


def speeds_from_wpimath(speeds: WpiChassisSpeeds) -> ChassisSpeeds:
    return ChassisSpeeds(speeds.vx, speeds.vy, speeds.omega)


def speeds_to_wpimath(speeds: ChassisSpeeds) -> WpiChassisSpeeds:
    return WpiChassisSpeeds(speeds.vx_mps, speeds.vy_mps, speeds.omega_rad_per_s)


def vector_from_wpimath(translation: Translation2d) -> Vector2:
    return Vector2(translation.X(), translation.Y())


def vector_to_wpimath(vector: Vector2) -> Translation2d:
    return Translation2d(vector.x, vector.y)


def modules_from_wpimath(states: Iterable[SwerveModuleState]) -> tuple[ModuleState, ...]:
    return tuple(ModuleState(s.speed, s.angle.radians()) for s in states)


def sample_from_wpimath(
    timestamp_s: float,
    pose: Pose2d,
    robot_relative_speeds: WpiChassisSpeeds,
    module_states: Iterable[SwerveModuleState] | None = None,
    robot_relative_acceleration_mps2: Translation2d | None = None,
    yaw_rate_rad_per_s: float | None = None,
) -> PhysicsSample:
    """One robot loop's sample from the objects robot code already has."""
    return PhysicsSample(
        timestamp_s,
        pose_from_wpimath(pose),
        speeds_from_wpimath(robot_relative_speeds),
        modules_from_wpimath(module_states) if module_states is not None else None,
        vector_from_wpimath(robot_relative_acceleration_mps2)
        if robot_relative_acceleration_mps2 is not None
        else None,
        yaw_rate_rad_per_s,
    )


def pose_observation_from_wpimath(
    pose: Pose2d, capture_time_s: float, std_dev_m: float = 0.05, source: str = "unknown"
) -> PoseObservation:
    return PoseObservation(capture_time_s, pose_from_wpimath(pose), std_dev_m, source)


def velocity_observation_from_wpimath(
    field_velocity_mps: Translation2d, timestamp_s: float, std_dev_mps: float, source: str = "unknown"
) -> VelocityObservation:
    return VelocityObservation(timestamp_s, vector_from_wpimath(field_velocity_mps), std_dev_mps, source)


def state_pose(state: PhysicalRobotState | LaunchState) -> Pose2d:
    """The pose of a state or launch state, as robot code's aiming solver wants it."""
    return pose_to_wpimath(state.pose)


def state_field_velocity(state: PhysicalRobotState | LaunchState) -> Translation2d:
    """The field-frame velocity of a state or launch state, as a Translation2d (m/s)."""
    return Translation2d(state.field_velocity.vx_mps, state.field_velocity.vy_mps)


def state_field_speeds(state: PhysicalRobotState) -> WpiChassisSpeeds:
    """Field-relative ChassisSpeeds; omega is the gyro yaw rate."""
    return speeds_to_wpimath(state.field_velocity)


def link_field_pose3d(tree: Any, name: str, robot_pose: Pose2d) -> Pose3d | None:
    """A mass-tree link's field pose as a wpimath ``Pose3d`` from the chassis's ``Pose2d``
    (``ArticulatedRobotModel.field_pose_tuple_of`` at the edge); None if the link is unknown."""
    pose = tree.field_pose_tuple_of(name, (robot_pose.X(), robot_pose.Y(), robot_pose.rotation().radians()))
    if pose is None:
        return None
    x, y, z, qw, qx, qy, qz = pose
    return Pose3d(Translation3d(x, y, z), Rotation3d(Quaternion(qw, qx, qy, qz)))
