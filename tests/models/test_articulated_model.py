"""ArticulatedModelTest ported: chassis 50 kg, CoM 0.2 m; elevator 10 kg at z 0.15 along +Z.

One deliberate difference from the reference (issue 4): a ``child_of`` naming a link that does not
exist is an error at build time that names it, instead of silently mounting on the chassis.
"""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from physics_core.errors import ConfigurationError
from physics_core.models.mass_tree import ArticulatedRobotModel, MechanismModel, chassis_of
from physics_core.models.robot import RobotModel


class Live:
    """A settable supplier, like a mechanism's getPosition()."""

    def __init__(self, value: float = 0.0) -> None:
        self.value = value

    def __call__(self) -> float:
        return self.value


def chassis(mass_kg: float = 50.0) -> RobotModel:
    return RobotModel(mass_kg, 0.7, 0.7, com_height_m=0.2, friction_coefficient=1.0)


def elevator(height: Live) -> MechanismModel:
    return MechanismModel.linear("Elevator", 10.0, height, mount_m=(0.0, 0.0, 0.15))


def test_a_chassis_with_no_links_keeps_its_static_center_of_mass():
    tree = ArticulatedRobotModel.of_chassis_only(chassis())
    assert tree.center_of_mass_height_m() == pytest.approx(0.2, abs=1e-12)
    assert tree.total_mass_kg() == 50.0
    assert tree.center_of_mass_shift_m() == pytest.approx(0.0, abs=1e-12)


def test_raising_an_elevator_raises_the_whole_robots_center_of_mass():
    height = Live(0.0)
    tree = ArticulatedRobotModel(chassis(), [elevator(height)])
    assert tree.center_of_mass_height_m() == pytest.approx((50 * 0.2 + 10 * 0.15) / 60, abs=1e-12)
    height.value = 1.2
    tree.update()
    assert tree.center_of_mass_height_m() == pytest.approx((50 * 0.2 + 10 * 1.35) / 60, abs=1e-12)
    assert tree.total_mass_kg() == 60.0


def test_the_center_of_mass_moves_far_enough_to_matter():
    """The guide's worked example: 10 kg raised 1.2 m on a 60 kg robot lifts the CoM 0.20 m."""
    height = Live(0.0)
    tree = ArticulatedRobotModel(chassis(), [elevator(height)])
    stowed = tree.center_of_mass_height_m()
    height.value = 1.2
    tree.update()
    assert tree.center_of_mass_height_m() - stowed == pytest.approx(0.20, abs=1e-9)
    assert tree.center_of_mass_shift_m() > 0.15


def test_a_child_link_rides_on_its_parent():
    height = Live(0.5)
    arm = MechanismModel.rotational(
        "Arm", 5.0, Live(0.0), child_of="Elevator", mount_m=(0.0, 0.0, 0.05), com_m=(0.30, 0.0, 0.0)
    )
    tree = ArticulatedRobotModel(chassis(), [elevator(height), arm])
    pivot = tree.pose_of("Arm")
    assert pivot[2] == pytest.approx(0.70, abs=1e-12)
    assert pivot[0] == pytest.approx(0.0, abs=1e-12)
    height.value = 1.0
    tree.update()
    assert tree.pose_of("Arm")[2] == pytest.approx(1.20, abs=1e-12)


def test_rotating_an_arm_swings_its_center_of_mass_through_the_correct_arc():
    angle = Live(0.0)
    arm = MechanismModel.rotational("Arm", 5.0, angle, child_of="Elevator", com_m=(0.40, 0.0, 0.0))
    tree = ArticulatedRobotModel(chassis(), [elevator(Live(0.0)), arm])
    assert tree.center_of_mass_height_m() == pytest.approx((10 + 1.5 + 5 * 0.15) / 65, abs=1e-12)
    angle.value = -math.pi / 2  # rotation about +Y sends +X toward -Z, so "up" is negative
    tree.update()
    assert tree.center_of_mass_height_m() == pytest.approx((10 + 1.5 + 5 * 0.55) / 65, abs=1e-12)


def test_the_flipped_axis_makes_a_positive_angle_raise_the_arm():
    angle = Live(0.0)
    arm = MechanismModel.rotational("Arm", 5.0, angle, about=(0.0, -1.0, 0.0), com_m=(0.40, 0.0, 0.0))
    tree = ArticulatedRobotModel(chassis(), [arm])
    lowered = tree.center_of_mass_height_m()
    angle.value = math.pi / 2
    tree.update()
    assert tree.center_of_mass_height_m() == pytest.approx((10 + 5 * 0.40) / 55, abs=1e-12)
    assert tree.center_of_mass_height_m() > lowered


