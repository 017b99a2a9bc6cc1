"""The sample assembler: one sample per robot loop, bad values dropped and named, never raised."""

import math

import pytest

from physics_core.adapters import structs
from physics_core.adapters.assembly import SampleAssembler
from physics_core.adapters.events import InputEvent, Invalid, input_name
from physics_core.adapters.wire import decode_wire
from physics_core.core.health import DegradedInput
from physics_core.core.types import ChassisSpeeds, ModuleState, Pose2, Vector2

MODULES = tuple(ModuleState(1.0, 0.0) for _ in range(4))


def texts(degraded) -> dict[str, str]:
    """Degraded inputs as Health/DegradedInputs shows them -> the reason for the log."""
    return {entry.text: entry.reason for entry in degraded}


def assembler(**kwargs):
    kwargs.setdefault("module_count", 4)
    kwargs.setdefault("cameras", {"front": 0.05})
    return SampleAssembler(**kwargs)


def loop(t, x=0.0, vx=1.0, yaw=0.1, accel=(0.2, 0.0), modules=MODULES):
    """The events one robot loop publishes, a millisecond or two apart like a real robot."""
    events = [
        InputEvent("pose", t, Pose2(x, 0.0, 0.0)),
        InputEvent("chassis_speeds", t + 0.0002, ChassisSpeeds(vx, 0.0, 0.0)),
        InputEvent("module_states", t + 0.0003, modules),
        InputEvent("acceleration", t + 0.0015, Vector2(*accel)),
        InputEvent("yaw_rate", t + 0.0016, yaw),
    ]
    return events


def test_one_sample_per_loop_stamped_with_the_drivetrain_time():
    a = assembler()
    for i in range(3):
        a.push_all(loop(1.0 + 0.02 * i, x=0.02 * i))
    result = a.assemble()
    assert [f.sample.timestamp_s for f in result.frames] == [1.0, 1.02, 1.04]
    last = result.frames[-1].sample
    assert last.pose == Pose2(0.04, 0.0, 0.0)
    assert last.robot_speeds == ChassisSpeeds(1.0, 0.0, 0.0)
    assert last.robot_acceleration_mps2 == Vector2(0.2, 0.0)
    assert last.yaw_rate_rad_per_s == 0.1
    assert last.module_states == MODULES
    assert result.problems == ()


def test_values_published_just_before_the_drivetrain_join_its_loop():
    a = assembler()
    a.push(InputEvent("yaw_rate", 0.999, 0.5))
    assert a.assemble().frames == ()  # no drivetrain value yet: nothing to emit
    a.push(InputEvent("pose", 1.0, Pose2(1, 2, 3)))
    a.push(InputEvent("chassis_speeds", 1.0, ChassisSpeeds(0, 0, 0)))
    frames = a.assemble().frames
    assert len(frames) == 1 and frames[0].sample.yaw_rate_rad_per_s == 0.5


def test_an_input_with_no_new_value_keeps_its_last_one_then_goes_stale():
    a = assembler(hold_s=0.5)
    a.push_all(loop(1.0))
    a.assemble()
    # a parked robot whose publisher drops repeats: only the pose arrives
    a.push(InputEvent("pose", 1.3, Pose2(0, 0, 0)))
    frame = a.assemble().frames[0]
    assert frame.sample.robot_speeds == ChassisSpeeds(1.0, 0.0, 0.0)
    assert frame.sample.yaw_rate_rad_per_s == 0.1
    a.push(InputEvent("pose", 1.7, Pose2(0, 0, 0)))
    frame = a.assemble().frames[0]
    assert frame.sample.yaw_rate_rad_per_s is None
    assert frame.sample.robot_acceleration_mps2 is None
    assert DegradedInput("yaw rate", "stopped", "last value 0.7 s old") in frame.degraded
    assert "accelerometer (stopped)" in texts(frame.degraded)


def test_late_values_wait_for_the_next_loop():
    a = assembler()
    a.push(InputEvent("pose", 1.0, Pose2(0, 0, 0)))
    a.push(InputEvent("chassis_speeds", 1.0, ChassisSpeeds(0, 0, 0)))
    a.push(InputEvent("yaw_rate", 1.015, 0.7))  # after this loop's window: the next loop's
    frames = a.assemble().frames
    assert frames[0].sample.yaw_rate_rad_per_s is None
    a.push(InputEvent("pose", 1.02, Pose2(0, 0, 0)))
    assert a.assemble().frames[0].sample.yaw_rate_rad_per_s == 0.7


