"""The mass-tree FrameExtension, driven purely: config in, FrameContext built by hand, values out."""

from __future__ import annotations

import math

import pytest

from physics_core.config import parse_config
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import (
    GRAVITY_MPS2 as G,
    NOMINAL_ANALYSIS,
    UNKNOWN_QUALITY,
    ChassisSpeeds,
    PhysicalRobotState,
    PhysicsSample,
    Pose2,
    Vector2,
)
from physics_core.extensions import FrameContext
from physics_core.models.mass_extension import MassTreeExtension
from physics_core.models.robot import DrivetrainModel

DOC = {
    "robot": {"mass_kg": 60.0, "footprint_m": [0.8, 0.8], "com_height_m": 0.2},
    "chassis": {"com_m": [0.0, 0.0, 0.2]},
    "mechanism": [
        {"name": "Elevator", "kind": "linear", "mass_kg": 10.0, "mount_m": [0.0, 0.0, 0.15]},
        {
            "name": "Arm", "kind": "rotational", "mass_kg": 4.0, "parent": "Elevator",
            "mount_m": [0.1, 0.0, 0.05], "axis": [0.0, -1.0, 0.0], "com_m": [0.4, 0.0, 0.0],
            "position_topic": "/Robot/ArmDegrees",
        },
    ],
}
ELEVATOR_KEY = "Elevator position"
ARM_KEY = "Arm position"


def config(doc=DOC):
    return parse_config(doc, "test.toml")


def frame(inputs, pose=Pose2(2.0, 3.0, 0.0), accel=(0.0, 0.0), core=None):
    state = PhysicalRobotState(
        1.0, pose, ChassisSpeeds(0.0, 0.0, 0.0), Vector2(*accel), 0.0, UNKNOWN_QUALITY
    )
    sample = PhysicsSample(1.0, pose, ChassisSpeeds(0.0, 0.0, 0.0))
    return FrameContext(sample, state, NOMINAL_ANALYSIS, inputs, core)


def by_suffix(values):
    return {v.suffix: v for v in values}


def test_it_subscribes_to_each_mechanisms_position_topic():
    ext = MassTreeExtension(config())
    topics = {t.key: (t.topic, t.nt_type) for t in ext.input_topics()}
    assert topics == {
        ELEVATOR_KEY: ("/Catalyst/Elevator/Position", "double"),
        ARM_KEY: ("/Robot/ArmDegrees", "double"),
    }


def test_no_mechanisms_means_no_extension():
    assert MassTreeExtension.from_config(config({"robot": {"mass_kg": 50.0}})) is None
    assert isinstance(MassTreeExtension.from_config(config()), MassTreeExtension)


def test_the_chassis_is_the_robot_less_its_mechanisms():
    ext = MassTreeExtension(config())
    assert ext.tree.chassis.mass_kg == pytest.approx(46.0, abs=1e-12)
    assert ext.tree.total_mass_kg() == pytest.approx(60.0, abs=1e-12)


def test_each_frame_publishes_the_live_tree():
    ext = MassTreeExtension(config())
    out = by_suffix(ext.step(frame({ELEVATOR_KEY: 0.0, ARM_KEY: 0.0})))
    assert set(out) == {
        "Mass/CenterOfMass",
        "Stability/TipMarginMeters",
        "Stability/WheelLoadsNewtons",
        "Mass/Links/Elevator/FieldPose",
        "Mass/Links/Arm/FieldPose",
    }
    com = out["Mass/CenterOfMass"]
    assert com.nt_type == "struct:Translation3d"
    expected_z = (46 * 0.2 + 10 * 0.15 + 4 * 0.2) / 60
    assert com.value == pytest.approx(((4 * 0.5) / 60, 0.0, expected_z), abs=1e-12)
    margin = out["Stability/TipMarginMeters"]
    assert (margin.nt_type, margin.unit) == ("double", "m")
    assert margin.value == pytest.approx(0.4 - 2.0 / 60, abs=1e-12)
    loads = out["Stability/WheelLoadsNewtons"]
    assert loads.nt_type == "double[]" and len(loads.value) == 4
    assert sum(loads.value) == pytest.approx(60 * G, abs=1e-9)
    arm = out["Mass/Links/Arm/FieldPose"]
    assert arm.nt_type == "struct:Pose3d"
    assert arm.value == pytest.approx((2.1, 3.0, 0.2, 1.0, 0.0, 0.0, 0.0), abs=1e-12)