def test_a_field_pose_composes_the_chassis_pose_with_the_chain():
    tree = ArticulatedRobotModel(chassis(), [elevator(Live(0.8))])
    x, y, z, *_ = tree.field_pose_tuple_of("Elevator", (3.0, 4.0, math.radians(90)))
    assert (x, y, z) == pytest.approx((3.0, 4.0, 0.95), abs=1e-12)


def test_a_forward_offset_link_rotates_with_the_chassis():
    tree = ArticulatedRobotModel(chassis(), [MechanismModel.fixed("Gripper", 2.0, (0.5, 0.0, 0.4))])
    x, y, z, *_ = tree.field_pose_tuple_of("Gripper", (1.0, 1.0, math.radians(90)))
    assert (x, y, z) == pytest.approx((1.0, 1.5, 0.4), abs=1e-12)


def test_a_link_field_pose_is_a_wpimath_pose3d_at_the_edge():
    from wpimath.geometry import Pose2d, Rotation2d

    from physics_core.adapters.wpimath_convert import link_field_pose3d

    arm = MechanismModel.rotational("Arm", 5.0, Live(math.radians(-30)), mount_m=(0.2, 0.0, 0.5))
    tree = ArticulatedRobotModel(chassis(), [arm])
    pose = link_field_pose3d(tree, "Arm", Pose2d(1.0, 2.0, Rotation2d.fromDegrees(90)))
    assert (pose.X(), pose.Y(), pose.Z()) == pytest.approx((1.0, 2.2, 0.5), abs=1e-12)
    # Pitch up 30 degrees about the robot's +Y, which faces field -X at heading 90 degrees.
    assert math.degrees(pose.rotation().Z()) == pytest.approx(90.0, abs=1e-9)
    assert link_field_pose3d(tree, "NoSuchLink", Pose2d()) is None


def test_a_fixed_link_contributes_mass_without_moving():
    tree = ArticulatedRobotModel(chassis(), [MechanismModel.fixed("Battery", 6.0, (-0.2, 0.0, 0.10))])
    assert tree.total_mass_kg() == 56.0
    com = tree.center_of_mass_m()
    assert com[2] == pytest.approx((10 + 0.6) / 56, abs=1e-12)
    assert com[0] == pytest.approx(-1.2 / 56, abs=1e-12)


def test_a_link_naming_an_unknown_parent_is_an_error_that_names_it():
    """The reference quietly mounted it on the chassis; issue 4 makes the typo an error."""
    stray = MechanismModel.linear("Intake", 3.0, Live(0.0), mount_m=(0, 0, 0.6), child_of="NoSuchLink")
    with pytest.raises(ConfigurationError) as caught:
        ArticulatedRobotModel(chassis(), [elevator(Live(0.0)), stray])
    message = str(caught.value)
    assert "'NoSuchLink'" in message and "'Intake'" in message and "Elevator" in message
    assert "\n" not in message


def test_link_order_does_not_change_the_answer():
    def build(order):
        height, angle = Live(0.7), Live(-0.4)
        links = {
            "Elevator": elevator(height),
            "Arm": MechanismModel.rotational(
                "Arm", 5.0, angle, child_of="Elevator", mount_m=(0.1, 0, 0.05), com_m=(0.3, 0, 0)
            ),
            "Wrist": MechanismModel.fixed("Wrist", 1.5, (0.5, 0.0, 0.0), child_of="Arm"),
        }
        return ArticulatedRobotModel(chassis(), [links[n] for n in order])

    forward = build(["Elevator", "Arm", "Wrist"])
    backward = build(["Wrist", "Arm", "Elevator"])
    assert backward.center_of_mass_m() == pytest.approx(forward.center_of_mass_m(), abs=1e-12)
    for name in ("Elevator", "Arm", "Wrist"):
        assert backward.pose_of(name) == pytest.approx(forward.pose_of(name), abs=1e-12)


