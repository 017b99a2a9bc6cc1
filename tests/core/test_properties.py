"""Property tests: whatever a sample stream holds, nothing escapes and nothing on the wire is NaN.

Streams mix plausible driving with NaN, infinities, 1e300, repeated and backward timestamps,
empty and oversized module arrays, and observations in between.
"""

from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import (
    ChassisSpeeds,
    ModuleState,
    PhysicsSample,
    Pose2,
    PoseObservation,
    RangeObservation,
    Vector2,
    VelocityObservation,
)

from corekit import SQUARE_035, core_robot

NT_PYTHON_TYPES = {
    "double": float,
    "int": int,
    "string": str,
    "boolean": bool,
    "double[]": tuple,
    "struct:Pose2d": tuple,
}

nasty = st.sampled_from(
    [math.nan, math.inf, -math.inf, 1e300, -1e300, 1.7e308, -1.7e308, 5e-324, 0.0, -0.0]
)
plausible = st.floats(min_value=-20.0, max_value=20.0, allow_nan=False)
anything = st.floats(allow_nan=True, allow_infinity=True)
number = st.one_of(plausible, plausible, plausible, nasty, anything)
step_s = st.one_of(
    st.just(0.02), st.just(0.02), st.just(0.0), st.floats(-5.0, 2.0), st.just(5e-324), nasty
)
module = st.builds(ModuleState, number, number)
modules = st.one_of(
    st.none(),
    st.lists(module, min_size=4, max_size=4).map(tuple),
    st.lists(module, min_size=0, max_size=9).map(tuple),
)
accel = st.one_of(st.none(), st.builds(Vector2, number, number))
yaw = st.one_of(st.none(), number)


@st.composite
def events(draw):
    kind = draw(st.sampled_from(["sample"] * 6 + ["pose", "velocity", "range", "tipping"]))
    if kind == "sample":
        return (
            "sample",
            draw(step_s),
            Pose2(draw(number), draw(number), draw(number)),
            ChassisSpeeds(draw(number), draw(number), draw(number)),
            draw(modules),
            draw(accel),
            draw(yaw),
        )
    if kind == "pose":
        return ("observe", PoseObservation(draw(number), Pose2(draw(number), draw(number), draw(number)),
                                           draw(st.floats(0.001, 10.0))))
    if kind == "velocity":
        return ("observe", VelocityObservation(draw(number), Vector2(draw(number), draw(number)),
                                               draw(st.floats(0.001, 10.0))))
    if kind == "range":
        return ("observe", RangeObservation(draw(number), Vector2(draw(number), draw(number)),
                                            draw(st.floats(0.0, 10.0)), draw(st.floats(0.001, 1.0))))
    return ("tipping", draw(st.one_of(st.none(), number)))


def assert_finite_telemetry(core: PhysicsCore) -> None:
    for value in core.telemetry():
        assert isinstance(value.value, NT_PYTHON_TYPES[value.nt_type]), value
        items = value.value if isinstance(value.value, tuple) else (value.value,)
        for item in items:
            if isinstance(item, float):
                assert math.isfinite(item), value


def assert_finite_state(state) -> None:
    v = state.field_velocity
    a = state.field_acceleration_mps2
    q = state.quality
    for x in (*state.pose, *v, *a, state.angular_acceleration_rad_per_s2, q.confidence,
              q.translation_std_m, q.rotation_std_rad, q.velocity_std_mps):
        assert math.isfinite(x), state


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    stream=st.lists(events(), min_size=10, max_size=60),
    profile=st.sampled_from(["MINIMAL", "BALANCED"]),
    kinematics=st.booleans(),
    expected=st.sets(st.sampled_from(["accelerometer", "module states", "yaw rate", "vision"])),
    start=st.one_of(st.just(0.0), plausible),
)
def test_no_stream_raises_or_puts_nan_on_the_wire(stream, profile, kinematics, expected, start):
    core = PhysicsCore(core_robot(), SQUARE_035 if kinematics else None, profile=profile,
                       release_delay_s=0.12, expected_inputs=expected)
    t = start
    for event in stream:
        if event[0] == "sample":
            _, dt, pose, speeds, mods, acc, rate = event
            t = t + dt if math.isfinite(dt) and math.isfinite(t) else dt
            core.update(PhysicsSample(t, pose, speeds, mods, acc, rate))
        elif event[0] == "observe":
            assert isinstance(core.observe(event[1]), bool)
        else:
            core.set_tipping_limit_mps2(event[1])
        assert_finite_telemetry(core)
        assert_finite_state(core.state())
        assert_finite_state(core.predict(0.3))
        launch = core.predict_launch_state(0.05)
        assert math.isfinite(launch.miss_radius_m(1.0))
        health = core.health(t if isinstance(t, float) else 0.0)
        assert isinstance(health.describe(), str)
        assert all(isinstance(name, str) for name in health.degraded_inputs)
        analysis = core.analyze()
        assert isinstance(analysis.describe(), str)


@settings(max_examples=60, deadline=None)
@given(
    speeds=st.lists(st.tuples(plausible, plausible, st.floats(-5, 5)), min_size=2, max_size=60),
    imu=st.lists(st.tuples(plausible, plausible), min_size=60, max_size=60),
)
def test_plausible_driving_is_replayed_bit_for_bit(speeds, imu):
    def run():
        core = PhysicsCore(core_robot(), SQUARE_035)
        out = []
        for i, (vx, vy, w) in enumerate(speeds):
            mods = tuple(ModuleState(math.hypot(vx, vy), math.atan2(vy, vx)) for _ in range(4))
            out.append(core.update(PhysicsSample(i * 0.02, Pose2(0.0, 0.0, 0.1 * i), ChassisSpeeds(vx, vy, w),
                                                 mods, Vector2(*imu[i]), w)))
        return out, core.telemetry()

    assert run() == run()