@pytest.mark.parametrize(
    "event, name, entry, words",
    [
        (InputEvent("acceleration", 1.0015, Vector2(math.nan, 0.0)), "accelerometer", "accelerometer (invalid)", "finite"),
        (InputEvent("yaw_rate", 1.0015, math.inf), "yaw rate", "yaw rate (invalid)", "finite"),
        (InputEvent("module_states", 1.0015, MODULES[:3]), "module states", "module states (wrong count)", "expected 4 modules, got 3"),
        (InputEvent("module_states", 1.0015, (ModuleState(math.nan, 0),) * 4), "module states", "module states (invalid)", "module 0"),
        (InputEvent("yaw_rate", 1.0015, "fast"), "yaw rate", "yaw rate (invalid)", "finite number"),
        (InputEvent("yaw_rate", 1.0015, Invalid("wrong NT type: expected double, got string", "wrong type")), "yaw rate", "yaw rate (wrong type)", "wrong NT type"),
    ],
)
def test_a_bad_optional_value_is_dropped_named_and_the_last_good_one_kept(event, name, entry, words):
    a = assembler()
    a.push_all(loop(0.98))
    a.assemble()
    a.push(InputEvent("pose", 1.0, Pose2(0, 0, 0)))
    a.push(InputEvent("chassis_speeds", 1.0, ChassisSpeeds(1, 0, 0)))
    a.push(event)
    result = a.assemble()
    frame = result.frames[0]
    assert [p.name for p in result.problems] == [name]
    assert words in result.problems[0].reason
    assert words in texts(frame.degraded)[entry]
    values = [v for v in (frame.sample.robot_acceleration_mps2 or ()) ] + [frame.sample.yaw_rate_rad_per_s]
    assert all(math.isfinite(v) for v in values)
    assert frame.sample.module_states == MODULES  # the last good states
    # still named just after, then a good value clears it once hold_s has passed
    a.push_all(loop(1.02))
    assert entry in texts(a.assemble().frames[0].degraded)
    a.push_all(loop(1.6))
    assert entry not in texts(a.assemble().frames[0].degraded)


def test_a_bad_drivetrain_value_drops_that_loop_and_the_estimate_carries_on():
    a = assembler()
    a.push_all(loop(1.0))
    a.push(InputEvent("pose", 1.02, Pose2(math.nan, 0, 0)))
    a.push(InputEvent("chassis_speeds", 1.0202, ChassisSpeeds(1, 0, 0)))
    a.push_all(loop(1.04, x=0.04))
    result = a.assemble()
    assert [f.sample.timestamp_s for f in result.frames] == [1.0, 1.04]
    reasons = [p.describe() for p in result.problems]
    assert any(r.startswith("pose: expected a finite pose") for r in reasons)
    assert any("dropped" in r for r in reasons)
    assert "pose (invalid)" in texts(result.frames[-1].degraded)  # named for hold_s after the bad value
    a.push_all(loop(1.6))
    assert not any(e.startswith("pose") for e in texts(a.assemble().frames[-1].degraded))


def test_a_timestamp_that_repeats_or_goes_back_a_little_is_dropped_and_named():
    a = assembler()
    a.push_all(loop(1.0))
    a.push(InputEvent("yaw_rate", 0.9, 0.3))
    result = a.assemble()
    assert [p.name for p in result.problems] == ["yaw rate"]
    assert "goes backwards" in result.problems[0].reason
    assert result.frames[0].sample.yaw_rate_rad_per_s == 0.1


def test_the_same_value_delivered_twice_is_not_a_problem():
    a = assembler()
    a.push_all(loop(1.0))
    a.push_all(loop(1.0))  # a reconnect resends the last values
    result = a.assemble()
    assert len(result.frames) == 1 and result.problems == ()


def test_a_robot_clock_that_goes_back_resets_and_says_so():
    a = assembler()
    for i in range(5):
        a.push_all(loop(100.0 + 0.02 * i, yaw=0.4))
    a.assemble()
    a.push(InputEvent("pose", 0.5, Pose2(0, 0, 0)))
    a.push(InputEvent("chassis_speeds", 0.5, ChassisSpeeds(0, 0, 0)))
    frames = a.assemble().frames
    assert len(frames) == 1
    assert frames[0].clock_reset
    assert frames[0].sample.timestamp_s == 0.5
    assert frames[0].sample.yaw_rate_rad_per_s is None  # nothing from the old clock survives
    a.push_all(loop(0.52))
    assert not a.assemble().frames[0].clock_reset


def test_a_robot_program_restarted_a_moment_later_resets_though_its_clock_is_only_a_little_behind():
    """A robot process killed and started again on the same port: its clock is 0.14 s behind
    the last value seen, under clock_reset_s. Three loops in a row behind yet rising are a new
    clock, not stray values, so the estimate starts over instead of waiting for the old time."""
    a = assembler()
    for i in range(5):
        a.push_all(loop(5.72 + 0.02 * i, yaw=0.4))
    a.assemble()
    for i in range(3):
        a.push_all(loop(5.66 + 0.02 * i))
    result = a.assemble()
    assert [f.sample.timestamp_s for f in result.frames] == [5.70]
    assert result.frames[0].clock_reset and result.frames[0].sample.yaw_rate_rad_per_s == 0.1
    a.push_all(loop(5.72))
    assert not a.assemble().frames[0].clock_reset


