"""ProjectileModelTest ported: no drag unless stated."""

from __future__ import annotations

import math

import pytest

from physics_core.core.types import GRAVITY_MPS2 as G
from physics_core.models.projectile import NoClosedFormError, ProjectileModel

rad = math.radians
NO_DRAG = ProjectileModel.no_drag()


def test_time_of_flight_is_distance_over_horizontal_speed():
    assert NO_DRAG.time_of_flight_s(10.0, 20.0, rad(45)) == pytest.approx(
        10.0 / (20.0 * math.cos(rad(45))), abs=1e-12
    )
    assert NO_DRAG.time_of_flight_s(10.0, 20.0, rad(45)) == pytest.approx(0.70711, abs=1e-5)


def test_a_flatter_shot_arrives_sooner():
    assert NO_DRAG.time_of_flight_s(8.0, 18.0, rad(25)) < NO_DRAG.time_of_flight_s(8.0, 18.0, rad(65))


def test_height_follows_the_parabola():
    v, theta, t = 15.0, rad(40), 0.6
    assert NO_DRAG.height_at_time_m(t, v, theta) == pytest.approx(
        v * math.sin(theta) * t - 0.5 * G * t * t, abs=1e-12
    )
    assert NO_DRAG.height_at_time_m(0.0, v, theta) == 0.0
    assert NO_DRAG.height_at_time_m(-1.0, v, theta) == 0.0


def test_a_solved_launch_angle_actually_lands_on_the_target():
    angles = NO_DRAG.launch_angles_for(7.5, 2.1, 16.0)
    assert angles is not None
    for angle in angles:
        assert NO_DRAG.height_at_distance_m(7.5, 16.0, angle) == pytest.approx(2.1, abs=1e-9)
    assert angles.lobbed_rad > angles.flat_rad
    assert not angles.at_max_range
    assert math.degrees(angles.flat_rad) == pytest.approx(24.378, abs=1e-3)
    assert math.degrees(angles.lobbed_rad) == pytest.approx(81.265, abs=1e-3)
    assert NO_DRAG.time_of_flight_s(7.5, 16.0, angles.flat_rad) == pytest.approx(0.5146, abs=1e-4)
    assert NO_DRAG.time_of_flight_s(7.5, 16.0, angles.lobbed_rad) == pytest.approx(3.0865, abs=1e-4)


def test_the_round_trip_holds_for_a_flat_target_too():
    angles = NO_DRAG.launch_angles_for(6.0, 0.0, 12.0)
    for angle in angles:
        assert NO_DRAG.height_at_distance_m(6.0, 12.0, angle) == pytest.approx(0.0, abs=1e-9)
    assert math.degrees(angles.flat_rad) == pytest.approx(12.059, abs=1e-3)
    assert math.degrees(angles.lobbed_rad) == pytest.approx(77.941, abs=1e-3)


def test_max_range_on_flat_ground_is_the_textbook_value_and_the_two_solutions_meet_there():
    reach = NO_DRAG.max_range_m(0.0, 14.0)
    assert reach == pytest.approx(14.0**2 / G, abs=1e-12)
    assert reach == pytest.approx(19.9864, abs=1e-4)
    angles = NO_DRAG.launch_angles_for(reach, 0.0, 14.0)
    assert angles.at_max_range
    assert angles.flat_rad == pytest.approx(rad(45), abs=1e-6)


def test_a_target_beyond_range_has_no_solution():
    reach = NO_DRAG.max_range_m(0.0, 14.0)
    assert NO_DRAG.launch_angles_for(1.05 * reach, 0.0, 14.0) is None
    assert NO_DRAG.launch_angles_for(0.95 * reach, 0.0, 14.0) is not None


def test_raising_the_target_shortens_the_reachable_range():
    raised = NO_DRAG.max_range_m(2.5, 15.0)
    assert raised < NO_DRAG.max_range_m(0.0, 15.0)
    assert raised == pytest.approx(20.290, abs=1e-3)
    assert NO_DRAG.max_range_m(50.0, 15.0) is None


def test_apex_height_matches_the_closed_form():
    vy = 12.0 * math.sin(rad(55))
    assert NO_DRAG.apex_height_m(12.0, rad(55)) == pytest.approx(vy * vy / (2 * G), abs=1e-12)
    assert NO_DRAG.apex_height_m(12.0, rad(55)) == pytest.approx(4.9265, abs=1e-4)
    assert NO_DRAG.apex_height_m(12.0, rad(-10)) == 0.0
    assert ProjectileModel.with_linear_drag(0.3).apex_height_m(12.0, rad(55)) == pytest.approx(4.1187, abs=1e-4)


