"""StabilityModelTest ported: square 0.8 m, 60 kg, CoM 0.25 m centred; plus the guide's example."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from physics_core.core.types import GRAVITY_MPS2 as G
from physics_core.models.mass_tree import ArticulatedRobotModel, MechanismModel
from physics_core.models.robot import DrivetrainModel, RobotModel
from physics_core.models.stability import StabilityModel, to_robot_frame


def square(com_height_m: float = 0.25, mass_kg: float = 60.0) -> RobotModel:
    return RobotModel(mass_kg, 0.8, 0.8, com_height_m=com_height_m, friction_coefficient=1.0)


@pytest.fixture
def stability() -> StabilityModel:
    return StabilityModel.of_chassis_only(square())


def test_a_stationary_balanced_robot_sits_in_the_middle_of_its_footprint(stability):
    assert stability.zero_moment_point((0.0, 0.0)) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert stability.tip_margin_m((0.0, 0.0)) == pytest.approx(0.4, abs=1e-12)
    assert not stability.is_tipping((0.0, 0.0))


def test_the_zero_moment_point_moves_opposite_the_acceleration(stability):
    zx, zy = stability.zero_moment_point((G, 0.0))
    assert zx == pytest.approx(-0.25, abs=1e-12)
    assert zy == pytest.approx(0.0, abs=1e-12)
    assert stability.tip_margin_m((G, 0.0)) == pytest.approx(0.15, abs=1e-12)


def test_the_tipping_limit_agrees_with_the_closed_form_when_the_mass_is_centred(stability):
    closed_form = G * 0.4 / 0.25
    assert stability.max_acceleration_mps2((1.0, 0.0)) == pytest.approx(closed_form, abs=1e-9)
    assert stability.max_acceleration_mps2((0.0, 1.0)) == pytest.approx(closed_form, abs=1e-9)
    assert stability.worst_case_acceleration_mps2() == pytest.approx(closed_form, abs=1e-9)


@pytest.mark.parametrize(
    "track, wheelbase, height",
    [(0.8, 0.8, 0.25), (0.74, 0.74, 0.20), (0.9, 0.5, 0.31), (0.6, 0.7, 0.9), (0.55, 0.55, 0.17)],
)
def test_the_worst_case_equals_the_drivetrain_models_tipping_limit(track, wheelbase, height):
    robot = RobotModel(54.0, track, wheelbase, com_height_m=height)
    stability = StabilityModel.of_chassis_only(robot)
    expected = DrivetrainModel(robot).max_tipping_acceleration_mps2()
    assert stability.worst_case_acceleration_mps2() == expected  # bit for bit, not just 1e-9
    for direction in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        limit = stability.max_acceleration_mps2(direction)
        expected_axis = G * (wheelbase if direction[0] else track) / 2.0 / height
        assert limit == pytest.approx(expected_axis, abs=1e-9)


def test_accelerating_right_at_the_limit_leaves_exactly_no_margin(stability):
    limit = stability.max_acceleration_mps2((1.0, 0.0))
    assert stability.tip_margin_m((limit, 0.0)) == pytest.approx(0.0, abs=1e-12)
    assert stability.is_tipping((1.01 * limit, 0.0))
    assert not stability.is_tipping((0.99 * limit, 0.0))


def test_raising_an_elevator_tightens_the_tipping_limit():
    height = [0.0]
    lift = MechanismModel.linear("Elevator", 12.0, lambda: height[0], mount_m=(0.0, 0.0, 0.2))
    tree = ArticulatedRobotModel(square(mass_kg=60.0), [lift])
    stability = StabilityModel(tree)
    stowed = stability.worst_case_acceleration_mps2()
    height[0] = 1.4
    tree.update()
    assert tree.center_of_mass_height_m() == pytest.approx(0.475, abs=1e-12)
    raised = stability.worst_case_acceleration_mps2()
    assert raised == pytest.approx(G * 0.4 / 0.475, abs=1e-9)
    assert raised == pytest.approx(8.258, abs=1e-3)
    assert raised < stowed


def test_the_guides_worked_example_shrinks_the_tip_margin_by_the_raised_com():
    """10 kg carriage raised 1.2 m on a 60 kg robot: the CoM climbs 0.20 m, and at a given
    acceleration the margin shrinks by (0.20 / g) * a."""
    height = [0.0]
    chassis = RobotModel(50.0, 0.8, 0.8, com_height_m=0.2)
    lift = MechanismModel.linear("Elevator", 10.0, lambda: height[0], mount_m=(0.0, 0.0, 0.15))
    tree = ArticulatedRobotModel(chassis, [lift])
    stability = StabilityModel(tree)
    accel = (5.0, 0.0)
    stowed_h, stowed_margin = tree.center_of_mass_height_m(), stability.tip_margin_m(accel)
    stowed_limit = stability.worst_case_acceleration_mps2()
    height[0] = 1.2
    tree.update()
    assert tree.center_of_mass_height_m() - stowed_h == pytest.approx(0.20, abs=1e-9)
    raised_margin = stability.tip_margin_m(accel)
    assert stowed_margin - raised_margin == pytest.approx(0.20 / G * 5.0, abs=1e-9)
    assert stability.worst_case_acceleration_mps2() == pytest.approx(
        stowed_limit * stowed_h / tree.center_of_mass_height_m(), abs=1e-9
    )


def test_an_offset_center_of_mass_makes_the_robot_harder_to_tip_one_way_than_the_other():
    nose = MechanismModel.fixed("Nose", 20.0, (0.30, 0.0, 0.25))
    stability = StabilityModel(ArticulatedRobotModel(square(), [nose]))
    forward = stability.max_acceleration_mps2((1.0, 0.0))
    backward = stability.max_acceleration_mps2((-1.0, 0.0))
    assert forward > backward
    assert stability.worst_case_acceleration_mps2() == pytest.approx(backward, abs=1e-12)


def test_wheel_loads_sum_to_the_robots_weight_and_shift_under_acceleration(stability):
    resting = stability.wheel_loads_n((0.0, 0.0))
    assert resting == pytest.approx((60 * G / 4,) * 4, abs=1e-9)
    fl, fr, bl, br = stability.wheel_loads_n((5.0, 0.0))
    assert fl + fr + bl + br == pytest.approx(60 * G, abs=1e-9)
    assert bl > fl and br > fr
    assert bl == pytest.approx(br, abs=1e-12)
    assert fl == pytest.approx(100.22, abs=0.01)
    assert bl == pytest.approx(193.97, abs=0.01)


def test_a_wheel_at_the_tipping_limit_carries_no_load(stability):
    limit = stability.max_acceleration_mps2((1.0, 0.0))
    fl, fr, bl, br = stability.wheel_loads_n((limit, 0.0))
    assert fl == pytest.approx(0.0, abs=1e-9) and fr == pytest.approx(0.0, abs=1e-9)
    assert bl > 0 and br > 0
    assert stability.load_balance((limit, 0.0)) == pytest.approx(0.0, abs=1e-9)


def test_a_lifted_wheel_reads_zero_rather_than_negative(stability):
    loads = stability.wheel_loads_n((2.0 * stability.max_acceleration_mps2((1.0, 0.0)), 0.0))
    assert min(loads) == 0.0


def test_load_balance_is_one_when_planted_and_falls_as_it_leans(stability):
    assert stability.load_balance((0.0, 0.0)) == pytest.approx(1.0, abs=1e-12)
    leaning = stability.load_balance((5.0, 0.0))
    assert 0.0 < leaning < 1.0
    assert leaning == pytest.approx(0.681, abs=1e-3)


def test_field_relative_acceleration_is_rotated_into_the_robot_frame(stability):
    assert to_robot_frame((0.0, 6.0), math.radians(90)) == pytest.approx((6.0, 0.0), abs=1e-12)
    assert stability.tip_margin_field_m((0.0, 6.0), math.radians(90)) == pytest.approx(
        stability.tip_margin_m((6.0, 0.0)), abs=1e-12
    )
    assert to_robot_frame(None, 1.0) == (0.0, 0.0)


def test_a_degenerate_or_null_input_is_handled_rather_than_throwing(stability):
    assert stability.tip_margin_m(None) == pytest.approx(0.4, abs=1e-12)
    assert stability.max_acceleration_mps2(None) == 0.0
    assert stability.max_acceleration_mps2((0.0, 0.0)) == 0.0
    with pytest.raises(ValueError, match="StabilityModel.tree"):
        StabilityModel(None)


def test_a_com_outside_the_footprint_has_no_safe_acceleration():
    overhang = MechanismModel.fixed("Overhang", 40.0, (1.5, 0.0, 0.3))
    stability = StabilityModel(ArticulatedRobotModel(square(), [overhang]))
    assert stability.max_acceleration_mps2((1.0, 0.0)) == 0.0
    assert stability.is_tipping(None)


def test_a_robot_with_its_mass_on_the_carpet_has_no_tipping_limit():
    stability = StabilityModel.of_chassis_only(square(com_height_m=1e-12))
    assert stability.max_acceleration_mps2((1.0, 0.0)) == math.inf


def test_describe():
    stability = StabilityModel.of_chassis_only(square())
    assert stability.describe() == (
        "StabilityModel[CoM h=0.250 m, worst-case tip limit 15.7 m/s^2, margin at rest 0.400 m]"
    )


# --- properties over random robots (hypothesis, derandomised so every run is the same) ----------

_offsets = st.tuples(
    st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(0.05, 1.2)
)
_accels = st.tuples(st.floats(-30.0, 30.0), st.floats(-30.0, 30.0))


def _robot_with_mass_at(position):
    return StabilityModel(ArticulatedRobotModel(square(), [MechanismModel.fixed("Mass", 15.0, position)]))


@settings(max_examples=150, deadline=None, derandomize=True)
@given(_offsets, _accels)
def test_wheels_all_carry_load_exactly_while_the_margin_is_positive(position, accel):
    stability = _robot_with_mass_at(position)
    margin = stability.tip_margin_m(accel)
    loads = stability.wheel_loads_n(accel)
    weight = stability.tree.total_mass_kg() * G
    if margin > 1e-9:
        assert min(loads) > 0.0
        assert sum(loads) == pytest.approx(weight, rel=1e-12)
        assert not stability.is_tipping(accel)
    elif margin < -1e-9:
        assert min(loads) == 0.0
        assert stability.is_tipping(accel)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(_offsets, st.floats(0.0, 2.0 * math.pi))
def test_the_max_acceleration_in_a_direction_brings_the_margin_exactly_to_zero(position, angle):
    stability = _robot_with_mass_at(position)
    direction = (math.cos(angle), math.sin(angle))
    limit = stability.max_acceleration_mps2(direction)
    assert limit > 0.0  # the CoM stays inside a 0.8 m square for these offsets
    at_limit = (limit * direction[0], limit * direction[1])
    assert stability.tip_margin_m(at_limit) == pytest.approx(0.0, abs=1e-9)
    assert stability.tip_margin_m((0.99 * at_limit[0], 0.99 * at_limit[1])) > 0.0
    assert stability.worst_case_acceleration_mps2() <= limit + 1e-9
