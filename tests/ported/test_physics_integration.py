"""PhysicsIntegrationTest entries that had no faithful port: the range, bearing and contact
observation residuals, their argument checks, and the constraints against a real core with fixes.

Robot as the reference file: 60 kg, 0.8 x 0.8 m, CoM 0.25 m, mu 1, modules at (+-0.4, +-0.4)."""

from __future__ import annotations

import math

import pytest

from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import (
    ORIGIN,
    BearingObservation,
    ChassisSpeeds,
    ContactObservation,
    ModuleState,
    PhysicsSample,
    Pose2,
    PoseObservation,
    RangeObservation,
    Vector2,
)
from physics_core.models.robot import RobotModel
from physics_core.models.stability import StabilityModel
from physics_core.planning.constraints import PhysicsConstraints

ROBOT = RobotModel(60.0, 0.8, 0.8, com_height_m=0.25, friction_coefficient=1.0)
SQUARE_040 = ((0.4, 0.4), (0.4, -0.4), (-0.4, 0.4), (-0.4, -0.4))


def _sample(t: float, vx: float, module_speed_mps: float | None = None) -> PhysicsSample:
    """A sample at the origin; every module reads ``module_speed_mps`` (default: the chassis vx)."""
    speed = vx if module_speed_mps is None else module_speed_mps
    return PhysicsSample(t, ORIGIN, ChassisSpeeds(vx, 0.0, 0.0),
                         tuple(ModuleState(speed, 0.0) for _ in range(4)), Vector2(0.0, 0.0), 0.0)


def test_a_range_observation_reports_how_far_the_estimate_is_out():
    obs = RangeObservation(0.0, Vector2(5.0, 0.0), 3.0, 0.1)
    assert obs.residual_m(Pose2(2.0, 0.0, 0.0)) == pytest.approx(0.0, abs=1e-12)
    assert obs.residual_m(Pose2(1.0, 0.0, 0.0)) == pytest.approx(-1.0, abs=1e-12)


def test_a_bearing_observation_wraps_its_residual_across_the_discontinuity():
    implied = math.radians(-179.0)
    target = Vector2(5.0 * math.cos(implied), 5.0 * math.sin(implied))
    obs = BearingObservation(0.0, target, math.radians(179.0), 0.05)
    residual = obs.residual_rad(ORIGIN)
    assert abs(residual) < math.radians(10.0)
    assert abs(residual) == pytest.approx(math.radians(2.0), abs=1e-9)


def test_a_bearing_residual_is_zero_when_the_estimate_agrees():
    obs = BearingObservation(0.0, Vector2(4.0, 3.0), math.atan2(3.0, 4.0), 0.05)
    assert obs.residual_rad(ORIGIN) == pytest.approx(0.0, abs=1e-12)
    assert obs.residual_rad(Pose2(4.0, 3.0, 0.0)) == 0.0  # standing on the landmark: no bearing


def test_a_contact_observation_constrains_one_axis_only():
    wall = ContactObservation(0.0, 0.0, 0.0, 0.45, 0.02)  # wall at x 0 facing +X, half-length 0.45
    assert wall.implied_coordinate_m == pytest.approx(0.45, abs=1e-12)
    assert wall.residual_m(Pose2(0.45, 0.0, 0.0)) == pytest.approx(0.0, abs=1e-12)
    assert wall.residual_m(Pose2(0.55, 0.0, 0.0)) == pytest.approx(0.10, abs=1e-12)
    assert wall.residual_m(Pose2(0.45, 3.7, 0.0)) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    "build",
    [
        lambda: RangeObservation(0.0, Vector2(5.0, 0.0), 3.0, 0.0),
        lambda: RangeObservation(0.0, Vector2(5.0, 0.0), -1.0, 0.1),
        lambda: BearingObservation(0.0, Vector2(4.0, 3.0), 0.6, 0.0),
        lambda: ContactObservation(0.0, 0.0, 0.0, 0.45, -0.1),
    ],
    ids=["range sigma 0", "range -1", "bearing sigma 0", "contact sigma -0.1"],
)
def test_every_observation_rejects_an_impossible_uncertainty(build):
    with pytest.raises(ValueError):
        build()


def test_a_confident_planted_robot_is_not_limited_at_all():
    core = PhysicsCore(ROBOT, SQUARE_040)
    core.observe(PoseObservation(0.0, ORIGIN))
    core.update(_sample(0.0, 2.0))
    limits = PhysicsConstraints(core, StabilityModel.of_chassis_only(ROBOT), max_speed_mps=4.0)
    assert limits.speed_scale() == 1.0
    assert limits.max_speed_mps() == 4.0
    assert "no limit binding" in limits.explain()
    assert not limits.is_caution_advised()


def test_slipping_wheels_reduce_the_speed_scale():
    clean = PhysicsCore(ROBOT, SQUARE_040)
    slipping = PhysicsCore(ROBOT, SQUARE_040)
    for i in range(6):
        t = 0.02 * i
        for core in (clean, slipping):
            core.observe(PoseObservation(t, ORIGIN))
        clean.update(_sample(t, 2.0))
        slipping.update(_sample(t, 2.0, module_speed_mps=2.0 + 2.0))  # every module +2
    clean_scale = PhysicsConstraints(clean, max_speed_mps=4.0).speed_scale()
    limits = PhysicsConstraints(slipping, max_speed_mps=4.0)
    assert limits.speed_scale() < clean_scale
    assert "wheel slip" in limits.explain()
