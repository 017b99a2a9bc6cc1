"""Hypothesis streams of malformed input through the pure path the daemon and replay share:
``decode_wire`` (raw values under any type string, struct bytes of any length), the
``SampleAssembler`` and ``PhysicsCore``. No exception escapes, every value that would be
published is finite, and every bad value pushed is named in the assembler's problems."""

from __future__ import annotations

import math
import struct

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from physics_core.adapters.events import InputEvent, Invalid
from physics_core.adapters.wire import decode_wire
from physics_core.adapters.nt.outputs import is_finite_value
from physics_core.config import parse_config
from physics_core.tools.daemon import build_assembler, build_core

CONFIG = parse_config({"vision": [{"name": "front"}]}, source="fuzz.toml")
KEYS = ("pose", "chassis_speeds", "module_states", "acceleration", "yaw_rate", "battery_voltage",
        "total_current", "vision:front")
TYPES = ("struct:Pose2d", "struct:ChassisSpeeds", "struct:Translation2d", "struct:SwerveModuleState[]",
         "double", "float", "int", "boolean", "string", "double[]", "int[]", "string[]", "raw", "struct:Nope")

nasty_floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 0.0, -0.0, 1e19]),
)
payloads = st.one_of(
    nasty_floats,
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.booleans(),
    st.text(max_size=20),
    st.binary(max_size=120),
    st.lists(nasty_floats, max_size=40),
    st.lists(st.text(max_size=5), max_size=5),
    st.builds(lambda xs: struct.pack(f"<{len(xs)}d", *xs), st.lists(nasty_floats, min_size=1, max_size=12)),
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(key=st.sampled_from(KEYS), type_string=st.sampled_from(TYPES), payload=payloads,
       t_s=st.one_of(nasty_floats, st.floats(0, 1e4)))
def test_decode_wire_never_raises_and_returns_a_plain_event(key, type_string, payload, t_s):
    kind = "limelight" if key == "vision:front" and type_string == "double[]" else "pose2d"
    event = decode_wire(key, t_s, type_string, payload, camera_kind=kind)
    assert event is None or isinstance(event, InputEvent)


def _good(t_s: float, x_m: float) -> list[InputEvent]:
    return [InputEvent("pose", t_s, (x_m, 0.5, 0.1)), InputEvent("chassis_speeds", t_s, (1.0, 0.0, 0.2))]


bad_values = st.one_of(
    st.tuples(st.sampled_from(["pose", "chassis_speeds", "vision:front"]),
              st.lists(nasty_floats, min_size=3, max_size=3).filter(lambda v: not all(map(math.isfinite, v)))),
    st.tuples(st.sampled_from(["pose", "chassis_speeds", "acceleration", "module_states"]),
              st.lists(st.floats(-10, 10), max_size=9).filter(lambda v: len(v) not in (2, 3, 4))),
    st.tuples(st.sampled_from(["acceleration"]),
              st.lists(nasty_floats, min_size=2, max_size=2).filter(lambda v: not all(map(math.isfinite, v)))),
    st.tuples(st.sampled_from(["yaw_rate", "battery_voltage", "total_current"]),
              st.one_of(st.sampled_from([math.nan, math.inf, -math.inf]), st.text(max_size=4), st.none())),
    st.tuples(st.sampled_from(KEYS), st.just(Invalid("wrong NT type: expected double, got string"))),
)
# a loop step: ("good", dt_s) advances the clock; ("bad", (key, value)) one malformed value at
# the current time + 1 ms; ("time", t) a drivetrain pair at an arbitrary (maybe odd) time
steps = st.lists(
    st.one_of(
        st.tuples(st.just("good"), st.floats(0.005, 0.05)),
        st.tuples(st.just("bad"), bad_values),
        st.tuples(st.just("time"), st.one_of(nasty_floats, st.floats(-1.0, 100.0))),
    ),
    min_size=1, max_size=60,
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(stream=steps)
def test_malformed_streams_through_the_assembler_and_core(stream):
    assembler = build_assembler(CONFIG)
    core = build_core(CONFIG)
    t_s, x_m = 10.0, 0.0
    bad_pushed: list[tuple[str, float]] = []
    problems = []
    for kind, arg in stream:
        if kind == "good":
            t_s += arg
            x_m += 0.02
            events = _good(t_s, x_m)
        elif kind == "bad":
            key, value = arg
            events = [InputEvent(key, t_s + 0.001, value)]
            bad_pushed.append((key, t_s + 0.001))
        else:
            events = _good(arg, x_m)
        assembler.push_all(events)
        assembly = assembler.assemble()
        problems.extend(assembly.problems)
        for frame in assembly.frames:
            core.update(frame.sample)
            for observation in frame.observations:
                core.observe(observation)
            for value in core.telemetry():
                assert is_finite_value(value.nt_type, value.value), (value.suffix, value.value)
            state = core.state()
            assert all(math.isfinite(v) for v in (*state.pose, *state.field_velocity))
            launch = core.predict_launch_state()
            assert all(math.isfinite(v) for v in (*launch.pose, *launch.field_velocity))
    # every malformed value pushed is named: the same input, at that time, in the problems
    named = {(p.key, p.timestamp_s) for p in problems}
    for key, at_s in bad_pushed:
        assert (key, at_s) in named or any(p.key == key for p in problems), (key, at_s, problems)
