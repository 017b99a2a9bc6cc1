"""The hot path's shortcuts build exactly what the plain code would, and never go stale."""

from __future__ import annotations

import dataclasses
import math

import pytest

from physics_core.core import types
from physics_core.core.estimator import PhysicalStateEstimator
from physics_core.core.types import (
    ChassisSpeeds,
    CollisionEvent,
    LaunchState,
    LocalizationQuality,
    PhysicalRobotState,
    PhysicsAnalysis,
    Pose2,
    Vector2,
)

QUALITY_ARGS = (0.5, 0.3, 0.1, 0.2, math.inf, "wheel slip 40%")
STATE_ARGS = (1.5, Pose2(1.0, 2.0, 0.3), ChassisSpeeds(1.0, -0.5, 0.2), Vector2(0.1, 0.2), -0.4,
              LocalizationQuality(*QUALITY_ARGS))
ANALYSIS_ARGS = (0.1, 0.7, 2, 0.3, 0.95, 1.2, 0.15, -1.0, CollisionEvent(1.0, 9.0, 0.5, 490.0))
LAUNCH_ARGS = (Pose2(1.0, 2.0, 0.3), ChassisSpeeds(1.0, -0.5, 0.2), 1.62, 0.12,
               LocalizationQuality(*QUALITY_ARGS))


@pytest.mark.parametrize(
    "fast, cls, args",
    [
        (types.new_quality, LocalizationQuality, QUALITY_ARGS),
        (types.new_state, PhysicalRobotState, STATE_ARGS),
        (types.new_analysis, PhysicsAnalysis, ANALYSIS_ARGS),
        (types.new_launch_state, LaunchState, LAUNCH_ARGS),
    ],
)
def test_fast_constructor_builds_the_same_frozen_object(fast, cls, args):
    built = fast(*args)
    plain = cls(*args)
    assert type(built) is cls
    assert built == plain and hash(built) == hash(plain) and repr(built) == repr(plain)
    field = dataclasses.fields(cls)[0].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(built, field, 0.0)


def test_fast_constructor_refuses_a_field_order_it_does_not_know():
    with pytest.raises(TypeError, match="fast constructor fields"):
        types._slot_setters(LocalizationQuality, "reason", "confidence")


def test_reason_is_reformatted_when_its_kind_changes_at_the_same_number():
    """The memo keys on (kind, value): 0.4 as slip then as a disagreement gives two texts."""
    est = PhysicalStateEstimator()
    assert est._reason_text(1, 0.4) == "wheel slip 40%"
    assert est._reason_text(2, 0.4) == "wheels vs IMU disagree 0.40 m/s"
    assert est._reason_text(2, 0.41) == "wheels vs IMU disagree 0.41 m/s"
    assert est._reason_text(0, 0.41) == "vision stale 0.4 s"
    est.reset()
    assert est._reason_kind == -1


def test_reason_follows_a_changing_slip_loop_by_loop():
    est = PhysicalStateEstimator()
    pose = Pose2(0.0, 0.0, 0.0)
    reasons = []
    for i, slip in enumerate((0.0, 0.6, 0.6, 0.8, 0.2)):
        est.record_absolute_fix(i * 0.02)
        state = est.update(i * 0.02, pose, ChassisSpeeds(1.0, 0.0, 0.0), Vector2(0.0, 0.0), 0.0, slip)
        reasons.append(state.quality.reason)
    assert reasons == ["nominal", "wheel slip 60%", "wheel slip 60%", "wheel slip 80%", "wheel slip 20%"]
