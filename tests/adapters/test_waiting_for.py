"""SampleAssembler.waiting_for: the daemon waits only for inputs that come every loop, never for one
that comes every other or every fifth loop (it waited the whole settle time for those loops)."""

from __future__ import annotations

from physics_core.adapters.assembly import SampleAssembler
from physics_core.adapters.events import InputEvent
from physics_core.core.types import ChassisSpeeds, Pose2, Vector2

LOOP_S = 0.02


def _loop(k: int) -> list[InputEvent]:
    t = 100.0 + LOOP_S * k
    events = [
        InputEvent("pose", t, Pose2(0.01 * k, 0.0, 0.0)),
        InputEvent("chassis_speeds", t, ChassisSpeeds(0.5, 0.0, 0.0)),
        InputEvent("acceleration", t, Vector2(0.1, 0.0)),
    ]
    if k % 5 == 0:
        events.append(InputEvent("battery_voltage", t, 12.3))  # a 10 Hz power reading
    if k % 2 == 0:
        events.append(InputEvent("total_current", t, 40.0 + k % 7))  # every other loop
    return events


def test_only_every_loop_inputs_are_waited_for():
    assembler = SampleAssembler(module_count=None, optional_keys=("acceleration", "battery_voltage", "total_current"))
    frames = 0
    for k in range(60):
        loop = _loop(k)
        assembler.push(loop[0])  # the loop's first value, the rest still in flight
        waiting = assembler.waiting_for()
        if k == 0:
            # Before any loop: every configured input is expected once.
            assert waiting == {"chassis_speeds", "acceleration", "battery_voltage", "total_current"}
        elif k >= 2:
            assert waiting == {"chassis_speeds", "acceleration"}, k
        assembler.push_all(loop[1:])
        if k != 1:  # (loop 1 is compared with loop 0 alone, which had the slow inputs)
            assert assembler.waiting_for() == frozenset(), k  # the whole loop is in: no wait
        frames += len(assembler.assemble().frames)
    assert frames >= 59


def test_an_input_that_stops_is_no_longer_waited_for_after_two_loops():
    assembler = SampleAssembler(module_count=None, optional_keys=("acceleration",))
    for k in range(10):
        loop = [e for e in _loop(k) if e.key in ("pose", "chassis_speeds") or k < 5]
        assembler.push(loop[0])
        waiting = assembler.waiting_for()
        if 2 <= k <= 5:
            assert "acceleration" in waiting, k
        if k >= 7:
            assert waiting == {"chassis_speeds"}, k
        assembler.push_all(loop[1:])
        assembler.assemble()


def test_after_a_clock_reset_only_the_new_clocks_loops_count():
    """The loops before a robot reboot say nothing about what the new run sends: with one loop
    known since the reset, its inputs are the ones waited for."""
    assembler = SampleAssembler(module_count=None, optional_keys=("acceleration",))
    for k in range(5):  # before the reboot: no accelerometer
        loop = [e for e in _loop(k) if e.key != "acceleration"]
        assembler.push(loop[0])
        assembler.waiting_for()  # as the daemon asks, every step
        assembler.push_all(loop[1:])
        assembler.assemble()
    rebooted = [InputEvent(e.key, e.timestamp_s - 90.0, e.value) for e in _loop(0)]
    assembler.push_all(rebooted)
    assert assembler.assemble().frames[0].clock_reset
    following = [InputEvent(e.key, e.timestamp_s - 90.0, e.value) for e in _loop(1)]
    assembler.push(following[0])
    assert assembler.waiting_for() == {"chassis_speeds", "acceleration"}