def test_moving_the_elevator_moves_the_com_and_the_margin_in_the_same_frame():
    ext = MassTreeExtension(config())
    accel = (4.0, 0.0)
    low = by_suffix(ext.step(frame({ELEVATOR_KEY: 0.0, ARM_KEY: 0.0}, accel=accel)))
    high = by_suffix(ext.step(frame({ELEVATOR_KEY: 1.2, ARM_KEY: 0.0}, accel=accel)))
    rise = high["Mass/CenterOfMass"].value[2] - low["Mass/CenterOfMass"].value[2]
    assert rise == pytest.approx(14 * 1.2 / 60, abs=1e-12)  # carriage and arm both ride up
    shrink = low["Stability/TipMarginMeters"].value - high["Stability/TipMarginMeters"].value
    assert shrink == pytest.approx(rise / G * 4.0, abs=1e-12)
    assert high["Mass/Links/Elevator/FieldPose"].value[2] == pytest.approx(1.35, abs=1e-12)


def test_a_rotational_position_arrives_in_degrees_and_up_is_up_with_the_flipped_axis():
    ext = MassTreeExtension(config())
    level = by_suffix(ext.step(frame({ELEVATOR_KEY: 0.0, ARM_KEY: 0.0})))
    raised = by_suffix(ext.step(frame({ELEVATOR_KEY: 0.0, ARM_KEY: 90.0})))
    # 90 degrees (not radians) about -Y lifts the arm's 0.4 m CoM straight up.
    assert raised["Mass/CenterOfMass"].value[2] - level["Mass/CenterOfMass"].value[2] == pytest.approx(
        4 * 0.4 / 60, abs=1e-12
    )
    assert raised["Mass/CenterOfMass"].value[0] == pytest.approx(4 * 0.1 / 60, abs=1e-12)


def test_the_tipping_limit_is_set_on_the_core_before_its_update():
    cfg = config()
    ext = MassTreeExtension(cfg)
    core = PhysicsCore(cfg.robot_model())
    static = DrivetrainModel(cfg.robot_model()).max_tipping_acceleration_mps2()
    ext.prepare(core, {ELEVATOR_KEY: 0.0, ARM_KEY: 0.0})
    stowed = core.tipping_limit_mps2
    assert stowed == pytest.approx(ext.stability.worst_case_acceleration_mps2(), abs=0)
    ext.prepare(core, {ELEVATOR_KEY: 1.2, ARM_KEY: 90.0})
    raised = core.tipping_limit_mps2
    assert raised < stowed
    # The arm sits 0.1 m + 0.4 m forward, so the backward direction binds: (0.4 - cx) g / cz.
    cx, _, cz = ext.tree.center_of_mass_m()
    assert raised == pytest.approx((0.4 - cx) * G / cz, abs=1e-9)
    assert raised != static


def test_the_core_uses_the_live_limit_for_tipping_usage():
    cfg = config()
    ext = MassTreeExtension(cfg)
    live, static = PhysicsCore(cfg.robot_model()), PhysicsCore(cfg.robot_model())
    ext.prepare(live, {ELEVATOR_KEY: 1.2, ARM_KEY: 0.0})
    for i in range(5):
        sample = PhysicsSample(
            0.02 * (i + 1), Pose2(0.0, 0.0, 0.0), ChassisSpeeds(0.1 * i, 0.0, 0.0), None,
            Vector2(3.0, 0.0), 0.0,
        )
        live.update(sample)
        static.update(sample)
    assert static.analyze().tipping_usage > 0.0
    ratio = live.analyze().tipping_usage / static.analyze().tipping_usage
    assert ratio == pytest.approx(static.tipping_limit_mps2 / live.tipping_limit_mps2, rel=1e-12)
    assert ratio > 1.0  # the raised elevator makes the same acceleration use more of the margin


def names(extension) -> tuple[str, ...]:
    return tuple(entry.text for entry in extension.degraded_inputs())


def test_a_missing_position_reads_zero_and_is_named_until_it_arrives():
    ext = MassTreeExtension(config())
    assert names(ext) == ("Elevator position", "Arm position")
    out = by_suffix(ext.step(frame({ELEVATOR_KEY: None, ARM_KEY: None})))
    zero = by_suffix(MassTreeExtension(config()).step(frame({ELEVATOR_KEY: 0.0, ARM_KEY: 0.0})))
    assert out["Mass/CenterOfMass"].value == zero["Mass/CenterOfMass"].value
    ext.step(frame({ELEVATOR_KEY: 0.5}))
    assert names(ext) == ("Arm position",)
    ext.step(frame({ELEVATOR_KEY: 0.5, ARM_KEY: 10.0}))
    assert names(ext) == ()


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, True, "1.2", [1.0]])
def test_a_bad_position_keeps_the_last_good_one_names_it_and_never_reaches_the_wire(bad):
    ext = MassTreeExtension(config())
    good = by_suffix(ext.step(frame({ELEVATOR_KEY: 0.7, ARM_KEY: 20.0})))
    after = ext.step(frame({ELEVATOR_KEY: bad, ARM_KEY: 20.0}))
    for value in after:
        numbers = value.value if isinstance(value.value, tuple) else (value.value,)
        assert all(math.isfinite(v) for v in numbers), value
    assert by_suffix(after)["Mass/CenterOfMass"].value == good["Mass/CenterOfMass"].value
    assert names(ext) == ("Elevator position (invalid)",)
    ext.step(frame({ELEVATOR_KEY: 0.7, ARM_KEY: 20.0}))
    assert names(ext) == ()


