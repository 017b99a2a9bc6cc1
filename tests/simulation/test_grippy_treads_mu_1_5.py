"""Scenario 1 on a mu 1.5 tread, as docs/advanced-profile.md, docs/validation.md and
docs/compatibility.md state it: ADVANCED passes, BALANCED stays far under the 30 % bar (about 5 %).
The BALANCED check fails when that shortfall is fixed, so the three docs get updated with it."""

from __future__ import annotations

import pytest

from physics_core.models.robot import RobotModel
from physics_core.simulation.validator import PhysicsValidator

GRIPPY = RobotModel(55.0, 0.7, 0.7, 0.0508, 0.22, 1.5)
SQUARE_035 = ((0.35, 0.35), (0.35, -0.35), (-0.35, 0.35), (-0.35, -0.35))


def _scenario_1(profile: str, seed: int):
    return PhysicsValidator(GRIPPY, SQUARE_035, seed=seed, profile=profile).fused_velocity_beats_encoders()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_advanced_passes_scenario_1_on_a_mu_1_5_tread(seed):
    result = _scenario_1("ADVANCED", seed)
    assert result.passed and result.metrics["improvement"] > 0.85, result.detail


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_balanced_is_still_about_5_percent_on_a_mu_1_5_tread(seed):
    result = _scenario_1("BALANCED", seed)
    assert not result.passed and 0.0 < result.metrics["improvement"] < 0.10, result.detail