def test_stray_values_stamped_a_little_back_do_not_reset():
    a = assembler()
    for i in range(5):
        a.push_all(loop(2.0 + 0.02 * i))
    a.assemble()
    for t in (2.01, 2.005, 2.03):  # behind, but not rising: stray values, not a new clock
        a.push(InputEvent("pose", t, Pose2(0, 0, 0)))
    a.push_all(loop(2.10))
    result = a.assemble()
    assert [f.sample.timestamp_s for f in result.frames] == [2.10]
    assert not result.frames[0].clock_reset
    assert sum("goes backwards" in p.reason for p in result.problems) == 3


def test_vision_becomes_an_observation_at_its_capture_time():
    a = assembler()
    a.push_all(loop(1.0))
    a.push(InputEvent("vision:front", 0.97, Pose2(1, 1, 0)))
    a.push_all(loop(1.02))
    frames = a.assemble().frames
    observations = [o for f in frames for o in f.observations]
    assert len(observations) == 1
    obs = observations[0]
    assert obs.timestamp_s == 0.97 and obs.pose == Pose2(1, 1, 0)
    assert obs.std_dev_m == 0.05 and obs.source == "vision front"


def test_absent_inputs_are_named_and_unknown_keys_rejected():
    a = assembler()
    a.push(InputEvent("pose", 1.0, Pose2(0, 0, 0)))
    a.push(InputEvent("chassis_speeds", 1.0, ChassisSpeeds(0, 0, 0)))
    a.push(InputEvent("vision:rear", 1.0, Pose2(0, 0, 0)))
    result = a.assemble()
    degraded = texts(result.frames[0].degraded)
    assert degraded["accelerometer"] == "no value received"
    assert not any(e.startswith("vision") for e in degraded)  # a camera with no tag in view sends nothing
    assert result.problems[0].describe() == "vision rear: not a configured input"


def test_no_sample_until_both_drivetrain_values_have_arrived():
    a = assembler()
    a.push(InputEvent("pose", 1.0, Pose2(0, 0, 0)))
    result = a.assemble()
    assert result.frames == ()
    assert "no chassis speeds yet" in result.problems[0].reason


def test_extension_inputs_are_validated_and_handed_over():
    a = assembler(extension_inputs={"Elevator/Position": "double"})
    a.push_all(loop(1.0))
    a.push(InputEvent("Elevator/Position", 1.001, 0.5))
    assert a.assemble().frames[0].inputs["Elevator/Position"] == 0.5
    a.push(InputEvent("Elevator/Position", 1.021, math.nan))
    a.push_all(loop(1.02))
    result = a.assemble()
    assert result.frames[0].inputs["Elevator/Position"] == 0.5
    assert texts(result.frames[0].degraded)["Elevator/Position (invalid)"].startswith("expected a finite number")
    with pytest.raises(ValueError, match="core inputs"):
        SampleAssembler(module_count=4, extension_inputs={"pose": "double"})


def test_offline_assembly_at_the_end_matches_live_assembly_per_batch():
    events = [e for i in range(20) for e in loop(2.0 + 0.02 * i, x=0.01 * i, yaw=0.01 * i)]
    live = assembler()
    live_frames = []
    for i in range(0, len(events), 5):
        live.push_all(events[i : i + 5])
        live_frames += live.assemble().frames
    offline = assembler()
    offline.push_all(events)
    assert offline.assemble().frames == tuple(live_frames)


def test_decode_wire_structs_types_and_sizes():
    pose = decode_wire("pose", 1.0, "struct:Pose2d", structs.encode_pose2d((1, 2, 3)))
    assert pose.value == Pose2(1, 2, 3)
    short = decode_wire("pose", 1.0, "struct:Pose2d", b"\0" * 16)
    assert short.value == Invalid("struct:Pose2d: expected 24 bytes, got 16")
    wrong = decode_wire("pose", 1.0, "double[]", [1.0, 2.0, 3.0])
    assert wrong.value == Invalid("wrong NT type: expected struct:Pose2d, got double[]", "wrong type")
    accel = decode_wire("acceleration", 1.0, "double[]", [0.5, -0.5])
    assert accel.value == Vector2(0.5, -0.5)
    assert isinstance(decode_wire("acceleration", 1.0, "double[]", [0.5]).value, Invalid)
    mods = decode_wire("module_states", 1.0, "struct:SwerveModuleState[]", structs.encode_module_states(MODULES))
    assert mods.value == MODULES


