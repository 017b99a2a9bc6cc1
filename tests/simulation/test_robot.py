"""SimulatedRobot against the reference's noise-free traces (spec §1.10) and its own contracts."""

from __future__ import annotations

import math

import pytest

from physics_core.core.types import GRAVITY_MPS2, Pose2
from physics_core.models.robot import RobotModel
from physics_core.simulation.robot import (
    REALISTIC_SENSORS,
    RectangularField,
    SensorModel,
    SimulatedRobot,
    WheelModel,
)

VALIDATOR_ROBOT = RobotModel(55.0, 0.7, 0.7, 0.0508, 0.22, 1.0)
MODULES = ((0.35, 0.35), (0.35, -0.35), (-0.35, 0.35), (-0.35, -0.35))


def sim(**kwargs) -> SimulatedRobot:
    return SimulatedRobot(VALIDATOR_ROBOT, MODULES, **kwargs)


def test_a_step_launch_slips_for_three_loops_then_resyncs_as_the_reference_does():
    s = sim()
    s.command(3.0)
    rows = {}
    for i in range(1, 101):
        s.step()
        rows[i] = (s.true_velocity_mps.x, s.wheel_velocity_mps.x, s.true_acceleration_mps2.x,
                   s.is_slipping, s.true_pose.x_m, s.odometry_pose.x_m)
    assert rows[1] == pytest.approx((0.196133, 0.24, 9.80665, True, 0.00392266, 0.0048), abs=1e-9)
    assert rows[3][3] and not rows[4][3]
    assert rows[4][:3] == pytest.approx((0.781327, 0.710868, 9.646404), abs=1e-6)
    assert rows[10][:3] == pytest.approx((1.654697, 1.422514, 5.849145), abs=1e-6)
    assert rows[100][4] == pytest.approx(5.289038, abs=1e-6)
    assert rows[100][5] == pytest.approx(5.244182, abs=1e-6)
    assert s.odometry_error_m == pytest.approx(0.044856, abs=1e-6)


def test_slip_makes_the_wheels_over_report_and_drifts_the_odometry():
    s = sim()
    s.command(2.0)
    s.step(40)
    assert s.odometry_error_m == pytest.approx(0.025659, abs=1e-6)
    s.set_friction_scale(0.2)
    s.command(6.0)
    s.step(30)
    assert s.true_acceleration_mps2.x == pytest.approx(0.2 * GRAVITY_MPS2, abs=1e-9)
    assert s.wheel_velocity_mps.x == pytest.approx(10.3302, abs=1e-4)
    assert s.true_velocity_mps.x == pytest.approx(3.1056, abs=1e-4)
    assert s.odometry_error_m == pytest.approx(2.3538, abs=1e-4)
    s.apply_perfect_vision_correction()
    assert s.odometry_error_m == pytest.approx(0.0, abs=1e-9)


def test_the_simulator_respects_its_own_traction_limit():
    s = sim(sensors=REALISTIC_SENSORS)
    s.command(10.0)
    peak = 0.0
    for _ in range(30):
        s.step()
        s.sample()
        peak = max(peak, s.true_acceleration_mps2.norm())
    assert peak <= GRAVITY_MPS2 * 1.001
    assert s.is_slipping


def test_a_push_is_not_limited_by_traction_and_the_wheels_skid_through_it():
    s = sim()
    s.apply_push(0.0, -20.0)
    s.step()
    assert tuple(s.true_velocity_mps) == pytest.approx((0.0, -0.4))
    assert tuple(s.true_acceleration_mps2) == pytest.approx((0.0, -20.0))
    assert tuple(s.wheel_velocity_mps) == (0.0, 0.0)
    s.step()
    assert tuple(s.true_acceleration_mps2) == pytest.approx((0.0, 1.6))
    assert tuple(s.true_velocity_mps) == pytest.approx((0.0, -0.368))
    assert s.wheel_velocity_mps.y == pytest.approx(-0.2208)


def test_a_module_bias_reaches_that_module_only_and_not_the_chassis_speeds():
    s = sim()
    s.command(3.0)
    s.step(41)
    assert not s.has_module_slip
    s.set_module_slip_bias(1, 1.5)
    assert s.has_module_slip
    sample = s.sample()
    assert sample.module_states[1].speed_mps == pytest.approx(4.392309, abs=1e-6)
    assert sample.module_states[0].speed_mps == pytest.approx(2.892309, abs=1e-6)
    assert sample.robot_speeds.vx_mps == pytest.approx(2.892309, abs=1e-6)
    with pytest.raises(ValueError, match="module index must be 0..3, got 4"):
        s.set_module_slip_bias(4, 1.0)


def test_the_wheel_radius_error_shows_in_the_reported_speed():
    s = sim(sensors=SensorModel(wheel_radius_error=1.05))
    s.command(3.0)
    s.step(100)
    assert s.true_speed_mps == pytest.approx(2.99926, abs=1e-5)
    assert s.wheel_velocity_mps.norm() == pytest.approx(3.14917, abs=1e-5)
    assert s.sample().robot_speeds.vx_mps == pytest.approx(3.14917, abs=1e-5)


