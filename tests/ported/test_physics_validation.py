"""PhysicsValidationTest entries that had no faithful port: every seed the reference tries, and
the per-module bias measured as the reference does (a sample before and after one step).

Robot as the reference's section 2.1: 55 kg, 0.7 x 0.7 m, 2 in wheels, CoM 0.22 m, mu 1."""

from __future__ import annotations

import pytest

from physics_core.models.robot import RobotModel
from physics_core.simulation.robot import REALISTIC_SENSORS, SimulatedRobot
from physics_core.simulation.validator import PhysicsValidator

ROBOT = RobotModel(55.0, 0.7, 0.7, 0.0508, 0.22, 1.0)
SQUARE_035 = ((0.35, 0.35), (0.35, -0.35), (-0.35, 0.35), (-0.35, -0.35))


@pytest.mark.parametrize("seed", [1, 7, 4242])
def test_a_different_seed_still_passes(seed):
    report = PhysicsValidator(ROBOT, SQUARE_035, seed=seed).run_reference()
    assert len(report.results) == 9
    assert report.all_passed, report.describe()


def test_per_module_bias_is_independent_of_uniform_grip_loss():
    sim = SimulatedRobot(ROBOT, SQUARE_035, sensors=REALISTIC_SENSORS)
    sim.command(3.0)
    sim.step(40)
    before = sim.sample()
    assert not sim.has_module_slip
    sim.set_module_slip_bias(1, 1.5)
    sim.step()
    after = sim.sample()
    assert sim.has_module_slip
    delta = [a.speed_mps - b.speed_mps for a, b in zip(after.module_states, before.module_states)]
    assert delta[1] == pytest.approx(1.5, abs=0.15)
    assert delta[0] == pytest.approx(0.0, abs=0.15)
