"""Planning and diagnostics under fuzzed input: no exception, no NaN in what would be published."""

from __future__ import annotations

import math

from hypothesis import example, given, settings
from hypothesis import strategies as st

from physics_core.config import parse_config
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, LocalizationQuality, PhysicalRobotState, PhysicsAnalysis, PhysicsSample, Pose2, Vector2
from physics_core.diagnostics.jam import JamDetector
from physics_core.diagnostics.residual import ModelResidualMonitor
from physics_core.extensions import FrameContext
from physics_core.models.robot import DrivetrainModel, RobotModel
from physics_core.models.stability import StabilityModel
from physics_core.planning.capability import CapabilityEvaluator
from physics_core.planning.constraints import PhysicsConstraints
from physics_core.planning.extension import CAPABILITY_REQUEST_KEY, PlanningExtension
from physics_core.planning.power import PowerPredictor

floats = st.floats(allow_nan=True, allow_infinity=True)
ROBOT = RobotModel(60.0, 0.8, 0.8, com_height_m=0.25, friction_coefficient=1.0)


class Source:
    def __init__(self, confidence, slip, accel, heading):
        quality = LocalizationQuality(confidence, 0.03, 0.01, 0.05, 0.0, "fuzz")
        self._state = PhysicalRobotState(0.0, Pose2(0.0, 0.0, heading), ChassisSpeeds(0.0, 0.0, 0.0), Vector2(*accel), 0.0, quality)
        self._analysis = PhysicsAnalysis(slip_factor=slip)

    def state(self):
        return self._state

    def analyze(self):
        return self._analysis

    def drivetrain_model(self):
        return DrivetrainModel(ROBOT)


@settings(max_examples=200, deadline=None)
@given(floats, floats, st.tuples(floats, floats), st.floats(-10, 10), floats, floats)
def test_constraints_outputs_are_always_finite(confidence, slip, accel, heading, volts, amps):
    power = PowerPredictor(lambda: amps, lambda: volts)
    limits = PhysicsConstraints(Source(confidence, slip, accel, heading), StabilityModel.of_chassis_only(ROBOT), power,
                                acceleration_current_a_per_mps2=3.0)
    scale, cap, text = limits.evaluate()
    assert 0.25 <= scale <= 1.0 and math.isfinite(cap) and cap >= 0.0
    assert "NaN" not in text.replace("(fuzz)", "")


@settings(max_examples=150, deadline=None)
@given(st.lists(st.one_of(floats, st.floats(-20, 20)), max_size=7), floats, floats)
def test_any_capability_request_is_answered_without_nan_or_exception(request, volts, amps):
    config = parse_config({"robot": {"mass_kg": 60.0}}, "fuzz.toml")
    core = PhysicsCore(config.robot_model())
    sample = PhysicsSample(1.0, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(0.0, 0.0, 0.0), None, Vector2(0.0, 0.0), 0.0)
    state = core.update(sample)
    inputs = {CAPABILITY_REQUEST_KEY: tuple(request), "battery_voltage": volts, "total_current": amps}
    out = PlanningExtension(config).step(FrameContext(sample, state, core.analyze(), inputs, core))
    for value in out:
        if isinstance(value.value, float):
            assert math.isfinite(value.value), value
        if isinstance(value.value, str):
            assert "NaN" not in value.value and "Infinity" not in value.value, value


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(floats, floats, floats), max_size=40))
def test_capability_evaluator_never_raises_on_odd_states(rows):
    ev = CapabilityEvaluator(DrivetrainModel(ROBOT), StabilityModel.of_chassis_only(ROBOT))
    for x, vx, seconds in rows:
        st_ = PhysicalRobotState(0.0, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(vx if math.isfinite(vx) else 0.0, 0.0, 0.0),
                                 Vector2(0.0, 0.0), 0.0, LocalizationQuality(0.9, 0.03, 0.01, 0.05, 0.0, ""))
        ev.evaluate_drive_to(st_, (x if math.isfinite(x) else 0.0, 0.0), 0.0).describe()
        ev.evaluate_action(st_, seconds if math.isfinite(seconds) else 0.0, 10.0).describe()


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(floats, floats, floats), max_size=60))
@example([(1.7976931348623157e308, 0.0, 0.0), (-9.9792015476736e291, 0.0, 0.0)])  # the mean overflowed to -inf
def test_monitors_and_jam_detector_never_raise_or_go_nan(rows):
    monitor = ModelResidualMonitor("r", 0.05)
    jam = JamDetector("Intake")
    for i, (r, current, velocity) in enumerate(rows):
        monitor.record(r)
        jam.update(0.02 * i, current, velocity, True)
    assert math.isfinite(monitor.mean()) and math.isfinite(monitor.recent_mean())
    assert "nan" not in monitor.describe().lower() and "nan" not in jam.describe().lower()
