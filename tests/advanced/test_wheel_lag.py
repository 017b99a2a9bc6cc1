"""After a hard brake on gripping wheels, ADVANCED's velocity rejoins the truth (issue 9's regressions).

The wheels read the chassis of about 20 ms ago, so in a 10 m/s^2 brake they trail it by 0.2 m/s.
Fused as if they read the present, they dragged the filter's velocity 0.2-0.3 m/s above the
truth; once they caught up the core's slip evidence (the acceleration mismatch of the catch-up)
made them distrusted, so the filter stayed wrong for a second and taught itself a wrong scale.
"""

from __future__ import annotations

from physics_core.core.physics_core import PhysicsCore
from physics_core.models.robot import RobotModel
from physics_core.simulation.robot import REALISTIC_SENSORS, SimulatedRobot

from advanced.drives import brake_errors

MODULES = ((0.35, 0.35), (0.35, -0.35), (-0.35, 0.35), (-0.35, -0.35))
ROBOT = RobotModel(55.0, 0.7, 0.7, 0.0508, 0.22, 1.0)


def _brake_errors(profile: str, seed: int) -> list[float]:
    return brake_errors(ROBOT, MODULES, profile, seed)


def test_the_filter_rejoins_the_truth_after_a_hard_brake():
    for seed in (0, 1, 2):
        # Before the wheels' lag was predicted: worst 0.18-0.21 m/s, mean 0.16-0.18 (BALANCED 0.034).
        # With it but the slip noise linear in the distrust (0.1-0.33 while the wheels re-sync):
        # mean 0.056-0.074, the wheels weighing too little to pull the filter back.
        advanced = _brake_errors("ADVANCED", seed)
        balanced = _brake_errors("BALANCED", seed)
        assert max(advanced) < 0.06, (seed, max(advanced))
        assert sum(advanced) / len(advanced) <= sum(balanced) / len(balanced), seed


def _confidence(profile: str, seed: int, slick: bool) -> float:
    """Confidence after 0.5 s at 1.5 m/s with vision (realistic sensors: wheels read 3 % fast),
    then, with ``slick``, 0.3 s more of a 4.5 m/s command on a quarter of the grip."""
    sim = SimulatedRobot(ROBOT, MODULES, seed=seed, sensors=REALISTIC_SENSORS)
    core = PhysicsCore(ROBOT, module_positions_m=MODULES, profile=profile)
    sim.command(1.5)
    loops = 25
    for i in range(loops + (15 if slick else 0)):
        if i == loops:
            sim.set_friction_scale(0.25)
            sim.command(4.5)
        sim.step()
        sample = sim.sample()
        core.observe(sim.vision_pose())
        core.update(sample)
    return core.state().quality.confidence


def test_confidence_doubts_what_the_filter_cannot_explain_not_a_scale_it_expects():
    # The raw wheels-vs-IMU gap (the 3 % scale at 1.5 m/s, 0.045 m/s) cost ADVANCED 0.01 of
    # confidence against BALANCED while gripping; the innovation beyond its own sigma costs none.
    for seed in (0, 1, 2, 3):
        gripping = _confidence("ADVANCED", seed, slick=False)
        assert gripping >= _confidence("BALANCED", seed, slick=False) - 0.002, seed
        # ... and a slip, whose innovation the filter cannot explain, still costs confidence.
        assert _confidence("ADVANCED", seed, slick=True) < gripping - 0.2, seed
