"""ModelUncertaintyTest ported: low robot 60 kg, 0.8 m, CoM 0.20, mu 1; tall robot CoM 0.90."""

from __future__ import annotations

import math

import pytest

from physics_core.core.types import GRAVITY_MPS2 as G
from physics_core.errors import ConfigurationError
from physics_core.models.robot import DrivetrainModel, RobotModel
from physics_core.models.uncertainty import ModelUncertainty


def robot(com_height_m: float = 0.20, **kwargs) -> RobotModel:
    return RobotModel(60.0, 0.8, 0.8, com_height_m=com_height_m, friction_coefficient=1.0, **kwargs)


LOW = robot()
TALL = robot(0.90)


def test_mass_uncertainty_does_not_affect_the_traction_limit_at_all():
    light = ModelUncertainty(LOW, mass_kg=0.1).traction_limit_sigma_mps2()
    heavy = ModelUncertainty(LOW, mass_kg=20.0).traction_limit_sigma_mps2()
    assert light == pytest.approx(heavy, abs=1e-12)


def test_friction_uncertainty_maps_one_for_one_onto_the_traction_limit():
    sigma = ModelUncertainty(LOW, friction_coefficient=0.15).traction_limit_sigma_mps2()
    assert sigma == pytest.approx(0.15 * G, abs=1e-12)
    assert sigma / DrivetrainModel(LOW).max_traction_acceleration_mps2() == pytest.approx(0.15, abs=1e-12)


def test_mass_uncertainty_does_affect_the_traction_force():
    loose = ModelUncertainty(LOW, friction_coefficient=0.0, mass_kg=20.0).traction_force_sigma_n()
    tight = ModelUncertainty(LOW, friction_coefficient=0.0, mass_kg=0.1).traction_force_sigma_n()
    assert loose > 10.0 * tight


def test_center_of_mass_height_dominates_the_tipping_limit():
    uncertainty = ModelUncertainty(TALL, com_height_m=0.09, footprint_m=0.004)
    relative = uncertainty.tipping_limit_sigma_mps2() / DrivetrainModel(TALL).max_tipping_acceleration_mps2()
    assert relative == pytest.approx(0.1005, abs=1e-3)
    source = uncertainty.dominant_source()
    assert source.measurement == "centre-of-mass height"
    assert source.variance_share > 0.95


def test_a_traction_limited_robot_is_limited_by_friction_instead():
    uncertainty = ModelUncertainty(LOW)
    assert uncertainty.dominant_source().measurement == "coefficient of friction"
    assert uncertainty.dominant_source().variance_share == 1.0
    assert uncertainty.safe_acceleration_sigma_mps2() == uncertainty.traction_limit_sigma_mps2()


def test_a_tipping_limited_robot_takes_its_uncertainty_from_the_tipping_limit():
    uncertainty = ModelUncertainty(TALL)
    assert uncertainty.safe_acceleration_sigma_mps2() == uncertainty.tipping_limit_sigma_mps2()


def test_a_wide_error_on_the_footprint_can_dominate():
    source = ModelUncertainty(TALL, com_height_m=0.001, footprint_m=0.05).dominant_source()
    assert source.measurement == "footprint"
    assert 0.5 < source.variance_share <= 1.0


def test_stopping_distance_inherits_the_relative_error_of_the_acceleration_limit():
    uncertainty = ModelUncertainty(LOW, friction_coefficient=0.1)
    drivetrain = DrivetrainModel(LOW)
    relative_distance = uncertainty.stopping_distance_sigma_m(4.0) / drivetrain.stopping_distance_m(4.0)
    relative_limit = uncertainty.safe_acceleration_sigma_mps2() / drivetrain.max_safe_acceleration_mps2()
    assert relative_distance == pytest.approx(relative_limit, abs=1e-12)


