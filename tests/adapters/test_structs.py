"""The struct codecs agree with wpimath's own struct packing and reject malformed bytes."""

import math

import pytest
import wpimath.geometry as geo
import wpimath.kinematics as kin
from wpiutil import wpistruct

from physics_core.adapters import structs


def test_pose2d_round_trips_through_wpimath_packing():
    pose = geo.Pose2d(1.5, -2.25, geo.Rotation2d(0.75))
    data = wpistruct.pack(pose)
    assert structs.decode_pose2d(data) == (1.5, -2.25, 0.75)
    assert structs.encode_pose2d((1.5, -2.25, 0.75)) == data


def test_chassis_speeds_and_module_states_match_wpimath():
    speeds = kin.ChassisSpeeds(3.0, -0.5, 1.25)
    assert structs.decode_chassis_speeds(wpistruct.pack(speeds)) == (3.0, -0.5, 1.25)
    states = [kin.SwerveModuleState(2.0, geo.Rotation2d(0.1)), kin.SwerveModuleState(-1.0, geo.Rotation2d(3.0))]
    data = wpistruct.packArray(states)
    decoded = structs.decode_module_states(data)
    assert [v for s in decoded for v in s] == pytest.approx([2.0, 0.1, -1.0, 3.0])
    assert structs.encode_module_states(decoded) == data


def test_pose3d_layout_matches_wpimath():
    pose = geo.Pose3d(geo.Translation3d(1.0, 2.0, 3.0), geo.Rotation3d(0.1, 0.2, 0.3))
    x, y, z, qw, qx, qy, qz = structs.decode_pose3d(wpistruct.pack(pose))
    q = pose.rotation().getQuaternion()
    assert (x, y, z) == (1.0, 2.0, 3.0)
    assert (qw, qx, qy, qz) == pytest.approx((q.W(), q.X(), q.Y(), q.Z()))


@pytest.mark.parametrize("size", [0, 8, 23, 25, 48])
def test_wrong_size_pose_is_rejected_with_the_sizes(size):
    with pytest.raises(structs.StructDecodeError, match=f"expected 24 bytes, got {size}"):
        structs.decode_pose2d(bytes(size))


def test_module_array_of_partial_state_is_rejected():
    with pytest.raises(structs.StructDecodeError, match="multiple of 16"):
        structs.decode_module_states(bytes(40))


def test_non_finite_fields_are_rejected():
    with pytest.raises(structs.StructDecodeError, match="non-finite"):
        structs.decode_pose2d(structs.encode_pose2d((math.nan, 0.0, 0.0)))
    with pytest.raises(structs.StructDecodeError, match="non-finite"):
        structs.decode_translation2d(structs.encode_translation2d((0.0, math.inf)))


def test_schema_closure_lists_nested_types_first():
    assert structs.schema_closure("Pose2d")[-1] == ("Pose2d", "Translation2d translation;Rotation2d rotation")
    assert [name for name, _ in structs.schema_closure("Pose3d")] == [
        "Translation3d", "Quaternion", "Rotation3d", "Pose3d"
    ]
