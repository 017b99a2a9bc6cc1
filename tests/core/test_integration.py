"""The core parts of PhysicsIntegrationTest, ported: 60 kg, 0.8 x 0.8 m, CoM 0.25 m, mu 1,
modules at +-0.4 m, samples at the origin with consistent module states."""

from __future__ import annotations

import math

import pytest

from physics_core.core.estimator import PhysicalStateEstimator
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ORIGIN, ChassisSpeeds, ModuleState, PoseObservation, Vector2, VelocityObservation

from corekit import SQUARE_040, rolling, sample


def test_a_confident_velocity_observation_pulls_the_estimate_toward_it_and_tightens_it():
    est = PhysicalStateEstimator()
    est.update(0.0, ORIGIN, ChassisSpeeds(2.0, 0.0, 0.0), Vector2(0, 0), 0.0, 0.0)
    before = est.state.quality.velocity_std_mps
    assert est.apply_velocity_observation(Vector2(3.0, 0.0), 0.001)
    assert est.state.field_velocity.vx_mps == pytest.approx(3.0, abs=0.01)
    assert est.state.quality.velocity_std_mps < before


def test_a_vague_observation_barely_moves_the_estimate():
    est = PhysicalStateEstimator()
    est.update(0.0, ORIGIN, ChassisSpeeds(2.0, 0.0, 0.0), Vector2(0, 0), 0.0, 0.0)
    est.apply_velocity_observation(Vector2(10.0, 0.0), 5.0)
    assert est.state.field_velocity.vx_mps < 2.2


def test_fusion_follows_the_inverse_variance_formula_exactly():
    est = PhysicalStateEstimator()
    est.record_absolute_fix(0.0)
    est.update(0.0, ORIGIN, ChassisSpeeds(2.0, 0.0, 0.0), Vector2(0, 0), 0.0, 0.0)
    se = est.state.quality.velocity_std_mps
    so = 0.2
    est.apply_velocity_observation(Vector2(4.0, 0.0), so)
    w = se**2 / (se**2 + so**2)
    assert est.state.field_velocity.vx_mps == pytest.approx(2.0 + w * 2.0, abs=1e-9)
    assert est.state.quality.velocity_std_mps == pytest.approx(
        math.sqrt(se**2 * so**2 / (se**2 + so**2)), abs=1e-9
    )


def test_the_benefit_of_an_observation_decays_as_the_robot_keeps_moving():
    est = PhysicalStateEstimator()
    est.record_absolute_fix(0.0)
    est.update(0.0, ORIGIN, ChassisSpeeds(2.0, 0.0, 0.0), Vector2(0, 0), 0.0, 0.0)
    est.apply_velocity_observation(Vector2(2.0, 0.0), 0.01)
    tight = est.state.quality.velocity_std_mps
    assert tight < 0.02
    for i in range(1, 101):
        est.update(i * 0.02, ORIGIN, ChassisSpeeds(2.0, 0.0, 0.0), Vector2(0, 0), 0.0, 0.0)
    assert est.state.quality.velocity_std_mps > 5 * tight


def test_observations_before_the_first_update_are_rejected():
    assert not PhysicalStateEstimator().apply_velocity_observation(Vector2(1.0, 0.0), 0.1)


def test_physics_core_routes_a_velocity_observation_into_the_estimator(integration_robot):
    core = PhysicsCore(integration_robot, SQUARE_040)
    core.update(sample(0.0, 2.0))
    assert core.observe(VelocityObservation(0.0, Vector2(3.0, 0.0), 0.005))
    assert core.state().field_velocity.vx_mps == pytest.approx(3.0, abs=0.05)


def run_twelve(robot, with_fix: bool):
    core = PhysicsCore(robot, SQUARE_040)
    if with_fix:
        core.observe(PoseObservation(0.0, ORIGIN))
    out = []
    for i in range(12):
        out.append(core.update(sample(i * 0.02, 3.0)))
    return core, out


def test_replaying_the_same_samples_twice_gives_identical_results(integration_robot):
    (core_a, a), (core_b, b) = run_twelve(integration_robot, True), run_twelve(integration_robot, True)
    assert a == b  # bit for bit, not approximately
    assert core_a.telemetry() == core_b.telemetry()


def test_twelve_samples_at_three_metres_per_second(integration_robot):
    _, fixed = run_twelve(integration_robot, True)
    _, blind = run_twelve(integration_robot, False)
    mean = lambda states: sum(s.quality.confidence for s in states) / len(states)  # noqa: E731
    assert mean(fixed) == pytest.approx(0.99, abs=0.005)
    assert min(s.quality.confidence for s in fixed) == pytest.approx(0.97, abs=0.005)
    assert mean(blind) == pytest.approx(0.60, abs=1e-9)
    assert max(s.speed_mps for s in fixed) == pytest.approx(3.0, abs=0.01)


def test_removing_the_imu_leaves_no_disturbance(integration_robot):
    with_imu = PhysicsCore(integration_robot, SQUARE_040)
    without = PhysicsCore(integration_robot, SQUARE_040)
    for i in range(12):
        with_imu.update(sample(i * 0.02, 3.0, accel=(0.5, 0.0)))
        without.update(sample(i * 0.02, 3.0, accel=None))
    assert without.analyze().disturbance_mps2 == pytest.approx(0.0, abs=1e-12)
    assert with_imu.analyze().disturbance_mps2 >= 0.0


def test_an_injected_differential_slip_is_detected_and_clears_when_it_stops(integration_robot):
    core = PhysicsCore(integration_robot, SQUARE_040)
    core.update(sample(0.0, 2.0))
    t = 0.0
    for _ in range(8):
        t += 0.02
        states = list(rolling(2.0))
        states[2] = ModuleState(2.0 + 2.5, 0.0)
        core.update(sample(t, 2.0, modules=tuple(states)))
    assert core.analyze().is_slipping
    assert core.analyze().worst_module == 2
    for _ in range(22):
        t += 0.02
        core.update(sample(t, 2.0))
    assert not core.analyze().is_slipping


def test_uniform_slip_is_invisible_to_module_scoring_but_shows_up_against_the_imu(integration_robot):
    core = PhysicsCore(integration_robot, SQUARE_040)
    core.update(sample(0.0, 2.0))
    for i in range(1, 11):
        v = 2.0 + i * 0.25  # every wheel claims 12.5 m/s^2 the IMU never feels
        core.update(sample(i * 0.02, v))
    a = core.analyze()
    assert a.slip_factor == pytest.approx(0.0, abs=1e-9)
    assert a.disturbance_mps2 > 5.0
    assert a.is_disturbed
    assert a.last_collision is None  # slip, not a hit


def test_an_injected_impact_becomes_a_collision(integration_robot):
    core = PhysicsCore(integration_robot, SQUARE_040)
    core.update(sample(0.0, 2.0))
    for i in range(1, 7):
        core.update(sample(i * 0.02, 2.0, accel=(0.0, -16.0)))
    assert core.analyze().last_collision is not None