def test_bad_models_are_rejected():
    with pytest.raises(ConfigurationError, match="chassis"):
        ArticulatedRobotModel(None)
    with pytest.raises(ConfigurationError, match="'Elevator' is listed twice"):
        ArticulatedRobotModel(chassis(), [elevator(Live()), elevator(Live())])
    with pytest.raises(ConfigurationError, match="position_m"):
        MechanismModel.linear("Elevator", 10.0)
    with pytest.raises(ConfigurationError, match="angle_rad"):
        MechanismModel.rotational("Arm", 5.0)
    with pytest.raises(ConfigurationError, match="zero vector"):
        MechanismModel.linear("Elevator", 10.0, Live(), along=(0, 0, 0))
    with pytest.raises(ConfigurationError, match="zero vector"):
        MechanismModel.rotational("Arm", 5.0, Live(), about=(0, 0, 0))
    with pytest.raises(ValueError, match="'Gripper'.mass_kg"):
        MechanismModel.fixed("Gripper", 0.0, (0, 0, 0))
    # Mass is checked first, then the supplier, then the axis, as the reference does.
    with pytest.raises(ValueError, match="mass_kg"):
        MechanismModel.linear("Elevator", -1.0, None, along=(0, 0, 0))
    with pytest.raises(ConfigurationError, match="position_m"):
        MechanismModel.linear("Elevator", 1.0, None, along=(0, 0, 0))
    with pytest.raises(ValueError, match="mount_m"):
        MechanismModel.linear("Elevator", 1.0, Live(), mount_m=(0, math.nan, 0))


def test_a_parent_cycle_is_rejected_rather_than_looping_forever():
    selfish = MechanismModel.linear("Loop", 1.0, Live(), child_of="Loop")
    with pytest.raises(ConfigurationError, match="'Loop' is its own ancestor"):
        ArticulatedRobotModel(chassis(), [selfish])
    a = MechanismModel.linear("A", 1.0, Live(), child_of="B")
    b = MechanismModel.linear("B", 1.0, Live(), child_of="A")
    with pytest.raises(ConfigurationError, match=r"'A' is its own ancestor \(child_of chain A -> B -> A\)"):
        ArticulatedRobotModel(chassis(), [a, b])


def test_describe_reports_mass_links_and_com():
    chassis_only = RobotModel(60.0, 0.7, 0.7, com_height_m=0.25)
    lift = MechanismModel.linear("Elevator", 12.0, Live(1.4), mount_m=(0, 0, 0.2))
    tree = ArticulatedRobotModel(chassis_only, [lift])
    assert tree.describe() == "ArticulatedRobotModel[72.0 kg total, 1 link(s), CoM (0.000, 0.000, 0.475) m]"


def test_a_non_finite_position_keeps_the_last_good_one_and_is_named():
    height = Live(1.2)
    tree = ArticulatedRobotModel(chassis(), [elevator(height)])
    good = tree.center_of_mass_m()
    for bad in (math.nan, math.inf, None, "1.0"):
        height.value = bad
        assert tree.update() == ("Elevator",)
        assert tree.center_of_mass_m() == good
    height.value = 0.0
    assert tree.update() == ()
    assert tree.center_of_mass_m() != good


def test_a_custom_link_takes_its_whole_transform_from_the_supplier():
    half = math.sqrt(0.5)
    pose = Live((0.1, 0.2, 0.3, half, 0.0, half, 0.0))  # 90 degrees about +Y
    link = MechanismModel.custom("Turret", 4.0, pose, com_m=(0.5, 0.0, 0.0))
    tree = ArticulatedRobotModel(chassis(), [link])
    # +X in the link frame maps to -Z in the robot frame.
    assert tree.center_of_mass_m() == pytest.approx(
        ((4 * 0.1) / 54, (4 * 0.2) / 54, (50 * 0.2 + 4 * (0.3 - 0.5)) / 54), abs=1e-12
    )
    pose.value = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # a zero quaternion is refused
    assert tree.update() == ("Turret",)


def test_chassis_of_takes_the_mechanisms_off_the_whole_robot():
    whole = RobotModel(60.0, 0.7, 0.7, com_height_m=0.2)
    assert chassis_of(whole, 10.0).mass_kg == 50.0
    with pytest.raises(ConfigurationError, match="leaves nothing for the chassis"):
        chassis_of(whole, 60.0)


def test_the_models_import_no_networktables_and_no_logging():
    code = (
        "import sys\n"
        "import physics_core.models.mass_tree, physics_core.models.stability\n"
        "import physics_core.models.projectile, physics_core.models.uncertainty\n"
        "bad = [m for m in ('ntcore', 'structlog', 'physics_core.adapters') if m in sys.modules]\n"
        "print(bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
