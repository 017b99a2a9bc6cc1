"""ADVANCED inside PhysicsCore: same topics as BALANCED, health that says what runs, the fallback."""

from __future__ import annotations

import math

import numpy as np

from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, ModuleState, PhysicsSample, Pose2, Vector2
from physics_core.models.robot import RobotModel
from physics_core.simulation.robot import REALISTIC_SENSORS, SimulatedRobot

MODULES = ((0.37, 0.37), (0.37, -0.37), (-0.37, 0.37), (-0.37, -0.37))
ROBOT = RobotModel(54.4, 0.74, 0.74, 0.0508, 0.20, 0.9)


def _core(profile: str) -> PhysicsCore:
    return PhysicsCore(ROBOT, module_positions_m=MODULES, profile=profile, release_delay_s=0.12)


def _finite(values) -> bool:
    for v in values:
        value = v.value
        items = value if isinstance(value, tuple) else (value,)
        for item in items:
            if isinstance(item, float) and not math.isfinite(item):
                return False
    return True


def test_advanced_publishes_the_same_topics_as_balanced_and_never_a_non_finite_value():
    frames = {}
    for profile in ("BALANCED", "ADVANCED"):
        sim = SimulatedRobot(ROBOT, MODULES, seed=4, sensors=REALISTIC_SENSORS)
        core = _core(profile)
        suffixes = set()
        for i in range(400):
            sim.command(3.0 if i < 200 else 1.0, 0.5, 0.4)
            if i == 100:
                sim.set_friction_scale(0.25)
            if i == 140:
                sim.set_friction_scale(1.0)
            if 250 <= i < 256:
                sim.apply_push(0.0, -18.0)
            sim.step()
            if i % 5 == 0:
                core.observe(sim.vision_pose())
            core.update(sim.sample())
            telemetry = core.telemetry()
            assert _finite(telemetry), (profile, i)
            suffixes.update(v.suffix for v in telemetry)
        frames[profile] = suffixes
    assert frames["ADVANCED"] == frames["BALANCED"]


def _sample(t: float, wheel_mps: float, accel=(0.0, 0.0)) -> PhysicsSample:
    modules = tuple(ModuleState(wheel_mps, 0.0) for _ in MODULES)
    return PhysicsSample(t, Pose2(wheel_mps * t, 0.0, 0.0), ChassisSpeeds(wheel_mps, 0.0, 0.0), modules,
                         None if accel is None else Vector2(*accel), 0.0)


def test_wheels_the_imu_cannot_explain_past_the_budget_fall_back_to_balanced_and_health_says_so():
    # The robot is lifted: the wheels spin at 3 m/s while the IMU feels nothing, for good.
    rng = np.random.default_rng(2)
    advanced = _core("ADVANCED")
    balanced = _core("BALANCED")
    statuses = []
    fell_back_at = recovered_at = None
    for i in range(300):
        t = 0.02 * (i + 1)
        wheel = 0.0 if i < 50 else 3.0
        sample = _sample(t, wheel, (float(rng.normal(0, 0.05)), float(rng.normal(0, 0.05))))
        state = advanced.update(sample)
        reference = balanced.update(sample)
        health = advanced.health(t)
        statuses.append(health.describe())
        assert all(math.isfinite(v) for v in (*state.field_velocity, state.quality.confidence))
        if advanced._estimator.fallen_back and fell_back_at is None:
            fell_back_at = t
            # While fallen back the published state is the BALANCED estimator's own (the one that
            # runs beside the filter; a separate BALANCED core agrees to rounding, since ADVANCED
            # also quiets the disturbance residual while wheels re-grip).
            assert state is advanced._estimator._balanced.state
            assert abs(state.field_velocity.vx_mps - reference.field_velocity.vx_mps) < 1e-3
            assert health.describe().startswith("healthy (BALANCED: ADVANCED fell back 0.0 s ago (wheels and IMU")
        if fell_back_at is not None and recovered_at is None and health.profile == "ADVANCED":
            recovered_at = t
            assert health.describe() == "healthy (ADVANCED, fell back to BALANCED for 0.5 s)"
    # A fresh filter publishes its twin until it has earned it (tests/advanced/test_warmup.py).
    assert statuses[0].startswith("healthy (BALANCED: ADVANCED warming up (0 of 25 wheel readings")
    assert statuses[40] == "healthy (ADVANCED)"
    # Rejected from the jump at t = 1.02 s until the 2 s budget ran out, then BALANCED for 0.5 s.
    assert fell_back_at is not None and abs(fell_back_at - 3.04) < 0.05
    assert recovered_at is not None and abs(recovered_at - fell_back_at - 0.52) < 0.05
    assert advanced._estimator.fallback_count == 1
    assert statuses[-1] == "healthy (ADVANCED)"  # the notice is held for 2 s of samples, then cleared


def test_a_non_finite_covariance_falls_back_instead_of_reaching_the_wire():
    core = _core("ADVANCED")
    for i in range(20):
        core.update(_sample(0.02 * (i + 1), 2.0))
    core._estimator._p[0] = math.nan
    state = core.update(_sample(0.42, 2.0))
    assert core._estimator.fallen_back and core._estimator.fallback_reason == "filter went non-finite"
    assert state.field_velocity.vx_mps == 2.0 or math.isfinite(state.field_velocity.vx_mps)
    assert _finite(core.telemetry())
    for i in range(40):
        core.update(_sample(0.44 + 0.02 * i, 2.0))
    assert not core._estimator.fallen_back and _finite(core.telemetry())


def test_without_an_accelerometer_advanced_publishes_balanceds_estimate_and_says_so():
    runs = []
    for profile in ("BALANCED", "ADVANCED"):
        core = _core(profile)
        for i in range(30):
            core.update(_sample(0.02 * (i + 1), 1.0 + 0.05 * i, accel=None))
        runs.append((core.telemetry(), core.health(0.6)))
    (balanced, _), (advanced, health) = runs
    assert [(v.suffix, v.value) for v in advanced] == [(v.suffix, v.value) for v in balanced]
    assert health.profile == "BALANCED"
    assert health.describe() == "healthy (BALANCED: ADVANCED needs an accelerometer reading)"


def test_systemcore_runs_balanced_and_health_names_balanced():
    core = _core("SYSTEMCORE")
    core.update(_sample(0.02, 1.0))
    health = core.health(0.02)
    assert health.profile == "BALANCED"
    assert health.describe() == "healthy (BALANCED, SYSTEMCORE is reserved)"


def test_advanced_core_reset_forgets_the_filter():
    core = _core("ADVANCED")
    for i in range(20):
        core.update(_sample(0.02 * (i + 1), 2.0, (0.5, 0.0)))
    core.reset()
    assert not core.health(0.0).running and core.telemetry() == []
    assert core._estimator.wheel_scale == 1.0 and core._estimator.accelerometer_bias_mps2 == (0.0, 0.0)
