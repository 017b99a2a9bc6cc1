"""ADVANCED's BALANCED twin (what a fallback publishes) gets BALANCED's wheel-distrust hold."""

from __future__ import annotations

from physics_core.core.advanced import AdvancedStateEstimator
from physics_core.core.estimator import PhysicalStateEstimator
from physics_core.core.slip import hold_distrust
from physics_core.core.types import ChassisSpeeds, Pose2, Vector2


def _slip_then_evidence_fades():
    """Wheels spin 0.2 m/s per loop ahead of an IMU that feels 2 m/s^2; the evidence fades at loop 10."""
    for i in range(30):
        t = 0.02 * (i + 1)
        wheels = 2.0 + 0.2 * i
        distrust = 1.0 if i < 10 else 0.05
        yield t, ChassisSpeeds(wheels, 0.0, 0.0), Vector2(2.0, 0.0), distrust


def test_the_twin_is_balanced_with_the_hold():
    advanced = AdvancedStateEstimator()
    balanced = PhysicalStateEstimator()
    held = 0.0
    pose = Pose2(0.0, 0.0, 0.0)
    for t, speeds, accel, distrust in _slip_then_evidence_fades():
        advanced.update(t, pose, speeds, accel, 0.0, distrust)
        held = hold_distrust(distrust, held, balanced.sensor_disagreement_mps)
        expected = balanced.update(t, pose, speeds, accel, 0.0, held)
        twin = advanced._balanced.state
        assert twin.field_velocity == expected.field_velocity, t
    # The hold mattered: the wheels ran away, the twin stayed with the IMU.
    assert expected.field_velocity.vx_mps < 3.5 < speeds.vx_mps
