"""DisturbanceInjector: a pure transform of samples (spec §3)."""

from __future__ import annotations

import pytest

from physics_core.core.types import ChassisSpeeds, ModuleState, PhysicsSample, Pose2, Vector2
from physics_core.simulation.injector import DisturbanceInjector


def sample(acceleration=Vector2(0.5, 0.0)) -> PhysicsSample:
    return PhysicsSample(
        1.0, Pose2(1.0, 2.0, 0.3), ChassisSpeeds(2.0, 0.1, 0.2),
        tuple(ModuleState(2.0, 0.1 * i) for i in range(4)), acceleration, 0.2,
    )


def test_an_empty_or_disabled_injector_returns_the_same_sample():
    s = sample()
    assert DisturbanceInjector().apply(s) is s
    inj = DisturbanceInjector().slip_module(1, 2.0).set_enabled(False)
    assert inj.apply(s) is s
    assert inj.set_enabled(True).apply(s) is not s


def test_module_slip_touches_that_module_only_and_repeats_add_up():
    s = sample()
    out = DisturbanceInjector().slip_module(2, 1.0).slip_module(2, 1.5).slip_module(9, 5.0).apply(s)
    assert [m.speed_mps for m in out.module_states] == [2.0, 2.0, 4.5, 2.0]
    assert [m.angle_rad for m in out.module_states] == [m.angle_rad for m in s.module_states]
    assert out.robot_speeds == s.robot_speeds
    assert s.module_states[2].speed_mps == 2.0  # the input is untouched
    with pytest.raises(ValueError, match="index must be >= 0, got -1"):
        DisturbanceInjector().slip_module(-1, 1.0)


def test_uniform_slip_reaches_every_module_and_the_chassis_vx():
    out = DisturbanceInjector().slip_all_wheels(0.75).apply(sample())
    assert all(m.speed_mps == 2.75 for m in out.module_states)
    assert out.robot_speeds == ChassisSpeeds(2.75, 0.1, 0.2)
    out = DisturbanceInjector().slip_all_wheels(0.75).set_wheel_speed_bias(0.25).apply(sample())
    assert out.robot_speeds.vx_mps == 2.25


def test_an_impact_adds_to_the_imu_or_becomes_it():
    inj = DisturbanceInjector().impact(0.0, -16.0)
    assert inj.apply(sample()).robot_acceleration_mps2 == Vector2(0.5, -16.0)
    assert inj.apply(sample(acceleration=None)).robot_acceleration_mps2 == Vector2(0.0, -16.0)
    assert inj.set_impact(None).apply(sample(acceleration=None)).robot_acceleration_mps2 is None


def test_pose_time_and_yaw_rate_always_pass_through():
    s = sample()
    out = DisturbanceInjector().slip_all_wheels(1.0).impact(3.0, 0.0).slip_module(0, 1.0).apply(s)
    assert (out.timestamp_s, out.pose, out.yaw_rate_rad_per_s) == (s.timestamp_s, s.pose, s.yaw_rate_rad_per_s)


def test_clear_removes_faults_and_keeps_the_enabled_flag():
    inj = DisturbanceInjector().slip_module(0, 1.0).impact(1.0, 1.0).set_enabled(False).clear()
    assert not inj.has_faults and not inj.is_enabled


def test_a_non_finite_fault_is_refused():
    with pytest.raises(ValueError, match="must be a finite number, got nan"):
        DisturbanceInjector().slip_all_wheels(float("nan"))