def test_drag_makes_the_same_shot_slower_and_shorter_reaching():
    drag = ProjectileModel.with_linear_drag(0.3)
    with_drag = drag.time_of_flight_s(8.0, 18.0, rad(40))
    assert with_drag > NO_DRAG.time_of_flight_s(8.0, 18.0, rad(40))
    assert with_drag == pytest.approx(0.6374, abs=1e-4)
    assert NO_DRAG.time_of_flight_s(8.0, 18.0, rad(40)) == pytest.approx(0.5802, abs=1e-4)
    reach = 18.0 * math.cos(rad(40)) / 0.3
    assert reach == pytest.approx(45.963, abs=1e-3)
    assert drag.time_of_flight_s(1.01 * reach, 18.0, rad(40)) is None
    assert drag.time_of_flight_s(0.5 * reach, 18.0, rad(40)) is not None
    assert drag.height_at_distance_m(1.01 * reach, 18.0, rad(40)) is None


def test_a_small_but_real_drag_stays_close_to_the_parabola():
    drag = ProjectileModel.with_linear_drag(0.01)
    assert drag.has_drag()
    assert drag.time_of_flight_s(8.0, 18.0, rad(40)) == pytest.approx(
        NO_DRAG.time_of_flight_s(8.0, 18.0, rad(40)), abs=0.01
    )
    assert drag.height_at_time_m(0.7, 18.0, rad(40)) == pytest.approx(
        NO_DRAG.height_at_time_m(0.7, 18.0, rad(40)), abs=0.05
    )
    assert drag.apex_height_m(12.0, rad(55)) == pytest.approx(NO_DRAG.apex_height_m(12.0, rad(55)), abs=0.05)
    assert drag.apex_height_m(12.0, rad(55)) < NO_DRAG.apex_height_m(12.0, rad(55))


def test_a_numerically_dangerous_drag_coefficient_falls_back_to_the_exact_parabola():
    tiny = ProjectileModel.with_linear_drag(1e-7)
    assert not tiny.has_drag()
    assert tiny.describe() == "ProjectileModel[no drag]"
    for t in (0.1, 0.5, 1.3):
        assert tiny.height_at_time_m(t, 18.0, rad(40)) == pytest.approx(
            NO_DRAG.height_at_time_m(t, 18.0, rad(40)), abs=1e-12
        )
    assert tiny.time_of_flight_s(8.0, 18.0, rad(40)) == pytest.approx(
        NO_DRAG.time_of_flight_s(8.0, 18.0, rad(40)), abs=1e-12
    )
    assert tiny.apex_height_m(18.0, rad(40)) == pytest.approx(NO_DRAG.apex_height_m(18.0, rad(40)), abs=1e-12)


def test_degenerate_shots_report_no_solution_rather_than_infinity():
    assert NO_DRAG.time_of_flight_s(8.0, 0.0, rad(40)) is None
    assert NO_DRAG.time_of_flight_s(8.0, math.nan, rad(40)) is None
    assert NO_DRAG.time_of_flight_s(8.0, 18.0, rad(90)) is None
    assert NO_DRAG.time_of_flight_s(8.0, 18.0, rad(120)) is None
    assert NO_DRAG.time_of_flight_s(0.0, 0.0, rad(40)) == 0.0
    assert NO_DRAG.launch_angles_for(6.0, 0.0, 0.0) is None
    assert NO_DRAG.launch_angles_for(0.0, 0.0, 12.0) is None
    assert NO_DRAG.max_range_m(0.0, 0.0) is None


def test_the_angle_solver_refuses_to_guess_when_drag_is_modelled():
    drag = ProjectileModel.with_linear_drag(0.3)
    with pytest.raises(NoClosedFormError, match="launch_angles_for: no closed form with linear drag"):
        drag.launch_angles_for(6.0, 0.0, 12.0)
    with pytest.raises(NoClosedFormError, match="max_range_m"):
        drag.max_range_m(0.0, 12.0)
    # Checked before any other validation, as the reference does.
    with pytest.raises(NoClosedFormError):
        drag.launch_angles_for(-1.0, 0.0, 0.0)
    for bad in (-0.1, math.nan, math.inf):
        with pytest.raises(ValueError, match="drag_per_s"):
            ProjectileModel.with_linear_drag(bad)
    assert drag.describe() == "ProjectileModel[linear drag k=0.300 /s]"