def test_perfect_measurements_give_perfect_limits():
    exact = ModelUncertainty(TALL, mass_kg=0.0, com_height_m=0.0, friction_coefficient=0.0, footprint_m=0.0)
    assert exact.traction_limit_sigma_mps2() == 0.0
    assert exact.tipping_limit_sigma_mps2() == 0.0
    assert exact.safe_acceleration_sigma_mps2() == 0.0
    assert exact.traction_force_sigma_n() == 0.0
    assert exact.stopping_distance_sigma_m(4.0) == 0.0
    assert exact.dominant_source().measurement == "nothing"


def test_the_report_names_every_limit_and_what_is_driving_it():
    report = ModelUncertainty(TALL).describe()
    assert "traction limit" in report
    assert "tipping limit" in report
    assert "limited by: centre-of-mass height" in report
    assert report.endswith(
        "  limited by: centre-of-mass height (98% of the variance) - "
        "the tipping limit is inversely proportional to it"
    )
    assert "  tipping limit                    4.36 m/s^2  +/-   0.20  ( 4.5%)" in report


def test_the_measurement_guides_worked_robot_report_is_exact():
    worked = RobotModel(55.0, 0.70, 0.70, com_height_m=0.24, friction_coefficient=0.95)
    report = ModelUncertainty(
        worked, mass_kg=1.0, com_height_m=0.02, friction_coefficient=0.05, footprint_m=0.005
    ).describe()
    assert report == "\n".join(
        [
            "RobotModel[55.0 kg, 0.70x0.70 m, wheel r=0.051 m, CoM h=0.24 m, mu=0.95, I=4.49 kg*m^2]",
            "  traction limit                   9.32 m/s^2  +/-   0.49  ( 5.3%)",
            "  tipping limit                   14.30 m/s^2  +/-   1.20  ( 8.4%)",
            "  binding limit                    9.32 m/s^2  +/-   0.49  ( 5.3%)",
            "  traction force                 512.40 N      +/-  28.53  ( 5.6%)",
            "  stopping distance from 4 m/s     0.86 m      +/-   0.05  ( 5.3%)",
            "  limited by: coefficient of friction (100% of the variance) - "
            "the traction limit is mu*g and depends on nothing else",
        ]
    )


def test_angular_acceleration_limit_uses_the_moment_of_inertia():
    model = robot(moment_of_inertia_kg_m2=5.0)
    expected = 1.0 * 60.0 * G * math.hypot(0.4, 0.4) / 5.0
    assert DrivetrainModel(model).max_angular_acceleration_rad_per_s2() == pytest.approx(expected, abs=1e-12)


def test_a_robot_with_more_inertia_spins_up_more_slowly():
    light = DrivetrainModel(robot(moment_of_inertia_kg_m2=4.0)).max_angular_acceleration_rad_per_s2()
    heavy = DrivetrainModel(robot(moment_of_inertia_kg_m2=8.0)).max_angular_acceleration_rad_per_s2()
    assert light / heavy == pytest.approx(2.0, abs=1e-12)


def test_wheel_force_from_torque_uses_the_wheel_radius():
    drivetrain = DrivetrainModel(robot(wheel_radius_m=0.05))
    assert drivetrain.wheel_force_from_torque_n(10.0, 4) == pytest.approx(800.0, abs=1e-9)
    assert drivetrain.wheel_force_from_torque_n(10.0, 0) == 0.0


def test_torque_beyond_grip_still_only_delivers_the_traction_limit():
    drivetrain = DrivetrainModel(robot(wheel_radius_m=0.05))
    force = drivetrain.wheel_force_from_torque_n(500.0, 4)
    assert drivetrain.acceleration_from_force_mps2(force) == drivetrain.max_traction_acceleration_mps2()


def test_negative_uncertainties_are_rejected():
    with pytest.raises(ConfigurationError, match="ModelUncertainty.mass_kg: a 1-sigma error must be >= 0"):
        ModelUncertainty(LOW, mass_kg=-1.0)
    with pytest.raises(ValueError, match="ModelUncertainty.model"):
        ModelUncertainty(None)
