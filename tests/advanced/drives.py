"""The drives issue 9's no-regression figures are graded on, shared by the tests here and
``bench/advanced_profile.py`` so the bench prints what the tests assert on.

Both use gripping wheels and the same clean sensors: accelerometer noise 0.25 m/s^2, encoder
noise 0.015 m/s, right radius.
"""

from __future__ import annotations

import math

from physics_core.core.physics_core import PhysicsCore
from physics_core.models.robot import RobotModel
from physics_core.simulation.robot import SensorModel, SimulatedRobot
from physics_core.simulation.validator import PhysicsValidator

CLEAN = SensorModel(accelerometer_noise_mps2=0.25, module_speed_noise_mps=0.015)


def brake_errors(robot: RobotModel, modules, profile: str, seed: int) -> list[float]:
    """|published velocity - truth| over the 0.2-0.6 s after a 4.5 -> 2.0 m/s brake."""
    sim = SimulatedRobot(robot, modules, seed=seed, sensors=CLEAN)
    core = PhysicsCore(robot, module_positions_m=modules, profile=profile)
    errors = []
    for speed, loops in ((1.0, 60), (3.0, 60), (4.5, 60), (2.0, 30)):
        sim.command(speed)
        for i in range(loops):
            sim.step()
            core.update(sim.sample())
            if speed == 2.0 and i >= 10:
                v = core.state().field_velocity
                truth = sim.true_velocity_mps
                errors.append(math.hypot(v.vx_mps - truth.x, v.vy_mps - truth.y))
    return errors


def clean_drive_errors(validator: PhysicsValidator) -> list[float]:
    """Signed speed error against the truth over scenario 8's correct-radius speed steps
    (1, 3, 4.5, 2 m/s, 60 loops each), run through ``validator``'s own loop."""
    sim = validator._sim(CLEAN)
    core = validator._core()
    errors = []
    for speed in (1.0, 3.0, 4.5, 2.0):
        sim.command(speed)
        for _ in range(60):
            validator._loop(sim, core)
            errors.append(core.state().speed_mps - sim.true_speed_mps)
    return errors