def test_link_field_poses_follow_the_robot_pose():
    ext = MassTreeExtension(config())
    out = by_suffix(ext.step(frame({ELEVATOR_KEY: 0.8, ARM_KEY: 0.0}, pose=Pose2(3.0, 4.0, math.pi / 2))))
    x, y, z, qw, qx, qy, qz = out["Mass/Links/Elevator/FieldPose"].value
    assert (x, y, z) == pytest.approx((3.0, 4.0, 0.95), abs=1e-12)
    assert (qw, qz) == pytest.approx((math.cos(math.pi / 4), math.sin(math.pi / 4)), abs=1e-12)
    ax, ay, _ = out["Mass/Links/Arm/FieldPose"].value[:3]
    assert (ax, ay) == pytest.approx((3.0, 4.1), abs=1e-12)


def test_a_field_acceleration_is_turned_into_the_robot_frame_for_the_margin():
    ext = MassTreeExtension(config())
    inputs = {ELEVATOR_KEY: 0.0, ARM_KEY: 0.0}
    turned = by_suffix(ext.step(frame(inputs, pose=Pose2(0, 0, math.pi / 2), accel=(0.0, 5.0))))
    straight = by_suffix(ext.step(frame(inputs, pose=Pose2(0, 0, 0.0), accel=(5.0, 0.0))))
    assert turned["Stability/TipMarginMeters"].value == pytest.approx(
        straight["Stability/TipMarginMeters"].value, abs=1e-12
    )


def test_the_daemons_factory_builds_one_extension_per_config_with_mechanisms():
    from physics_core.models.mass_extension import extensions_from_config

    built = extensions_from_config(config())
    assert [type(e) for e in built] == [MassTreeExtension]
    assert extensions_from_config(config({"robot": {"mass_kg": 50.0}})) == []


@pytest.mark.parametrize("extreme", [1e308, -1e308, 1e200, 5e-324])
def test_an_absurd_but_finite_position_never_puts_a_non_finite_value_on_the_wire(extreme):
    ext = MassTreeExtension(config())
    core = PhysicsCore(config().robot_model())
    ext.prepare(core, {ELEVATOR_KEY: extreme, ARM_KEY: extreme})
    assert math.isfinite(core.tipping_limit_mps2) and core.tipping_limit_mps2 > 0.0
    out = ext.step(frame({ELEVATOR_KEY: extreme, ARM_KEY: extreme}, accel=(3.0, -2.0)))
    assert out, "the centre of mass at least is still published"
    for value in out:
        numbers = value.value if isinstance(value.value, tuple) else (value.value,)
        assert all(math.isfinite(v) for v in numbers), value


def test_a_centre_of_mass_past_the_edge_reads_as_tipping_not_as_the_static_margin():
    # An arm 5 kg reaching 2 m forward puts the centre of mass past the front wheels: the tree
    # has no positive tipping limit, and the core must not fall back to the centred figure.
    doc = {
        "robot": {"mass_kg": 20.0, "footprint_m": [0.6, 0.6], "com_height_m": 0.2},
        "mechanism": [
            {"name": "Arm", "kind": "rotational", "mass_kg": 10.0, "axis": [0.0, -1.0, 0.0],
             "mount_m": [0.0, 0.0, 0.3], "com_m": [2.0, 0.0, 0.0]},
        ],
    }
    cfg = config(doc)
    ext = MassTreeExtension(cfg)
    core = PhysicsCore(cfg.robot_model())
    ext.prepare(core, {ARM_KEY: 0.0})
    assert ext.stability.worst_case_acceleration_mps2() <= 0.0
    assert 0.0 < core.tipping_limit_mps2 < 0.01
    for i in range(5):
        core.update(PhysicsSample(0.02 * (i + 1), Pose2(0.0, 0.0, 0.0),
                                  ChassisSpeeds(0.05 * i, 0.0, 0.0), None, Vector2(2.5, 0.0), 0.0))
    analysis = core.analyze()
    assert analysis.is_near_tipping
    assert analysis.describe().startswith("tipping margin")
