"""A capability request far beyond the field (finite, 7.6e41 m away) is answered without
'Infinity' in its text: the position error in centimetres and the completion time overflowed
(hypothesis found both)."""

from __future__ import annotations

import math

from physics_core.config import parse_config
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, PhysicsSample, Pose2, Vector2
from physics_core.extensions import FrameContext
from physics_core.planning.extension import CAPABILITY_REQUEST_KEY, PlanningExtension


def _answer(request, volts=0.0, amps=0.0):
    config = parse_config({"robot": {"mass_kg": 60.0}}, "far.toml")
    core = PhysicsCore(config.robot_model())
    sample = PhysicsSample(1.0, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(0.0, 0.0, 0.0), None, Vector2(0.0, 0.0), 0.0)
    state = core.update(sample)
    inputs = {CAPABILITY_REQUEST_KEY: tuple(request), "battery_voltage": volts, "total_current": amps}
    return {v.suffix: v.value for v in PlanningExtension(config).step(FrameContext(sample, state, core.analyze(), inputs, core))}


def test_far_requests_have_no_infinity_in_their_text():
    for request in ([0.0, 7.5857154889071e41, 0.0, 5.907572031354126e-266], [1e308, 1e308, 0.0, 1.0],
                    [3e306, 0.0, 0.0, 1.0], [0.0, 4.779000758011473e43, 0.0, 5.907572031354126e-266]):
        out = _answer(request)
        for value in out.values():
            if isinstance(value, float):
                assert math.isfinite(value)
            if isinstance(value, str):
                assert "Infinity" not in value and "NaN" not in value, (request, value)
        assert out["Capability/Risk"] in ("LOW", "MODERATE", "HIGH", "INFEASIBLE")
