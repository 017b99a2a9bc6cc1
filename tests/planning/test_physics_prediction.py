"""PhysicsPredictionTest (reference catalogue 5.12), ported with the reference's numbers."""

from __future__ import annotations

import math

import pytest

from physics_core.core.types import (
    ChassisSpeeds,
    LocalizationQuality,
    PhysicalRobotState,
    Pose2,
    Vector2,
)
from physics_core.errors import ConfigurationError
from physics_core.models.mass_tree import ArticulatedRobotModel, MechanismModel
from physics_core.models.robot import DrivetrainModel, RobotModel
from physics_core.models.stability import StabilityModel
from physics_core.planning.capability import CapabilityEvaluator, Risk, time_to_travel_s
from physics_core.planning.power import PowerDemand, PowerPredictor

G = 9.80665


def predictor(volts=12.0, amps=30.0, r=0.02, floor=7.5) -> PowerPredictor:
    return PowerPredictor(lambda: amps, lambda: volts, r, floor)


def test_open_circuit_voltage_is_inferred_from_the_present_load():
    assert predictor().open_circuit_v() == pytest.approx(12.6)
    assert predictor().describe() == "PowerPredictor[12.0 V at 30 A, open-circuit 12.60 V, 225 A headroom to 7.5 V]"


def test_adding_load_sags_the_bus_by_current_times_resistance():
    p = predictor()
    assert p.predicted_voltage_v(0.0) == pytest.approx(12.0)
    assert p.predicted_voltage_v(50.0) == pytest.approx(11.0)
    assert p.can_sustain(50.0)


def test_headroom_is_what_is_left_before_the_floor():
    p = predictor()
    assert p.headroom_a() == pytest.approx(225.0)
    assert p.can_sustain(224.0) and not p.can_sustain(226.0)
    assert p.predicted_voltage_v(p.headroom_a()) == pytest.approx(7.5)


def test_headroom_goes_negative_rather_than_clamping_when_already_overdrawn():
    assert predictor(7.0, 200.0).headroom_a() < 0.0


def test_demands_that_fit_together_stay_in_one_wave():
    plan = predictor().plan(PowerDemand("Elevator", 60.0), PowerDemand("Shooter", 45.0))
    assert plan.wave_count() == 1 and plan.fits_in_one_wave()
    assert "Elevator + Shooter" in plan.describe()


def test_demands_that_do_not_fit_are_sequenced_in_the_order_given():
    tight = predictor(11.0, 60.0, 0.04, 9.0)
    assert tight.headroom_a() == pytest.approx(50.0)
    plan = tight.plan(PowerDemand("Elevator", 30.0), PowerDemand("Shooter", 30.0), PowerDemand("Intake", 15.0))
    assert plan.wave_count() == 2 and plan.waves[0][0].name == "Elevator"
    assert plan.describe() == "Elevator then Shooter + Intake"


def test_a_demand_bigger_than_the_whole_budget_is_flagged_rather_than_sequenced_away():
    plan = predictor(11.0, 60.0, 0.04, 9.0).plan(PowerDemand("Everything", 500.0))
    assert plan.oversized == ("Everything",) and not plan.fits_in_one_wave()
    assert plan.describe() == "Everything  (Everything exceeds the 50 A headroom alone)"
    assert predictor().plan().describe() == "nothing to sequence"


def test_the_guides_example_packs_in_order():
    plan = predictor(11.0, 60.0, 0.04, 9.0).plan(
        PowerDemand("Elevator", 30.0), PowerDemand("Shooter", 15.0), PowerDemand("Intake", 25.0)
    )
    assert plan.describe() == "Elevator + Shooter then Intake"


def test_a_triangular_profile_matches_the_hand_calculation():
    assert time_to_travel_s(2.0, 0.0, 10.0, 4.0) == pytest.approx(math.sqrt(2.0), abs=1e-4)


def test_a_trapezoidal_profile_matches_the_hand_calculation():
    assert time_to_travel_s(20.0, 0.0, 4.0, 4.0) == pytest.approx(6.0)


def test_starting_with_speed_already_on_board_arrives_sooner():
    assert time_to_travel_s(10.0, 0.0, 5.0, 3.0) == pytest.approx(3.6667, abs=1e-4)
    assert time_to_travel_s(10.0, 2.0, 5.0, 3.0) == pytest.approx(3.1333, abs=1e-4)
    assert time_to_travel_s(10.0, 6.0, 4.0, 2.0) == pytest.approx(3.1667, abs=1e-4)  # coasts at 6


def test_a_robot_too_fast_to_stop_in_the_distance_has_no_profile():
    assert time_to_travel_s(3.0, 5.0, 10.0, 2.0) is None
    assert time_to_travel_s(7.0, 5.0, 10.0, 2.0) == pytest.approx(2.6478, abs=1e-4)


def test_degenerate_profile_inputs_are_handled():
    assert time_to_travel_s(0.0, 1.0, 4.0, 2.0) == 0.0
    assert time_to_travel_s(3.0, 0.0, 4.0, 0.0) is None
    assert time_to_travel_s(3.0, 0.0, 0.0, 2.0) is None


CHASSIS = RobotModel(60.0, 0.8, 0.8, com_height_m=0.25, friction_coefficient=1.0)


def state(x=0.0, vx=0.0, confidence=0.95, sigma_t=0.03, sigma_v=0.06) -> PhysicalRobotState:
    return PhysicalRobotState(
        0.0,
        Pose2(x, 0.0, 0.0),
        ChassisSpeeds(vx, 0.0, 0.0),
        Vector2(0.0, 0.0),
        0.0,
        LocalizationQuality(confidence, sigma_t, 0.01, sigma_v, 0.0, "test"),
    )


