"""PhysicsConstraints: the four limits, tightest wins, explain() names them; against an in-memory
source of real core types, the real StabilityModel and mass tree, and the real PhysicsCore."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import (
    ChassisSpeeds,
    LocalizationQuality,
    ModuleState,
    PhysicalRobotState,
    PhysicsAnalysis,
    PhysicsSample,
    Pose2,
    Vector2,
)
from physics_core.errors import ConfigurationError
from physics_core.models.mass_tree import ArticulatedRobotModel, MechanismModel
from physics_core.models.robot import DrivetrainModel, RobotModel
from physics_core.models.stability import StabilityModel
from physics_core.planning.constraints import PhysicsConstraints
from physics_core.planning.power import PowerPredictor

G = 9.80665
ROBOT = RobotModel(60.0, 0.8, 0.8, com_height_m=0.25, friction_coefficient=1.0)


@dataclass
class Snapshot:
    """A frozen view of a core: the three things the constraints read."""

    current_state: PhysicalRobotState
    current_analysis: PhysicsAnalysis
    robot: RobotModel = ROBOT

    def state(self) -> PhysicalRobotState:
        return self.current_state

    def analyze(self) -> PhysicsAnalysis:
        return self.current_analysis

    def drivetrain_model(self) -> DrivetrainModel:
        return DrivetrainModel(self.robot)


def snapshot(confidence=0.95, reason="vision fresh", slip=0.0, accel=(0.0, 0.0), heading=0.0) -> Snapshot:
    quality = LocalizationQuality(confidence, 0.03, 0.01, 0.05, 0.1, reason)
    st = PhysicalRobotState(1.0, Pose2(0.0, 0.0, heading), ChassisSpeeds(0.0, 0.0, 0.0), Vector2(*accel), 0.0, quality)
    return Snapshot(st, PhysicsAnalysis(slip_factor=slip))


def test_a_confident_planted_robot_gets_full_speed():
    limits = PhysicsConstraints(snapshot(), StabilityModel.of_chassis_only(ROBOT), max_speed_mps=4.0)
    assert limits.speed_scale() == 1.0 and limits.max_speed_mps() == 4.0
    assert "no limit binding" in limits.explain() and not limits.is_caution_advised()
    assert limits.max_acceleration_mps2() == pytest.approx(0.85 * G)


def test_the_guides_example_sentence():
    limits = PhysicsConstraints(snapshot(confidence=0.3, reason="vision stale 4.1 s", slip=0.34))
    assert limits.speed_scale() == pytest.approx(0.45)
    assert limits.explain() == (
        "speed scaled to 45%, accel capped at 8.3 m/s^2: confidence LOW (vision stale 4.1 s); wheel slip 34%"
    )


def test_slip_lowers_the_scale_and_is_named():
    limits = PhysicsConstraints(snapshot(slip=0.5))
    assert limits.speed_scale() == pytest.approx(0.75)
    assert "wheel slip 50%" in limits.explain() and limits.is_caution_advised()


def test_an_overdrawn_battery_caps_speed_and_acceleration():
    power = PowerPredictor(lambda: 200.0, lambda: 7.0, 0.02, 7.5)
    limits = PhysicsConstraints(snapshot(), power=power, acceleration_current_a_per_mps2=10.0)
    assert limits.speed_scale() == pytest.approx(0.6)
    assert limits.max_acceleration_mps2() == 0.0
    assert "over the current budget by 25 A" in limits.explain()


def test_power_caps_acceleration_by_headroom_per_amp():
    power = PowerPredictor(lambda: 30.0, lambda: 12.0, 0.02, 7.5)  # 225 A headroom
    limits = PhysicsConstraints(snapshot(), power=power, acceleration_current_a_per_mps2=50.0)
    assert limits.max_acceleration_mps2() == pytest.approx(4.5)


def test_a_lost_estimate_drops_to_the_minimum_scale_and_only_then_can_reach_zero():
    lost = snapshot(confidence=0.05, reason="no absolute fix")
    assert PhysicsConstraints(lost).speed_scale() == 0.25
    assert PhysicsConstraints(lost).is_localization_lost()
    assert PhysicsConstraints(lost, minimum_speed_scale=0.0).speed_scale() == 0.0
    assert PhysicsConstraints(snapshot(slip=1.0), minimum_speed_scale=0.0).speed_scale() == pytest.approx(0.5)
    assert PhysicsConstraints(lost, minimum_speed_scale=0.3).speed_scale() >= 0.3
    assert PhysicsConstraints(lost, confidence_scaling=False).speed_scale() == 1.0


def test_raising_an_elevator_lowers_the_acceleration_cap_and_shows_in_the_tip_margin():
    height = [0.0]
    chassis = RobotModel(45.0, 0.8, 0.8, com_height_m=0.25, friction_coefficient=1.0)
    tree = ArticulatedRobotModel(chassis, [MechanismModel.linear("Elevator", 15.0, lambda: height[0], mount_m=(0.0, 0.0, 0.2))])
    source = snapshot(accel=(6.0, 0.0))
    source.robot = chassis
    limits = PhysicsConstraints(source, StabilityModel(tree))
    stowed = limits.max_acceleration_mps2()
    height[0] = 1.5
    tree.update()
    assert limits.max_acceleration_mps2() < stowed
    assert limits.max_acceleration_mps2((1.0, 0.0)) <= limits.max_acceleration_mps2()
    assert "tip margin" in limits.explain() and limits.is_tip_risk_high()


def test_a_zero_direction_has_no_tipping_limit_to_read():
    limits = PhysicsConstraints(snapshot(), StabilityModel.of_chassis_only(ROBOT))
    assert limits.max_acceleration_mps2((0.0, 0.0)) == 0.0


def test_nan_inputs_never_reach_the_outputs():
    power = PowerPredictor(lambda: math.nan, lambda: 12.0)
    limits = PhysicsConstraints(snapshot(confidence=math.nan, slip=math.nan), power=power, acceleration_current_a_per_mps2=5.0)
    assert limits.speed_scale() == 0.25  # NaN confidence is LOST, nothing else binds
    assert math.isfinite(limits.max_acceleration_mps2())
    assert "NaN" not in limits.explain()


def _sample(t: float, vx: float, modules: tuple[ModuleState, ...]) -> PhysicsSample:
    return PhysicsSample(t, Pose2(vx * t, 0.0, 0.0), ChassisSpeeds(vx, 0.0, 0.0), modules, Vector2(0.0, 0.0), 0.0)


SQUARE = ((0.4, 0.4), (0.4, -0.4), (-0.4, 0.4), (-0.4, -0.4))


def test_with_the_real_core_no_absolute_fix_ever_means_caution_that_names_confidence():
    core = PhysicsCore(ROBOT, SQUARE)
    for i in range(200):
        core.update(_sample(0.02 * i, 1.0, tuple(ModuleState(1.0, 0.0) for _ in range(4))))
    limits = PhysicsConstraints(core, StabilityModel.of_chassis_only(ROBOT), max_speed_mps=4.0)
    assert limits.speed_scale() < 1.0 and limits.is_caution_advised()
    assert "confidence" in limits.explain()


def test_with_the_real_core_slipping_modules_lower_the_scale():
    clean = PhysicsCore(ROBOT, SQUARE)
    slipping = PhysicsCore(ROBOT, SQUARE)
    for i in range(100):
        clean.update(_sample(0.02 * i, 2.0, tuple(ModuleState(2.0, 0.0) for _ in range(4))))
        slipping.update(_sample(0.02 * i, 2.0, (ModuleState(4.0, 0.0), ModuleState(0.5, 0.0), ModuleState(4.0, 0.0), ModuleState(0.5, 0.0))))
    a = PhysicsConstraints(clean, confidence_scaling=False)
    b = PhysicsConstraints(slipping, confidence_scaling=False)
    assert slipping.analyze().slip_factor > 0.2
    assert b.speed_scale() < a.speed_scale()
    assert "wheel slip" in b.explain()


def test_bad_configuration_is_rejected():
    with pytest.raises(ConfigurationError):
        PhysicsConstraints(None)  # type: ignore[arg-type]
    for bad in (dict(max_speed_mps=0.0), dict(usable_fraction=0.0), dict(minimum_speed_scale=1.5), dict(acceleration_current_a_per_mps2=-1.0)):
        with pytest.raises(ConfigurationError):
            PhysicsConstraints(snapshot(), **bad)


def test_an_absurd_battery_reading_is_no_limit_rather_than_infinity_in_the_sentence():
    # Found by the fuzz test: -3.6e306 V gave "over the current budget by Infinity A".
    power = PowerPredictor(lambda: 0.0, lambda: -3.6e306)
    limits = PhysicsConstraints(snapshot(), power=power, acceleration_current_a_per_mps2=5.0)
    assert "Infinity" not in limits.explain() and limits.speed_scale() == 1.0


def test_every_evaluation_reads_as_a_fresh_constraints_would_through_changing_inputs():
    # The sentence is kept while its words' inputs stay the same, and the drivetrain's cap while
    # the model is the same object: neither may outlive a change.
    amps = [40.0]
    power = PowerPredictor(lambda: amps[0], lambda: 12.6 - 0.02 * amps[0], 0.02, 7.5)
    tree_stability = StabilityModel.of_chassis_only(ROBOT)
    source = snapshot()
    kept = PhysicsConstraints(source, tree_stability, power)
    steps = [
        dict(confidence=0.5, reason="no absolute fix yet"),
        dict(confidence=0.5, reason="no absolute fix yet"),
        dict(confidence=0.5, reason="vision stale"),
        dict(confidence=0.3, reason="vision stale"),
        dict(confidence=0.3, reason="vision stale", slip=0.4),
        dict(confidence=0.3, reason="vision stale", slip=0.6),
        dict(confidence=0.95, reason="vision fresh"),
        dict(confidence=0.95, reason="vision fresh", accel=(13.0, 0.0)),
        dict(confidence=0.95, reason="vision fresh", accel=(13.5, 0.0)),
        dict(confidence=0.95, reason="vision fresh"),
    ]
    for i, step in enumerate(steps * 2):
        amps[0] = 40.0 if i % 3 else 330.0  # over the budget every third frame
        fresh_source = snapshot(**step)
        source.current_state, source.current_analysis = fresh_source.current_state, fresh_source.current_analysis
        if i == len(steps):
            source.robot = RobotModel(60.0, 0.8, 0.8, com_height_m=0.25, friction_coefficient=0.5)
        fresh = PhysicsConstraints(source, tree_stability, power)
        assert kept.evaluate() == fresh.evaluate(), step


def test_the_drivetrain_cap_follows_a_new_model_object():
    class Swapping(Snapshot):
        def __init__(self):
            super().__init__(snapshot().current_state, snapshot().current_analysis)
            self.model = DrivetrainModel(ROBOT)

        def drivetrain_model(self) -> DrivetrainModel:
            return self.model

    source = Swapping()
    limits = PhysicsConstraints(source, None, usable_fraction=1.0)
    assert limits.max_acceleration_mps2() == pytest.approx(G)
    source.model = DrivetrainModel(RobotModel(60.0, 0.8, 0.8, com_height_m=0.25, friction_coefficient=0.5))
    assert limits.max_acceleration_mps2() == pytest.approx(0.5 * G)
