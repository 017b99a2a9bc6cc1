"""Scenario 1 on robots that grip better than mu 1: the wheel distrust must not give up early.

The reference's distrust is an acceleration shortfall over mu*g: a grippier robot needed a larger
shortfall for full distrust, and once the shortfall faded the still-spinning wheels were trusted
again at once. The light robot (mu 1.1) got 24% against the 30% bar, a mu 1.3 robot 5%.
"""

from __future__ import annotations

import math

import pytest

from physics_core.core.physics_core import PhysicsCore
from physics_core.core.slip import DISTRUST_HOLD_GAP_MPS, hold_distrust
from physics_core.models.robot import RobotModel
from physics_core.simulation.validator import PhysicsValidator

LIGHT = RobotModel(32.0, 0.6, 0.6, 0.0508, 0.16, 1.1)
LIGHT_MODULES = ((0.30, 0.30), (0.30, -0.30), (-0.30, 0.30), (-0.30, -0.30))
SQUARE_035 = ((0.35, 0.35), (0.35, -0.35), (-0.35, 0.35), (-0.35, -0.35))
#: The reference's mean over seeds 0-199 on its own robot (spec-validation-and-tests.md 2.11).
REFERENCE_MEAN = 0.4578


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_light_robot_passes_scenario_1_and_matches_the_reference_mean(seed):
    result = PhysicsValidator(LIGHT, LIGHT_MODULES, seed=seed).fused_velocity_beats_encoders()
    assert result.passed, result.detail
    assert result.metrics["improvement"] > REFERENCE_MEAN, result.detail


def test_the_light_robot_passes_every_judged_scenario():
    report = PhysicsValidator(LIGHT, LIGHT_MODULES, seed=11).run_all()
    assert report.all_passed, report.describe()


@pytest.mark.parametrize("mu", [1.2, 1.3])
def test_grippier_treads_still_beat_the_bar(mu):
    robot = RobotModel(55.0, 0.7, 0.7, 0.0508, 0.22, mu)
    result = PhysicsValidator(robot, SQUARE_035, seed=5).fused_velocity_beats_encoders()
    assert result.passed, result.detail


def test_the_slip_evidence_scale_is_unchanged_up_to_mu_1():
    # mu <= 1 keeps the reference's distrust exactly: evidence / 0.5.
    for mu in (0.7, 0.9, 1.0):
        core = PhysicsCore(RobotModel(55.0, friction_coefficient=mu), SQUARE_035)
        assert core._evidence_to_distrust == 2.0
    core = PhysicsCore(RobotModel(55.0, friction_coefficient=1.3), SQUARE_035)
    assert core._evidence_to_distrust == pytest.approx(2.6)


def test_hold_distrust_never_raises_a_distrust_that_was_not_up():
    assert hold_distrust(0.2, 0.0, 5.0) == 0.2
    assert hold_distrust(0.7, 0.4, 5.0) == 0.7


def test_hold_distrust_falls_as_the_wheels_rejoin_the_imu():
    assert hold_distrust(0.1, 1.0, 2.0) == 1.0  # wheels 2 m/s away: still fully distrusted
    assert hold_distrust(0.1, 1.0, 0.25) == pytest.approx(0.25 / DISTRUST_HOLD_GAP_MPS)
    assert hold_distrust(0.1, 1.0, 0.0) == 0.1  # back together: the evidence decides again


def test_hold_distrust_keeps_a_bad_disagreement_finite():
    assert hold_distrust(0.1, 0.8, math.nan) == 0.8
    assert hold_distrust(0.1, 0.8, math.inf) == 0.8