def test_a_seeded_simulator_is_deterministic_and_draws_seven_numbers_per_sample():
    def run(seed):
        s = sim(sensors=REALISTIC_SENSORS, seed=seed)
        s.command(2.0, 0.5, 0.3)
        out = []
        for _ in range(20):
            s.step()
            out.append(s.sample())
        return out, s._rng.bit_generator.state

    a, state_a = run(4)
    b, _ = run(4)
    c, _ = run(5)
    assert a == b
    assert a != c
    import numpy as np

    g = np.random.default_rng(4)
    g.standard_normal(7 * 20)
    assert g.bit_generator.state == state_a


def test_reset_returns_to_the_start_and_clears_faults():
    s = sim()
    s.command(3.0, 1.0, 0.5)
    s.set_module_slip_bias(2, 1.0)
    s.step(50)
    assert math.hypot(s.true_pose.x_m, s.true_pose.y_m) > 1.0
    s.reset()
    assert s.true_pose == Pose2(0.0, 0.0, 0.0)
    assert s.true_speed_mps == 0.0 and s.timestamp_s == 0.0
    assert not s.has_module_slip


def test_samples_are_stamped_after_the_step_and_carry_the_odometry_pose():
    s = sim()
    s.command(1.0)
    s.step()
    sample = s.sample()
    assert sample.timestamp_s == pytest.approx(0.02)
    assert sample.pose == s.odometry_pose
    assert len(sample.module_states) == 4


@pytest.mark.parametrize(
    ("restitution", "friction", "exit_vx"),
    [(0.60, 0.30, 1.453068), (0.0, 0.30, 0.0), (0.35, 0.42, 1.109799)],
)
def test_a_wall_hit_keeps_the_bumper_share_of_the_approach_speed(restitution, friction, exit_vx):
    robot = RobotModel(55.0, 0.86, 0.86, 0.0508, 0.22, 1.05)
    s = SimulatedRobot(
        robot, ((0.29, 0.29),) * 4, starting_pose=Pose2(8.0, 4.0, 0.0),
        field=RectangularField(wall_restitution=restitution, wall_friction=friction),
    )
    s.command(-4.0)
    while s.collision_count == 0:
        s.step()
    assert s.timestamp_s == pytest.approx(2.16)
    assert s.true_pose.x_m == pytest.approx(0.428, abs=1e-9)
    assert s.true_velocity_mps.x == pytest.approx(exit_vx, abs=1e-6)
    assert s.wheel_velocity_mps.x == pytest.approx(-3.9994, abs=1e-4)
    assert s.last_contact.what == "wall x-"


def test_a_robot_without_a_field_drives_through_walls():
    s = sim()
    s.command(-4.0)
    s.step(150)
    assert s.true_pose.x_m < -1.0 and s.collision_count == 0


def test_velocity_controlled_wheels_reach_the_command_and_then_hold_a_lasting_mismatch():
    s = sim(wheel_model=WheelModel.VELOCITY_CONTROLLED)
    s.command(2.0)
    s.step(60)
    assert s.wheel_velocity_mps.x == pytest.approx(2.0, abs=1e-6)
    assert s.true_velocity_mps.x == pytest.approx(2.0, abs=1e-6)
    s.set_friction_scale(0.25)
    s.command(4.5)
    wheel_speeds, true_speeds = [], []
    for _ in range(30):
        s.step()
        wheel_speeds.append(s.wheel_velocity_mps.x)
        true_speeds.append(s.true_velocity_mps.x)
    # Within a few loops the wheels are at the command and stay there: no acceleration left.
    assert wheel_speeds[5] == pytest.approx(4.5, abs=0.05)
    assert wheel_speeds[-1] - wheel_speeds[-2] == pytest.approx(0.0, abs=1e-6)
    # The chassis is held to the traction limit, so the velocity gap lasts.
    assert s.is_slipping
    assert true_speeds[-1] - true_speeds[-2] == pytest.approx(0.25 * GRAVITY_MPS2 * 0.02, abs=1e-9)
    assert wheel_speeds[-1] - true_speeds[-1] > 1.0


def test_bad_construction_is_refused_with_one_line():
    with pytest.raises(ValueError, match="loop_period_s: must be a positive number, got 0"):
        sim(loop_period_s=0)
    with pytest.raises(ValueError, match="wheel_radius_error"):
        SensorModel(wheel_radius_error=-1.0)
    with pytest.raises(ValueError, match="at least one module"):
        SimulatedRobot(VALIDATOR_ROBOT, ())


def test_friction_scale_is_clamped_at_zero_and_refuses_nan():
    s = sim()
    s.set_friction_scale(-1.0)
    assert s.friction_scale == 0.0 and s.traction_limit_mps2 == 0.0
    with pytest.raises(ValueError, match="set_friction_scale: must be a finite number, got nan"):
        s.set_friction_scale(float("nan"))


def test_velocity_controlled_wheels_hold_their_speed_through_a_hit():
    s = sim(wheel_model=WheelModel.VELOCITY_CONTROLLED)
    s.command(2.0)
    s.step(40)
    s.apply_push(0.0, -20.0)
    s.step()
    assert s.true_velocity_mps.y == pytest.approx(-0.4)
    assert s.wheel_velocity_mps.y == pytest.approx(0.0, abs=1e-9)
    assert s.wheel_velocity_mps.x == pytest.approx(2.0, abs=1e-6)