def test_limelight_capture_time_and_no_tag():
    ll = [3.0, 4.0, 0.0, 0.0, 0.0, 90.0, 35.0, 2.0, 0.5, 3.0, 0.1]
    event = decode_wire("vision:ll", 10.0, "double[]", ll, camera_kind="limelight")
    assert event.timestamp_s == pytest.approx(10.0 - 0.035)
    assert event.value == pytest.approx(Pose2(3.0, 4.0, math.pi / 2))
    no_tag = list(ll)
    no_tag[7] = 0.0
    assert decode_wire("vision:ll", 10.0, "double[]", no_tag, camera_kind="limelight") is None
    assert isinstance(decode_wire("vision:ll", 10.0, "double[]", ll[:5], camera_kind="limelight").value, Invalid)


def test_input_names():
    assert input_name("acceleration") == "accelerometer"
    assert input_name("vision:front") == "vision front"
    assert input_name("Elevator/Position") == "Elevator/Position"


def test_a_drivetrain_value_arriving_after_its_loop_updates_but_makes_no_second_sample():
    a = assembler()
    a.push(InputEvent("pose", 1.0, Pose2(0, 0, 0)))
    a.push(InputEvent("chassis_speeds", 0.98, ChassisSpeeds(0.5, 0, 0)))
    a.assemble()
    a.push(InputEvent("pose", 1.02, Pose2(0.1, 0, 0)))
    assert len(a.assemble().frames) == 1
    a.push(InputEvent("chassis_speeds", 1.0201, ChassisSpeeds(1.0, 0, 0)))  # the rest of loop 1.02
    assert a.assemble().frames == ()
    a.push(InputEvent("pose", 1.04, Pose2(0.2, 0, 0)))
    frames = a.assemble().frames
    assert [f.sample.timestamp_s for f in frames] == [1.04]
    assert frames[0].sample.robot_speeds == ChassisSpeeds(1.0, 0, 0)


def test_waiting_for_names_the_rest_of_a_loop_still_in_flight():
    a = assembler(optional_keys=("module_states", "acceleration", "yaw_rate"))
    a.push(InputEvent("pose", 1.0, Pose2(0, 0, 0)))
    # before the first loop every configured input but the cameras is expected
    assert a.waiting_for() == {"chassis_speeds", "module_states", "acceleration", "yaw_rate"}
    a.push_all(loop(1.0)[1:])
    assert a.waiting_for() == frozenset()
    a.assemble()
    assert a.waiting_for() == frozenset()
    a.push(InputEvent("pose", 1.02, Pose2(0, 0, 0)))
    assert a.waiting_for() == {"chassis_speeds", "module_states", "acceleration", "yaw_rate"}
    a.push_all(loop(1.02)[1:])
    assert a.waiting_for() == frozenset()


def test_vision_joins_the_first_loop_that_arrived_after_it_even_when_loops_bunch_up():
    a = assembler()
    a.push_all(loop(1.0))
    a.push(InputEvent("vision:front", 0.99, Pose2(1, 1, 0)))  # captured before loop 1.0, sent after it
    a.push_all(loop(1.02))
    frames = a.assemble().frames
    assert [len(f.observations) for f in frames] == [0, 1]
    a.push(InputEvent("vision:front", 1.03, Pose2(1, 1, 0)))
    assert a.assemble().frames == ()  # waits for the next loop
    a.push_all(loop(1.04))
    assert len(a.assemble().frames[0].observations) == 1


def test_the_assembler_rebuilds_values_as_their_input_kind_of_floats():
    a = SampleAssembler(module_count=2, optional_keys=("module_states",))
    for i in range(3):
        t = 1.0 + 0.02 * i
        a.push(InputEvent("pose", t, Pose2(1.0, -0.0, 3.0)))
        a.push(InputEvent("chassis_speeds", t, [1, 2.0, 0]))  # a list of ints: rebuilt as floats
        a.push(InputEvent("module_states", t, (ModuleState(1.0, 0.5), (2, 0.0))))
    a.push(InputEvent("pose", 1.1, Pose2(math.nan, 0.0, 0.0)))
    assembly = a.assemble()
    sample = assembly.frames[0].sample
    assert repr(sample.pose) == "Pose2(x_m=1.0, y_m=-0.0, heading_rad=3.0)"
    assert type(sample.robot_speeds) is ChassisSpeeds and type(sample.robot_speeds[0]) is float
    assert sample.robot_speeds == (1.0, 2.0, 0.0)
    assert sample.module_states == (ModuleState(1.0, 0.5), ModuleState(2.0, 0.0))
    assert all(type(m) is ModuleState for m in sample.module_states)
    assert any("expected a finite pose" in p.reason for p in assembly.problems)
