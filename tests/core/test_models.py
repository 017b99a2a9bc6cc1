"""PhysicsModelTest, ported: RobotModel and DrivetrainModel (spec-models-and-services 1.1-1.2)."""

from __future__ import annotations

import pytest

from physics_core.core.types import Vector2
from physics_core.errors import ConfigurationError
from physics_core.models.robot import POUND_KG, DrivetrainModel, RobotModel, estimate_moment_of_inertia

G = 9.80665


def robot(**kw) -> RobotModel:
    base = dict(mass_kg=60.0, track_width_m=0.7, wheelbase_m=0.7, com_height_m=0.2, friction_coefficient=1.0)
    base.update(kw)
    return RobotModel(**base)


def test_traction_limit_is_mu_times_gravity_and_does_not_depend_on_mass():
    light = DrivetrainModel(robot(mass_kg=30.0))
    heavy = DrivetrainModel(robot(mass_kg=70.0))
    assert light.max_traction_acceleration_mps2() == pytest.approx(G)
    assert heavy.max_traction_acceleration_mps2() == pytest.approx(G)
    assert light.max_traction_force_n() == pytest.approx(30 * G)
    assert heavy.max_traction_force_n() == pytest.approx(70 * G)


def test_a_low_robot_is_traction_limited_and_a_tall_one_is_tipping_limited():
    low = DrivetrainModel(robot())
    assert not low.is_tipping_limited()
    tall = DrivetrainModel(robot(com_height_m=0.9))
    assert tall.is_tipping_limited()
    assert tall.max_tipping_acceleration_mps2() == pytest.approx(G * 0.35 / 0.9)
    assert tall.max_safe_acceleration_mps2() == pytest.approx(G * 0.35 / 0.9)
    assert low.max_safe_acceleration_mps2() == pytest.approx(G)


def test_stopping_distance_and_max_speed_are_inverses():
    d = DrivetrainModel(robot())
    distance = d.stopping_distance_m(4.0)
    assert distance == pytest.approx(16 / (2 * G))
    assert distance == pytest.approx(0.8157, abs=1e-4)
    assert d.max_speed_for_stopping_distance(distance) == pytest.approx(4.0)
    assert d.stopping_distance_m(0.0) == 0.0
    assert d.max_speed_for_stopping_distance(0.0) == 0.0


def test_braking_gently_takes_proportionally_more_room():
    d = DrivetrainModel(robot())
    assert d.stopping_distance_m(4.0, 0.5) == pytest.approx(2 * d.stopping_distance_m(4.0))
    assert d.stopping_distance_m(4.0, 0.0) == float("inf")


def test_traction_usage_reads_one_at_the_limit_and_above_one_beyond_it():
    d = DrivetrainModel(robot())
    assert d.traction_usage(Vector2(0.0, 0.0)) == 0.0
    assert d.traction_usage(Vector2(G, 0.0)) == pytest.approx(1.0)
    assert d.traction_usage(Vector2(1.5 * G, 0.0)) > 1.0
    assert d.traction_usage(None) == 0.0


def test_acceleration_from_force_is_clipped_at_what_the_carpet_can_transmit():
    d = DrivetrainModel(robot())
    assert d.acceleration_from_force_mps2(120.0) == pytest.approx(2.0)
    assert d.acceleration_from_force_mps2(1e5) == pytest.approx(G)
    assert d.acceleration_from_force_mps2(-1e5) == pytest.approx(-G)


def test_moment_of_inertia_is_estimated_from_the_footprint_unless_measured():
    assert robot().moment_of_inertia_kg_m2 == pytest.approx(estimate_moment_of_inertia(60, 0.7, 0.7))
    assert robot().moment_of_inertia_kg_m2 == pytest.approx(60 * (0.49 + 0.49) / 12)
    assert robot(moment_of_inertia_kg_m2=4.5).moment_of_inertia_kg_m2 == 4.5


def test_angular_limit_scales_inversely_with_inertia():
    a = DrivetrainModel(robot(moment_of_inertia_kg_m2=4.0)).max_angular_acceleration_rad_per_s2()
    b = DrivetrainModel(robot(moment_of_inertia_kg_m2=8.0)).max_angular_acceleration_rad_per_s2()
    assert a / b == pytest.approx(2.0)


def test_wheel_force_from_torque():
    d = DrivetrainModel(robot(wheel_radius_m=0.05))
    assert d.wheel_force_from_torque_n(10.0, 4) == pytest.approx(800.0)
    assert d.wheel_force_from_torque_n(10.0, 0) == 0.0


def test_tipping_lever_arm_uses_the_shorter_footprint_dimension():
    assert robot(track_width_m=0.9, wheelbase_m=0.5).tipping_half_width_m == pytest.approx(0.25)


def test_mass_in_pounds_converts_to_kilograms():
    assert 120 * POUND_KG == pytest.approx(54.43, abs=0.01)


def test_describe_strings():
    r = RobotModel(mass_kg=54.4, track_width_m=0.74, wheelbase_m=0.74)
    assert r.describe() == "RobotModel[54.4 kg, 0.74x0.74 m, wheel r=0.051 m, CoM h=0.20 m, mu=0.90, I=4.96 kg*m^2]"
    assert DrivetrainModel(r).describe() == (
        "DrivetrainModel[traction 8.8 m/s^2, tipping 18.1 m/s^2, limited by traction]"
    )
    assert RobotModel(mass_kg=60).describe() == (
        "RobotModel[60.0 kg, 0.60x0.60 m, wheel r=0.051 m, CoM h=0.20 m, mu=0.90, I=3.60 kg*m^2]"
    )


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"mass_kg": float("nan")}, "massKg is required"),
        ({"mass_kg": 0.0}, "massKg must be a positive, finite number"),
        ({"mass_kg": -5.0}, "massKg must be a positive, finite number (got -5.0)"),
        ({"track_width_m": 0.0}, "trackWidth must be a positive"),
        ({"com_height_m": 0.0}, "centerOfMassHeight must be a positive"),
    ],
)
def test_missing_or_nonsensical_model_values_are_rejected(kwargs, message):
    with pytest.raises(ConfigurationError) as err:
        robot(**kwargs)
    assert message in str(err.value)


def test_a_drivetrain_model_needs_a_robot():
    with pytest.raises(ValueError):
        DrivetrainModel(None)  # type: ignore[arg-type]
