"""A (re)started ADVANCED filter publishes its BALANCED twin until it has earned publication."""

from __future__ import annotations

import math

from physics_core.core.advanced import HANDOVER_LOOPS, AdvancedStateEstimator, FilterTuning
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, Pose2, Vector2
from physics_core.models.robot import RobotModel
from physics_core.simulation.robot import REALISTIC_SENSORS, SimulatedRobot, WheelModel

MODULES = ((0.37, 0.37), (0.37, -0.37), (-0.37, 0.37), (-0.37, -0.37))
ROBOT = RobotModel(54.4, 0.74, 0.74, 0.0508, 0.20, 0.9)


def _step(est: AdvancedStateEstimator, t: float, wheel_mps: float = 2.0, accel_mps2: float = 1.0):
    """Steady wheels; an accelerometer biased by ``accel_mps2`` (the filter and twin then differ)."""
    return est.update(t, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(wheel_mps, 0.0, 0.0),
                      Vector2(accel_mps2, 0.0), 0.0, 0.0)


def test_the_twin_is_published_until_the_filter_earns_it_and_health_says_so():
    est = AdvancedStateEstimator()
    readings = FilterTuning().warmup_readings
    for i in range(readings):
        state = _step(est, 0.02 * (i + 1))
        assert est.warming_up and state is est._balanced.state, i
        profile, detail = est.health_profile()
        assert profile == "BALANCED" and detail.startswith(f": ADVANCED warming up ({i} of {readings} wheel readings"), detail
    state = _step(est, 0.02 * (readings + 1))
    assert not est.warming_up and state is not est._balanced.state
    assert est.health_profile() == ("ADVANCED", "")


def test_the_hand_over_blends_instead_of_jumping():
    est = AdvancedStateEstimator()
    published = []
    gap = None
    for i in range(40):
        was_warming = est.warming_up
        state = _step(est, 0.02 * (i + 1))
        published.append(state.field_velocity.vx_mps)
        if was_warming and not est.warming_up:
            # What an immediate hand-over would have jumped by: the filter's own against the twin's.
            gap = est.wheel_scale * est._x[0] - est._balanced.state.field_velocity.vx_mps
            handover = i
    assert gap is not None and abs(gap) > 0.01, gap
    steps = [abs(b - a) for a, b in zip(published[handover - 1:], published[handover:handover + HANDOVER_LOOPS + 1])]
    assert max(steps) < 0.3 * abs(gap), (steps, gap)


def test_every_start_and_reset_warms_up_again():
    est = AdvancedStateEstimator()
    for i in range(40):
        _step(est, 0.02 * (i + 1))
    assert not est.warming_up
    # A gap in the samples restarts the filter from the wheels: it earns publication again.
    state = _step(est, 10.0)
    assert est.warming_up and state is est._balanced.state
    for i in range(40):
        _step(est, 10.0 + 0.02 * (i + 1))
    assert not est.warming_up
    est.reset()
    state = _step(est, 0.5)
    assert est.warming_up and state is est._balanced.state
    # No accelerometer reading: the filter stops, and starts warming up again when one comes.
    for i in range(40):
        _step(est, 0.5 + 0.02 * (i + 1))
    est.update(1.32, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(2.0, 0.0, 0.0), None, 0.0, 0.0)
    _step(est, 1.34)
    assert est.warming_up


def test_a_launch_from_rest_does_not_carry_the_filter_past_the_right_wheels():
    # Velocity-controlled wheels launched from rest read 1 m/s at the first sample while the chassis
    # has barely moved; a filter anchored there and carried by the IMU overshot the truth by up to
    # 0.9 m/s and then rejected the (right) wheels for 0.5 s. Warming up, it restarts from them.
    sim = SimulatedRobot(ROBOT, MODULES, seed=0, sensors=REALISTIC_SENSORS,
                         wheel_model=WheelModel.VELOCITY_CONTROLLED)
    core = PhysicsCore(ROBOT, module_positions_m=MODULES, profile="ADVANCED")
    est = core._estimator
    sim.command(2.0, 0.0, 0.0)
    worst = 0.0
    for i in range(40):
        sim.step()
        core.update(sim.sample())
        if i >= 20:
            filter_mps = est.wheel_scale * est._x[0]
            worst = max(worst, abs(filter_mps - sim.true_velocity_mps.x))
            assert math.isfinite(filter_mps)
    assert worst < 0.15, worst
    assert not est.warming_up and est.using_filter
