"""Random sample streams through the ADVANCED core: nothing raises, nothing non-finite is published."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, ModuleState, PhysicsSample, Pose2, Vector2
from physics_core.models.robot import RobotModel

MODULES = ((0.37, 0.37), (0.37, -0.37), (-0.37, 0.37), (-0.37, -0.37))
ROBOT = RobotModel(54.4, 0.74, 0.74, 0.0508, 0.20, 0.9)

speed = st.floats(-20.0, 20.0, allow_nan=False)
accel = st.one_of(st.none(), st.tuples(st.floats(-200.0, 200.0), st.floats(-200.0, 200.0)))
step = st.sampled_from([0.02, 0.02, 0.02, 0.0, -0.5, 0.3, 1e-7])


@st.composite
def streams(draw):
    t = 0.0
    out = []
    for _ in range(draw(st.integers(1, 80))):
        t += draw(step)
        vx, vy = draw(speed), draw(speed)
        a = draw(accel)
        wheel = draw(st.floats(-20.0, 20.0))
        out.append(PhysicsSample(
            t, Pose2(draw(speed), draw(speed), draw(st.floats(-10.0, 10.0))), ChassisSpeeds(vx, vy, draw(speed)),
            tuple(ModuleState(wheel, 0.1) for _ in MODULES) if draw(st.booleans()) else None,
            None if a is None else Vector2(*a), draw(st.floats(-10.0, 10.0)),
        ))
    return out


@settings(max_examples=60, deadline=None)
@given(streams())
def test_no_stream_makes_advanced_raise_or_publish_a_non_finite_value(stream):
    core = PhysicsCore(ROBOT, module_positions_m=MODULES, profile="ADVANCED")
    for sample in stream:
        core.update(sample)
        for value in core.telemetry():
            items = value.value if isinstance(value.value, tuple) else (value.value,)
            assert all(math.isfinite(x) for x in items if isinstance(x, float)), value
        health = core.health(sample.timestamp_s)
        assert "nan" not in health.describe().lower()
        assert health.profile in ("ADVANCED", "BALANCED")
