"""The mass tree takes each frame's positions once: step finds the objects prepare took and skips
them, and that shortcut never hides a change (a mapping reused and edited, a value object seen
again after a bad one)."""

from __future__ import annotations

import math

from physics_core.config import parse_config
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import UNKNOWN_QUALITY, ChassisSpeeds, PhysicalRobotState, PhysicsSample, Pose2, Vector2
from physics_core.extensions import FrameContext
from physics_core.models.mass_extension import MassTreeExtension
from physics_core.models.stability import StabilityModel

DOC = {
    "robot": {"mass_kg": 60.0, "footprint_m": [0.8, 0.8], "com_height_m": 0.2},
    "mechanism": [
        {"name": "Elevator", "kind": "linear", "mass_kg": 10.0, "mount_m": [0.0, 0.0, 0.15]},
        {"name": "Arm", "kind": "rotational", "mass_kg": 4.0, "parent": "Elevator",
         "mount_m": [0.1, 0.0, 0.05], "axis": [0.0, -1.0, 0.0], "com_m": [0.4, 0.0, 0.0]},
    ],
}


def _frame(inputs, accel=(1.5, -0.5)):
    pose = Pose2(2.0, 3.0, 0.4)
    state = PhysicalRobotState(1.0, pose, ChassisSpeeds(0.0, 0.0, 0.0), Vector2(*accel), 0.0, UNKNOWN_QUALITY)
    return FrameContext(PhysicsSample(1.0, pose, ChassisSpeeds(0.0, 0.0, 0.0)), state, None, inputs, None)


def _run(extension, core, inputs):
    extension.prepare(core, inputs)
    values = {v.suffix: v.value for v in extension.step(_frame(inputs))}
    return values, tuple(entry.text for entry in extension.degraded_inputs()), core.tipping_limit_mps2


def test_one_mapping_edited_in_place_gives_what_fresh_mappings_give():
    config = parse_config(DOC, "absorb.toml")
    reused_ext, fresh_ext = MassTreeExtension(config), MassTreeExtension(config)
    reused_core, fresh_core = PhysicsCore(config.robot_model()), PhysicsCore(config.robot_model())
    arm_bad = object()
    elevator_values = [0.3, 0.3, math.nan, 0.5, math.nan, 0.5, 0.7, True, 0.7]
    arm_values = [10.0, arm_bad, 20.0, 20.0, None, 35.0, math.inf, 35.0, -5.0]
    reused: dict = {}
    for elevator, arm in zip(elevator_values, arm_values):
        reused["Elevator position"] = elevator
        reused["Arm position"] = arm
        fresh = {"Elevator position": elevator, "Arm position": arm}
        assert _run(reused_ext, reused_core, reused) == _run(fresh_ext, fresh_core, fresh)


def test_the_same_value_object_after_a_bad_one_is_taken_again():
    ext = MassTreeExtension(parse_config(DOC, "absorb.toml"))
    core = PhysicsCore(parse_config(DOC, "absorb.toml").robot_model())
    height = 0.6
    _run(ext, core, {"Elevator position": height, "Arm position": 0.0})
    moved_com = ext.tree.center_of_mass_m()
    _, degraded, _ = _run(ext, core, {"Elevator position": math.nan, "Arm position": 0.0})
    assert degraded == ("Elevator position (invalid)",)
    _, degraded, _ = _run(ext, core, {"Elevator position": height, "Arm position": 0.0})
    assert degraded == () and ext.tree.center_of_mass_m() == moved_com


def test_the_margin_and_loads_together_are_the_two_calls_apart():
    config = parse_config(DOC, "absorb.toml")
    ext = MassTreeExtension(config)
    ext.prepare(PhysicsCore(config.robot_model()), {"Elevator position": 0.9, "Arm position": 40.0})
    stability: StabilityModel = ext.stability
    for accel in (None, (0.0, 0.0), (3.0, -1.0), (-25.0, 40.0), (math.nan, 0.0)):
        margin, loads = stability.tip_margin_and_wheel_loads(accel)
        alone = stability.tip_margin_m(accel)
        assert margin == alone or (math.isnan(margin) and math.isnan(alone))
        assert repr(loads) == repr(stability.wheel_loads_n(accel))


def test_an_int_or_float_subclass_position_moves_the_joint_as_the_plain_float_does():
    from physics_core.models.mass_tree import ArticulatedRobotModel, MechanismModel
    from physics_core.models.robot import RobotModel

    class Metres(float):
        pass

    chassis = RobotModel(48.0, 0.74, 0.74, com_height_m=0.18)
    trees = {}
    for label, value in (("float", 1.0), ("int", 1), ("subclass", Metres(1.0)), ("bool", True)):
        link = MechanismModel.linear("Elevator", 8.0, lambda v=value: v, mount_m=(0.05, 0.0, 0.15))
        tree = ArticulatedRobotModel(chassis, [link])
        trees[label] = (tree.center_of_mass_m(), tree.pose_of("Elevator"), tree.rejected_links)
    assert trees["int"] == trees["subclass"] == trees["float"]
    assert trees["float"][0][2] > 0.3 and trees["float"][2] == ()
    assert trees["bool"][2] == ("Elevator",)  # a bool is refused, as before