def evaluator(stability=None, power=None, robot=CHASSIS) -> CapabilityEvaluator:
    return CapabilityEvaluator(
        DrivetrainModel(robot),
        stability if stability is not None else StabilityModel.of_chassis_only(robot),
        power if power is not None else predictor(),
        max_speed_mps=4.0,
        usable_traction_fraction=0.8,
    )


def test_a_comfortable_move_is_reliable_and_reports_every_figure():
    result = evaluator().evaluate_drive_to(state(), (3.0, 0.0), 40.0)
    assert result.feasible and result.is_reliable() and result.risk is Risk.LOW
    assert result.seconds == pytest.approx(1.2599, abs=1e-4)
    assert result.required_acceleration_mps2 == pytest.approx(0.8 * G)
    assert result.tip_margin_m == pytest.approx(0.2, abs=1e-9)
    assert result.position_error_m == pytest.approx(0.03 + 0.06 * 1.2599, abs=1e-4)
    assert result.describe() == (
        "Feasible: yes\nPredicted completion: 1.26 s\nPredicted minimum voltage: 11.2 V\n"
        "Predicted position error: 10.6 cm\nTip margin: 20.0 cm\nRisk: low"
    )


def test_a_target_too_close_to_stop_in_is_infeasible_and_says_why():
    result = evaluator().evaluate_drive_to(state(vx=4.0), (0.5, 0.0), 40.0)
    assert not result.feasible and result.risk is Risk.INFEASIBLE
    assert result.limiting_factor == "cannot stop in 0.50 m from 4.0 m/s at 7.8 m/s^2"
    assert "cannot stop" in result.describe() and math.isinf(result.position_error_m)


def test_a_tall_robot_gets_a_tighter_acceleration_limit_and_takes_longer():
    height = [0.0]
    chassis = RobotModel(45.0, 0.8, 0.8, com_height_m=0.25, friction_coefficient=1.0)
    tree = ArticulatedRobotModel(chassis, [MechanismModel.linear("Elevator", 15.0, lambda: height[0], mount_m=(0.0, 0.0, 0.2))])
    ev = evaluator(stability=StabilityModel(tree), robot=chassis)
    stowed = ev.evaluate_drive_to(state(), (3.0, 0.0), 40.0)
    height[0] = 1.5
    tree.update()
    raised = ev.evaluate_drive_to(state(), (3.0, 0.0), 40.0)
    assert raised.seconds > stowed.seconds
    assert raised.required_acceleration_mps2 < stowed.required_acceleration_mps2


def test_an_action_that_would_brown_out_is_refused():
    result = evaluator(power=predictor(8.0, 100.0)).evaluate_action(state(), 1.0, 300.0)
    assert not result.feasible and result.risk is Risk.INFEASIBLE
    assert result.limiting_factor == "would brown out: 2.0 V predicted, floor is 7.5 V"
    assert "brown out" in result.describe()


def test_a_long_move_with_an_uncertain_estimate_is_only_moderately_risky():
    result = evaluator().evaluate_drive_to(state(confidence=0.5, sigma_t=0.10, sigma_v=0.5), (5.0, 0.0), 40.0)
    assert result.feasible and result.risk is Risk.MODERATE
    assert result.limiting_factor == "position uncertain to 98 cm on arrival"
    assert result.is_acceptable() and not result.is_reliable()


def test_an_already_reached_target_costs_nothing():
    result = evaluator().evaluate_drive_to(state(x=2.0), (2.0, 0.0), 40.0)
    assert result.seconds == 0.0 and result.feasible and result.limiting_factor == "already there"


def test_without_optional_models_the_missing_figures_are_absent_rather_than_invented():
    bare = CapabilityEvaluator(DrivetrainModel(CHASSIS))
    result = bare.evaluate_drive_to(state(), (3.0, 0.0), 40.0)
    assert result.minimum_voltage_v is None and math.isnan(result.tip_margin_m)
    text = result.describe()
    assert "Tip margin" not in text and "voltage" not in text and "Predicted completion" in text


def test_a_small_tip_margin_is_at_least_moderate_risk():
    tall = RobotModel(60.0, 0.8, 0.8, com_height_m=0.9, friction_coefficient=1.0)
    result = evaluator(robot=tall).evaluate_drive_to(state(), (3.0, 0.0), 10.0)
    # 0.8 of the tipping limit leaves 20% of the 0.4 m half-width: 80 mm.
    assert result.tip_margin_m == pytest.approx(0.08, abs=1e-9)
    assert result.risk is Risk.MODERATE and result.limiting_factor == "tip margin 80 mm"


def test_bad_configuration_is_rejected():
    with pytest.raises(ConfigurationError):
        CapabilityEvaluator(None)  # type: ignore[arg-type]
    with pytest.raises(ConfigurationError):
        CapabilityEvaluator(DrivetrainModel(CHASSIS), max_speed_mps=0.0)
    with pytest.raises(ConfigurationError):
        CapabilityEvaluator(DrivetrainModel(CHASSIS), usable_traction_fraction=1.5)
    with pytest.raises(ConfigurationError):
        PowerPredictor(None, lambda: 12.0)  # type: ignore[arg-type]
    with pytest.raises(ConfigurationError):
        PowerPredictor(lambda: 1.0, lambda: 12.0, internal_resistance_ohm=0.0)
    with pytest.raises(ValueError):
        PowerDemand("negative", -1.0)
