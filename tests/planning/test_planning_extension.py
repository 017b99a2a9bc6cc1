"""The planning extension without NT: constraints every frame and capability answers, fed through
the same FrameContext the daemon builds, with a real PhysicsCore."""

from __future__ import annotations

import math

import pytest

from physics_core.config import parse_config
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, PhysicsSample, Pose2, Vector2
from physics_core.extensions import FrameContext
from physics_core.models.mass_extension import input_key
from physics_core.planning.extension import CAPABILITY_REQUEST_KEY, PlanningExtension, extensions_from_config


def config(**tables):
    doc = {"robot": {"mass_kg": 60.0, "footprint_m": [0.8, 0.8], "com_height_m": 0.25, "friction_coefficient": 1.0}}
    doc.update(tables)
    return parse_config(doc, "planning-test.toml")


def frames(ext, cfg, inputs_for, count=5):
    core = PhysicsCore(cfg.robot_model())
    outputs = []
    for i in range(count):
        t = 1.0 + 0.02 * i
        sample = PhysicsSample(t, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(0.0, 0.0, 0.0), None, Vector2(0.0, 0.0), 0.0)
        state = core.update(sample)
        inputs = {"battery_voltage": None, "total_current": None}
        inputs.update(inputs_for(i))
        outputs.append({v.suffix: v for v in ext.step(FrameContext(sample, state, core.analyze(), inputs, core))})
    return outputs


def test_constraints_are_published_every_frame_with_units():
    cfg = config()
    ext = extensions_from_config(cfg)[0]
    out = frames(ext, cfg, lambda i: {})[-1]
    assert 0.0 < out["Constraints/SpeedScale"].value <= 1.0
    assert out["Constraints/AccelCapMpsSq"].unit == "mps2" and out["Constraints/AccelCapMpsSq"].value > 0.0
    # With no absolute fix the estimate is not confident: the sentence says so.
    assert "confidence" in out["Constraints/Explain"].value


def test_a_capability_request_is_answered_with_the_evaluators_figures():
    cfg = config()
    ext = PlanningExtension.from_config(cfg)
    topics = {t.key: t for t in ext.input_topics()}
    assert topics[CAPABILITY_REQUEST_KEY].topic == "/Catalyst/Physics/Capability/Request"
    assert topics[CAPABILITY_REQUEST_KEY].nt_type == "double[]"
    out = frames(ext, cfg, lambda i: {CAPABILITY_REQUEST_KEY: (3.0, 0.0, 0.0, 1.0)} if i >= 2 else {})
    assert "Capability/Feasible" not in out[1]
    answer = out[2]
    assert answer["Capability/Feasible"].value is True
    assert answer["Capability/Seconds"].value > 0.0 and answer["Capability/Seconds"].unit == "s"
    assert answer["Capability/Risk"].value in ("LOW", "MODERATE", "HIGH")
    assert answer["Capability/Describe"].value.startswith("Feasible: yes\nPredicted completion:")
    assert answer["Capability/Answered"].value == (3.0, 0.0, 0.0, 1.0)


def test_a_lower_speed_fraction_takes_longer():
    cfg = config()
    full = frames(PlanningExtension(cfg), cfg, lambda i: {CAPABILITY_REQUEST_KEY: (8.0, 0.0, 0.0, 1.0)})[-1]
    half = frames(PlanningExtension(cfg), cfg, lambda i: {CAPABILITY_REQUEST_KEY: (8.0, 0.0, 0.0, 0.5)})[-1]
    assert half["Capability/Seconds"].value > full["Capability/Seconds"].value


@pytest.mark.parametrize(
    "request_value, reason",
    [((1.0, 2.0), "got 2 values"), ((1.0, 2.0, 0.0, 0.0), "speed_fraction"), ((1.0, 2.0, 0.0, 1.0, -5.0), "expected_amps")],
)
def test_a_malformed_request_is_refused_in_words(request_value, reason):
    cfg = config()
    out = frames(PlanningExtension(cfg), cfg, lambda i: {CAPABILITY_REQUEST_KEY: request_value})[-1]
    assert out["Capability/Feasible"].value is False and out["Capability/Risk"].value == "INFEASIBLE"
    assert reason in out["Capability/Describe"].value and "Capability/Seconds" not in out


def test_power_inputs_feed_the_voltage_line_and_their_absence_removes_it():
    cfg = config(power={"internal_resistance_ohm": 0.02, "minimum_voltage_v": 7.5})
    request = {CAPABILITY_REQUEST_KEY: (3.0, 0.0, 0.0, 1.0, 40.0)}
    with_power = frames(PlanningExtension(cfg), cfg, lambda i: {**request, "battery_voltage": 12.0, "total_current": 30.0})[-1]
    assert "Predicted minimum voltage: 11.2 V" in with_power["Capability/Describe"].value
    without = frames(PlanningExtension(cfg), cfg, lambda i: request)[-1]
    assert "voltage" not in without["Capability/Describe"].value
    overdrawn = frames(PlanningExtension(cfg), cfg, lambda i: {"battery_voltage": 7.0, "total_current": 200.0})[-1]
    assert "over the current budget" in overdrawn["Constraints/Explain"].value


def test_a_raised_elevator_lowers_the_published_accel_cap():
    cfg = config(mechanism=[{"name": "Elevator", "kind": "linear", "mass_kg": 15.0, "mount_m": [0.0, 0.0, 0.2]}])
    ext = PlanningExtension(cfg)
    assert input_key("Elevator") in {t.key for t in ext.input_topics()}
    out = frames(ext, cfg, lambda i: {input_key("Elevator"): 0.0 if i < 2 else 1.5})
    assert out[-1]["Constraints/AccelCapMpsSq"].value < out[0]["Constraints/AccelCapMpsSq"].value


def test_switching_both_off_removes_the_extension_and_nothing_is_nan():
    assert extensions_from_config(config(constraints={"enabled": False}, capability={"enabled": False})) == []
    cfg = config()
    out = frames(PlanningExtension(cfg), cfg, lambda i: {"battery_voltage": math.nan, CAPABILITY_REQUEST_KEY: (math.nan, 0.0, 0.0, 1.0)})[-1]
    for value in out.values():
        if isinstance(value.value, float):
            assert math.isfinite(value.value)


def test_an_unasked_capability_request_is_never_a_degraded_input():
    from physics_core.adapters.assembly import SampleAssembler
    from physics_core.adapters.events import REQUEST_KEY_PREFIX

    assert CAPABILITY_REQUEST_KEY.startswith(REQUEST_KEY_PREFIX)
    assembler = SampleAssembler(module_count=4, extension_inputs={CAPABILITY_REQUEST_KEY: "double[]", "Elevator position": "double"})
    degraded = [entry.name for entry in assembler.degraded(1.0)]
    assert "Elevator position" in degraded
    assert not any("capability" in name for name in degraded)
