"""The one seam: timestamped input events in, one ``PhysicsSample`` per robot loop out.

Both the daemon (values drained from NetworkTables) and ``replay`` (values read from a .wpilog)
feed this same pure object, so a replay of a daemon recording reproduces what the daemon
published. It reads no clock, does no I/O and never raises on bad values: it validates, names
and drops them.

Interface
---------
``InputEvent(key, timestamp_s, value)`` holds one already-decoded plain value (types from
``core/types.py``) on the robot's clock, in seconds. Keys:

==================== ===================================== ==================================
key                  value                                  timestamp
==================== ===================================== ==================================
``pose``             ``Pose2`` (x m, y m, heading rad)      NT server time of the value
``chassis_speeds``   ``ChassisSpeeds`` (robot-relative)     NT server time
``module_states``    ``tuple[ModuleState, ...]``            NT server time
``acceleration``     ``Vector2`` robot frame, m/s^2         NT server time
``yaw_rate``         ``float`` rad/s                        NT server time
``battery_voltage``  ``float`` V                            NT server time
``total_current``    ``float`` A                            NT server time
``vision:<camera>``  ``Pose2``                              the capture time
an extension key     the extension's declared NT type       NT server time
==================== ===================================== ==================================

A value that could not even be decoded travels as ``Invalid(reason)``; ``decode_wire`` turns a
raw NT / wpilog value (bytes for structs, float, list ...) plus its type string into an event,
doing the struct decoding and the Limelight arithmetic (capture time = value time - latency ms at
[6]; tag count 0 at [7] is "no pose", so no event).

``push(event)`` queues events in arrival order; ``assemble()`` returns an ``Assembly`` with every
robot loop completed so far, as ``AssembledFrame`` objects, plus the ``InputProblem`` list (bad
values, with the input's name and the reason) met on the way. The daemon calls ``assemble()``
once per drain of its NT queues; an offline reader calls it once at the end, or at every
``BATCH_MARKER_ENTRY`` record of a daemon recording to reproduce the daemon's batches exactly.

Grouping (CONTRACT section 2): a pose or chassis-speeds value starts a robot loop at its time
``t``; a vision value (stamped with its capture time) joins the first loop whose drivetrain value
arrived after it, so feed events in arrival order (a recording's order); the other drivetrain value within ``loop_window_s`` joins it. Every other value whose time
is at most ``t + loop_window_s`` counts for that loop; values later than that wait for the next
loop; a drivetrain value of the other kind arriving after its loop was assembled only updates
the held value (it never makes a second sample with the same time). Each loop gives one sample
stamped ``t``; an input with no new value keeps its last good
one for up to ``hold_s`` (after that it is absent and named stale). A loop whose drivetrain value
is invalid gives no sample. A drivetrain time that jumps back by more than ``clock_reset_s``, or
``RESTART_LOOPS`` drivetrain values in a row behind the last one yet rising among themselves (a
robot program restarted a moment after it stopped, its clock only a little behind), is the
robot's clock restarting: everything held is forgotten and the next frame has ``clock_reset``.
"""

from __future__ import annotations

import math
import struct
from collections import deque
from dataclasses import dataclass, field
from itertools import accumulate, chain, islice, repeat
from operator import lt
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from physics_core.adapters import structs
from physics_core.core.health import DegradedInput
from physics_core.core.types import (
    ChassisSpeeds,
    ModuleState,
    PhysicsSample,
    Pose2,
    PoseObservation,
    Vector2,
    slot_setters,
)

__all__ = [
    "BATCH_MARKER_ENTRY",
    "CORE_KEYS",
    "AssembledFrame",
    "Assembly",
    "InputEvent",
    "InputProblem",
    "Invalid",
    "ModuleStateCombiner",
    "SampleAssembler",
    "decode_wire",
    "input_name",
]

#: A daemon recording's marker: one record after each batch the daemon assembled.
BATCH_MARKER_ENTRY = "/PhysicsCore/Batch"
#: Drivetrain values of one input in a row, each behind the last accepted one but rising, that
#: mean a new robot clock rather than stray values (3 loops, 60 ms at 50 Hz).
RESTART_LOOPS = 3

DRIVETRAIN_KEYS = ("pose", "chassis_speeds")
#: The core input keys; extension keys must not reuse them.
CORE_KEYS = (
    "pose",
    "chassis_speeds",
    "module_states",
    "acceleration",
    "yaw_rate",
    "battery_voltage",
    "total_current",
)
_SCALAR_KEYS = ("yaw_rate", "battery_voltage", "total_current")
#: An extension key with this prefix is a question robot code may never ask (a capability
#: request): its absence is normal, so ``degraded()`` never names it.
REQUEST_KEY_PREFIX = "request:"

#: key -> the name a person reads in Health/DegradedInputs and the logs.
_NAMES = {
    "pose": "pose",
    "chassis_speeds": "chassis speeds",
    "module_states": "module states",
    "acceleration": "accelerometer",
    "yaw_rate": "yaw rate",
    "battery_voltage": "battery voltage",
    "total_current": "total current",
}


def input_name(key: str) -> str:
    """``acceleration`` -> ``accelerometer``, ``vision:front`` -> ``vision front``."""
    if key.startswith("vision:"):
        return "vision " + key[len("vision:"):]
    return _NAMES.get(key, key)


@dataclass(frozen=True, slots=True)
class Invalid:
    """A value that arrived but cannot be used; ``reason`` says what was wrong with it and
    ``qualifier`` how health names it ("yaw rate (wrong type)")."""

    reason: str
    qualifier: str = "invalid"


@dataclass(frozen=True, slots=True)
class InputEvent:
    """One value of one input, on the robot's clock (seconds)."""

    key: str
    timestamp_s: float
    value: Any


@dataclass(frozen=True, slots=True)
class InputProblem:
    """A dropped value: which input, when, and why (one line)."""

    key: str
    timestamp_s: float
    reason: str

    @property
    def name(self) -> str:
        return input_name(self.key)

    def describe(self) -> str:
        return f"{self.name}: {self.reason}"


@dataclass(frozen=True, slots=True)
class AssembledFrame:
    """One robot loop: the sample, the observations that arrived with it, and the rest."""

    sample: PhysicsSample
    observations: tuple[PoseObservation, ...]
    #: latest good value of every non-core input (power, extension keys); None = not arrived.
    inputs: Mapping[str, Any]
    #: the inputs absent, invalid or stale at this loop's time
    degraded: tuple[DegradedInput, ...]
    #: True on the first frame after the robot's clock went back.
    clock_reset: bool = False


@dataclass(frozen=True, slots=True)
class Assembly:
    frames: tuple[AssembledFrame, ...]
    problems: tuple[InputProblem, ...]
    #: the degraded inputs at the last frame, when its frames do not hold them
    #: (``assemble_columns`` with a ``frame_type``); None otherwise
    last_degraded: tuple[DegradedInput, ...] | None = None


@dataclass
class _Held:
    value: Any
    timestamp_s: float


@dataclass
class _Loop:
    t_s: float
    kinds: set[str] = field(default_factory=set)
    bad: bool = False
    emitted: bool = False  # the loop already assembled: a late drivetrain value only updates
    first_order: int = 1 << 62  # arrival order of its first drivetrain value


def _finite(*values: float) -> bool:
    for v in values:
        if type(v) is float:
            if v - v != 0.0:  # inf - inf and nan - nan are nan; any finite float gives 0.0
                return False
        elif not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)):
            return False
    return True


_chain = chain.from_iterable
#: runs an iterator to its end, keeping nothing (the setters' maps)
_consume = deque(maxlen=0).extend


class DecodedFinite(list):
    """A column ``decode_batch`` made itself: times from integer microseconds, or values of the
    input's kind built from struct doubles it found finite (their sum finite). Every float in it is
    a float and finite, so ``assemble_columns`` does not check them again (a third of its time on
    a long recording); their order, kinds and module counts it still checks."""

    __slots__ = ()


def _all_finite_floats(values: Iterable[Any]) -> bool:
    """Every item a float (not an int, a bool or a numpy scalar) and finite; False too when their
    sum overflows (the caller then checks them one by one)."""
    items = list(values)
    if not set(map(type, items)) <= {float}:
        return False
    total = sum(items)
    return total - total == 0.0  # nan for a nan or an infinity among them


def _rising_finite_times(times: list[Any]) -> bool:
    """Every time a finite float, each later than the one before."""
    finite = type(times) is DecodedFinite or _all_finite_floats(times)
    return finite and all(map(lt, times, islice(times, 1, None)))


def _as_tuple(value: Any, length: int) -> tuple | None:
    if isinstance(value, (tuple, list)) and len(value) == length and _finite(*value):
        return tuple(float(v) for v in value)
    return None


def _as_kind(value: Any, kind: type, length: int) -> Any:
    """``kind(*floats)`` for ``length`` finite numbers, else None; a ``kind`` of finite floats
    already (a struct just decoded) is returned as it is, equal to the one rebuilt."""
    if type(value) is kind:
        for v in value:
            if type(v) is not float or v - v != 0.0:
                break
        else:
            return value
    numbers = _as_tuple(value, length)
    return kind(*numbers) if numbers else None


class SampleAssembler:
    """Validates input events and groups them into one sample per robot loop (see module doc).

    ``module_count``: modules the config's kinematics has (a state array of another length is
    dropped). ``cameras``: camera name -> pose standard deviation (m) for its observations.
    ``optional_keys``: the optional core inputs configured (absent ones are named).
    ``extension_inputs``: extension key -> declared NT type.
    """

    def __init__(
        self,
        *,
        module_count: int | None,
        cameras: Mapping[str, float] | None = None,
        optional_keys: Iterable[str] = (
            "module_states",
            "acceleration",
            "yaw_rate",
            "battery_voltage",
            "total_current",
        ),
        extension_inputs: Mapping[str, str] | None = None,
        loop_window_s: float = 0.008,
        hold_s: float = 0.5,
        clock_reset_s: float = 0.5,
        max_pending: int = 2000,
    ) -> None:
        if not (loop_window_s > 0 and hold_s > 0 and clock_reset_s > 0 and max_pending > 0):
            raise ValueError(
                "SampleAssembler: loop_window_s, hold_s, clock_reset_s and max_pending must be "
                f"positive, got {loop_window_s}, {hold_s}, {clock_reset_s}, {max_pending}"
            )
        self.module_count = module_count
        self.cameras = dict(cameras or {})
        self.extension_inputs = dict(extension_inputs or {})
        clash = sorted(set(self.extension_inputs) & set(CORE_KEYS))
        if clash or any(k.startswith("vision:") for k in self.extension_inputs):
            raise ValueError(
                f"SampleAssembler.extension_inputs: keys {clash or 'vision:*'} are core inputs; "
                "give extension inputs their own keys"
            )
        self.optional_keys = tuple(k for k in optional_keys if k in CORE_KEYS)
        self.loop_window_s = float(loop_window_s)
        self.hold_s = float(hold_s)
        self.clock_reset_s = float(clock_reset_s)
        self.max_pending = int(max_pending)
        self._configured = (
            DRIVETRAIN_KEYS
            + self.optional_keys
            + tuple(f"vision:{name}" for name in self.cameras)
            + tuple(self.extension_inputs)
        )
        #: every key ``push`` accepts
        self._known_keys = frozenset(self._configured)
        self._vision_keys = frozenset(f"vision:{name}" for name in self.cameras)
        self._frame_input_keys = ("battery_voltage", "total_current", *self.extension_inputs)
        #: (key, name in health, is a camera) of every input ``degraded()`` may name
        self._health_keys = tuple(
            (key, input_name(key), key.startswith("vision:"))
            for key in self._configured if not key.startswith(REQUEST_KEY_PREFIX)
        )
        self.reset()

    # --- state ---------------------------------------------------------------------------

    def reset(self) -> None:
        """Forget everything held (the robot restarted, or a replay starts over)."""
        self._pending: list[tuple[int, InputEvent]] = []
        self._order = 0
        self._held: dict[str, _Held] = {}
        self._last_time: dict[str, float] = {}
        self._last_value: dict[str, Any] = {}
        #: drivetrain key -> (values in a row behind its last accepted time, the latest of them)
        self._behind: dict[str, tuple[int, float]] = {}
        #: key -> (reason, time of the bad value, whether the latest value is still bad)
        self._invalid: dict[str, tuple[str, float, bool]] = {}
        self._problems: list[InputProblem] = []
        self._last_loop_s: float | None = None
        self._last_loop: _Loop | None = None
        self._last_members: frozenset[str] = frozenset()
        #: the inputs of the loop before the last one (waiting_for waits for what both had)
        self._members_before: frozenset[str] = frozenset()
        self._reset_pending = False

    @property
    def last_loop_s(self) -> float | None:
        """The time of the last loop assembled, robot clock (s); None before the first."""
        return self._last_loop_s

    # --- input ---------------------------------------------------------------------------

    def push(self, event: InputEvent) -> None:
        """Queue one event (arrival order). Bad values are dropped and named, never raised."""
        key, t = event.key, event.timestamp_s
        if key not in self._known_keys:
            self._problem(key, t if _finite(t) else math.nan, "not a configured input")
            return
        if type(t) is not float or t - t != 0.0:  # (the common case, a finite float, skips both)
            if not _finite(t):
                self._reject(key, math.nan, f"timestamp is not a finite number ({t!r})")
                return
            t = float(t)
        if key in DRIVETRAIN_KEYS:
            newest = self._newest_drivetrain_s()
            if newest is not None and t < newest - self.clock_reset_s:
                self._clock_went_back()
            elif self._behind_in_a_row(key, t) >= RESTART_LOOPS:
                self._clock_went_back()
        previous = self._last_time.get(key)
        if previous is not None and t <= previous:
            if t == previous and self._last_value.get(key) == event.value:
                return  # the same value delivered twice (a reconnect resends the last value)
            self._reject(key, t, f"timestamp repeats or goes backwards ({t:.6f} s after {previous:.6f} s)")
            return
        self._last_time[key] = t
        self._last_value[key] = event.value
        value = self._validate(key, event.value)
        if isinstance(value, Invalid):
            # Reported now; queued so its loop (a drivetrain loop gives no sample) and the
            # order of "invalid, then good again" follow the value times.
            self._reject(key, t, value.reason, value.qualifier)
        if len(self._pending) >= self.max_pending:
            _, dropped = self._pending.pop(0)
            self._problem(dropped.key, dropped.timestamp_s, "dropped: no drivetrain sample to attach it to")
        if value is not event.value or t is not event.timestamp_s:
            event = InputEvent(key, t, value)  # else the event is already what would be queued
        self._pending.append((self._order, event))
        self._order += 1

    def push_all(self, events: Iterable[InputEvent]) -> None:
        push = self.push
        for event in events:
            push(event)

    # --- output --------------------------------------------------------------------------

    def assemble(self) -> Assembly:
        """Every robot loop complete among the queued events, in time order, and the problems.

        Values join loops by their time; vision joins the first loop whose drivetrain value
        arrived after it (arrival order), because its time is the capture time, not its loop's.
        """
        # _pending is in arrival order, so a stable sort by time alone is (time, arrival) order
        items = sorted(self._pending, key=_event_time)
        cameras = self._vision_keys
        events = [item for item in items if item[1].key not in cameras]
        vision = sorted((item for item in items if item[1].key in cameras), key=_arrival)
        loops = self._find_loops(events)
        frames: list[AssembledFrame] = []
        index = 0
        consumed_until = 0
        seen = 0
        window_s, apply = self.loop_window_s, self._apply
        n_events, n_vision = len(events), len(vision)
        for loop in loops:
            end_s = loop.t_s + window_s
            start_s = loop.t_s - window_s
            observations: list[PoseObservation] = []
            members: set[str] = set()
            while seen < n_vision and vision[seen][0] < loop.first_order:
                apply(vision[seen][1], observations)
                seen += 1
            while index < n_events:
                event = events[index][1]
                if event.timestamp_s > end_s:
                    break
                if event.timestamp_s >= start_s:
                    members.add(event.key)
                apply(event, observations)
                index += 1
            consumed_until = index
            frame = self._frame(loop, observations)
            loop.emitted = True
            current = frozenset(members)
            # (with one loop known so far, it is also "the loop before": waiting_for)
            self._members_before = self._last_members if self._last_loop is not None else current
            self._last_loop = loop
            self._last_members = current
            if frame is not None:
                frames.append(frame)
        self._pending = sorted(events[consumed_until:] + vision[seen:], key=lambda item: item[0])
        problems = tuple(self._problems)
        self._problems = []
        return Assembly(tuple(frames), problems)

    def degraded(self, at_s: float | None = None) -> tuple[DegradedInput, ...]:
        """Every configured input absent, invalid or stale at ``at_s`` (default: the last loop's
        time), named as the core names its own (``accelerometer``, ``yaw rate (stopped)``,
        ``module states (wrong count)``), each with the reason for the log."""
        at_s = self._last_loop_s if at_s is None else at_s
        entries: list[DegradedInput] = []
        invalid, held_values = self._invalid, self._held
        for key, name, camera in self._health_keys:
            bad = invalid.get(key)
            # A bad value stays named for hold_s after it, so one that alternates with good
            # ones (every other loop dropped) is still seen in Health/DegradedInputs.
            if bad is not None and (bad[2] or (at_s is not None and at_s - bad[1] <= self.hold_s)):
                entries.append(DegradedInput(name, bad[0].qualifier, bad[0].reason))
                continue
            held = held_values.get(key)
            if held is None:
                if not camera:  # a camera seeing no tag sends nothing
                    entries.append(DegradedInput(name, None, "no value received"))
            elif at_s is not None and not camera and at_s - held.timestamp_s > self.hold_s:
                entries.append(DegradedInput(name, "stopped", f"last value {at_s - held.timestamp_s:.1f} s old"))
        return tuple(entries)

    # --- internals -----------------------------------------------------------------------

    def _newest_drivetrain_s(self) -> float | None:
        newest = None
        for k in DRIVETRAIN_KEYS:
            t = self._last_time.get(k)
            if t is not None and (newest is None or t > newest):
                newest = t
        loop_s = self._last_loop_s
        if loop_s is not None and (newest is None or loop_s > newest):
            newest = loop_s
        return newest

    def _behind_in_a_row(self, key: str, t: float) -> int:
        """How many values of this drivetrain input in a row (this one included) are behind its
        last accepted one while rising among themselves; 0 when this one is not behind."""
        previous = self._last_time.get(key)
        if previous is None or t >= previous:
            self._behind.pop(key, None)
            return 0
        count, last_t = self._behind.get(key, (0, -math.inf))
        count = count + 1 if t > last_t else 1
        self._behind[key] = (count, t)
        return count

    def _clock_went_back(self) -> None:
        dropped = len(self._pending)
        self.reset()
        self._reset_pending = True
        if dropped:
            self._problem("pose", math.nan, f"robot clock went back: {dropped} queued values dropped")

    def _problem(self, key: str, t: float, reason: str) -> None:
        self._problems.append(InputProblem(key, t, reason))

    def _reject(self, key: str, t: float, reason: str, qualifier: str = "invalid") -> None:
        self._invalid[key] = (Invalid(reason, qualifier), t, True)
        self._problem(key, t, reason)

    def _validate(self, key: str, value: Any) -> Any:
        if isinstance(value, Invalid):
            return value
        shape = _SHAPES.get(key) or (_SHAPES["pose"] if key in self._vision_keys else None)
        if shape is not None:  # pose, camera pose, chassis speeds, acceleration
            checked = _as_kind(value, shape[0], shape[1])
            return checked if checked else Invalid(f"{shape[2]}, got {_show(value)}")
        if key == "module_states":
            if not isinstance(value, (tuple, list)):
                return Invalid(f"expected a list of module states, got {_show(value)}")
            if self.module_count is not None and len(value) != self.module_count:
                return Invalid(f"expected {self.module_count} modules, got {len(value)}", "wrong count")
            if type(value) is tuple:  # just decoded: a tuple of ModuleStates of finite floats
                for state in value:
                    if type(state) is not ModuleState:
                        break
                    speed, angle = state
                    if type(speed) is not float or type(angle) is not float or speed - speed + angle - angle != 0.0:
                        break
                else:
                    return value
            states = []
            for i, state in enumerate(value):
                module = _as_kind(state, ModuleState, 2)
                if module is None:
                    return Invalid(f"module {i}: expected a finite (speed, angle), got {_show(state)}")
                states.append(module)
            return tuple(states)
        if key in _SCALAR_KEYS:
            if type(value) is float and value - value == 0.0:
                return value
            return float(value) if _finite(value) else Invalid(f"expected a finite number, got {_show(value)}")
        return _validate_declared(self.extension_inputs[key], value)

    def _find_loops(self, items: list[tuple[int, InputEvent]]) -> list[_Loop]:
        """The robot loops among queued (arrival order, event) pairs sorted by time."""
        loops: list[_Loop] = []
        last = self._last_loop
        if last is not None:
            loops.append(_Loop(last.t_s, set(last.kinds), emitted=True))
        for order, event in items:
            if event.key not in DRIVETRAIN_KEYS:
                continue
            current = loops[-1] if loops else None
            if (
                current is not None
                and event.key not in current.kinds
                and event.timestamp_s - current.t_s <= self.loop_window_s
            ):
                current.kinds.add(event.key)
            else:
                current = _Loop(event.timestamp_s, {event.key}, first_order=order)
                loops.append(current)
            current.first_order = min(current.first_order, order)
            if isinstance(event.value, Invalid) and not current.emitted:
                current.bad = True
        return [loop for loop in loops if not loop.emitted]

    def assemble_recording(self, events: Sequence[InputEvent]) -> Assembly | None:
        """For a fresh assembler, the ``Assembly`` that ``push_all(events)`` then ``assemble()``
        give (a recording read whole, without a daemon's batch markers), worked out per input
        rather than per event: the same frames, observations, degraded inputs and problems.

        It covers the common recording: every event a configured input's, on a finite float
        time rising for each input, with a value the input accepts as it is, and no robot clock
        reset. For anything else (a bad value, a repeat or a step back, a reset, more events than
        ``max_pending``, an assembler already used) it returns None and changes nothing: the
        caller then takes the general path, which names those. It never changes the assembler."""
        return self.assemble_columns(event_columns(events))

    def assemble_columns(
        self, columns: Mapping[str, tuple[list[int], list[float], list[Any]]], frame_type: type | None = None,
    ) -> Assembly | None:
        """``assemble_recording`` over the events given per input: key -> (each event's index in
        arrival order, its time, its value), as ``event_columns`` makes them (a recording's reader
        hands them over without making the events at all).

        ``frame_type``: a slots dataclass of (sample, observations, inputs), such as replay's
        ``ReplayFrame``, to make the frames as instead of ``AssembledFrame`` (what a replay keeps,
        without a degraded-inputs dict per frame: ``last_degraded`` holds the last frame's)."""
        if self._pending or self._last_loop is not None or self._held or self._problems:
            return None
        if sum(len(column[0]) for column in columns.values()) > self.max_pending:
            return None
        known = self._known_keys
        if not known.issuperset(columns):
            return None  # an input not configured: the general path names it
        orders: dict[str, list[int]] = {key: [] for key in known}
        times: dict[str, list[float]] = {}
        values: dict[str, list[Any]] = {}
        for key, (key_orders, key_times, key_values) in columns.items():
            if not key_orders:
                continue
            if not _rising_finite_times(key_times):
                return None
            checked = self._accepted_as_they_are(key, key_values)
            if checked is None:
                return None
            orders[key], times[key], values[key] = key_orders, key_times, checked
        # every drivetrain value: its time, arrival order and input (0 pose, 1 chassis speeds)
        present = [key for key in DRIVETRAIN_KEYS if key in times]
        if not present:
            return self._assemble_columns([], [], orders, times, values, frame_type)
        drive_t = np.concatenate([np.array(times[key], dtype=float) for key in present])
        drive_order = np.concatenate([np.array(orders[key], dtype=np.int64) for key in present])
        drive_key = np.concatenate([np.full(len(times[key]), DRIVETRAIN_KEYS.index(key)) for key in present])
        if not self._no_clock_reset(drive_t, drive_order):
            return None
        loop_times, first_orders = self._loops(drive_t, drive_order, drive_key)
        return self._assemble_columns(loop_times, first_orders, orders, times, values, frame_type)

    def _accepted_as_they_are(self, key: str, values: list[Any]) -> list[Any] | None:
        """``values`` as ``push`` queues them when every one is accepted (the same objects, for the
        core inputs: only values already of their input's exact type are taken here), else None."""
        shape = _SHAPES.get(key) or (_SHAPES["pose"] if key in self._vision_keys else None)
        if shape is not None:
            if set(map(type, values)) != {shape[0]}:
                return None
            return values if type(values) is DecodedFinite or _all_finite_floats(_chain(values)) else None
        if key == "module_states":
            count = self.module_count
            if set(map(type, values)) != {tuple} or (count is not None and set(map(len, values)) != {count}):
                return None
            if type(values) is DecodedFinite:
                return values  # (tuples of ModuleStates of finite floats, as decode_batch made them)
            states = list(_chain(values))
            if not set(map(type, states)) <= {ModuleState}:
                return None
            return values if _all_finite_floats(_chain(states)) else None
        if key in _SCALAR_KEYS:
            return values if _all_finite_floats(values) else None
        checked = [_validate_declared(self.extension_inputs[key], value) for value in values]
        for value in checked:
            if isinstance(value, Invalid):
                return None
        return checked

    def _no_clock_reset(self, drive_t: np.ndarray, drive_order: np.ndarray) -> bool:
        """True when no drivetrain value, in arrival order, is more than ``clock_reset_s`` behind
        the newest before it (with each input's times rising, the only reset ``push`` can see)."""
        in_arrival = drive_t[np.argsort(drive_order, kind="stable")]
        newest_before = np.maximum.accumulate(np.concatenate(([-math.inf], in_arrival[:-1])))
        return not bool(np.any(in_arrival < newest_before - self.clock_reset_s))

    def _loops(self, drive_t: np.ndarray, drive_order: np.ndarray, drive_key: np.ndarray) -> tuple[list, list]:
        """``_find_loops`` over every drivetrain value at once: (each loop's time, the arrival
        order of its first value). In (time, arrival) order, a value joins the loop just begun by
        the value before it when it is the other input and within ``loop_window_s`` of it; any
        other value begins a loop. So in a run of values that each could join the one before,
        every other one begins a loop: the first of the run, the third, ..."""
        by_time = np.lexsort((drive_order, drive_t))  # = sorted (time, order) pairs
        t, order, key = drive_t[by_time], drive_order[by_time], drive_key[by_time]
        count = len(t)
        could_join = np.zeros(count, dtype=bool)
        could_join[1:] = (key[1:] != key[:-1]) & (t[1:] - t[:-1] <= self.loop_window_s)
        index = np.arange(count)
        run_start = np.maximum.accumulate(np.where(could_join, 0, index))
        begins = (index - run_start) % 2 == 0
        joined = np.zeros(count, dtype=bool)
        joined[:-1] = ~begins[1:]  # the next value joined this one's loop
        first = np.where(joined, np.minimum(order, np.roll(order, -1)), order)
        return t[begins].tolist(), first[begins].tolist()

    def _assemble_columns(self, loop_times, first_orders, columns, times, values, frame_type=None) -> Assembly:
        """``assemble()``'s loop finding and frames (see there) over each input's (time, value)
        columns: the value an input holds at a loop is its last one at or before the loop's end.
        Which value each input holds at every loop, and whether it is stale there, is worked out
        per input over all loops at once (numpy's searchsorted is bisect_right; the times are the
        same doubles, so the same comparisons); only the frames are built loop by loop."""
        window_s, hold_s = self.loop_window_s, self.hold_s
        loop_t = np.array(loop_times, dtype=float)
        ends = loop_t + window_s  # = t + window_s for each loop, the same doubles
        n_loops = len(loop_times)
        # per held input: for each loop, 1 + the index of the value it holds (0: none yet), and
        # whether that value is older than hold_s there
        held_at: dict[str, list[int]] = {}
        held_index: dict[str, np.ndarray] = {}  # (held_at as arrays)
        stale_at: dict[str, np.ndarray] = {}
        for key in self._configured:
            if key not in times or key in self._vision_keys:
                continue
            key_times = np.array(times[key], dtype=float)
            at = np.searchsorted(key_times, ends, side="right")
            held_t = key_times[np.maximum(at - 1, 0)]
            stale_at[key] = (at > 0) & (loop_t - held_t > hold_s)
            held_index[key] = at
            held_at[key] = at.tolist()

        def column(key: str, fresh_only: bool) -> list:
            """The value ``key`` holds at each loop (None: none, or stale with ``fresh_only``):
            index 1 + i of [None, *values] is value i, 0 is None (a map in C, not a Python loop)."""
            at = held_index.get(key)
            if at is None:
                return [None] * n_loops
            if fresh_only:
                at = np.where(stale_at[key], 0, at)
            return list(map([None, *values[key]].__getitem__, at.tolist()))

        # degraded inputs: a frame with nothing stale names exactly the inputs with no value yet,
        # the same for every frame with the same such set (one tuple per set)
        health = [(key, name) for key, name, camera in self._health_keys if not camera]
        # (more than 62 inputs would overflow the mask: every frame then takes the full check)
        any_stale = np.full(n_loops, len(health) > 62, dtype=bool)
        absent_mask = np.zeros(n_loops, dtype=np.int64)
        for bit, (key, _) in enumerate(health[:62]):
            at = held_at.get(key)
            if at is None:
                absent_mask |= 1 << bit
            else:
                absent_mask |= np.where(np.asarray(at) == 0, 1 << bit, 0)
                any_stale |= stale_at[key]
        absent_list, stale_list = absent_mask.tolist(), any_stale.tolist()
        by_absent: dict[int, tuple[DegradedInput, ...]] = {}

        def degraded_at(k: int) -> tuple[DegradedInput, ...]:
            """``degraded()`` at loop ``k`` (one made from the held times when something is stale)."""
            if not stale_list[k]:
                template = by_absent.get(absent_list[k])
                if template is None:
                    mask = absent_list[k]
                    template = by_absent[mask] = tuple(
                        DegradedInput(name, None, "no value received")
                        for bit, (_, name) in enumerate(health) if mask >> bit & 1
                    )
                return template
            t = loop_times[k]
            entries: list[DegradedInput] = []
            for key, name in health:
                at = held_at.get(key)
                index = 0 if at is None else at[k]
                if not index:
                    entries.append(DegradedInput(name, None, "no value received"))
                elif t - times[key][index - 1] > hold_s:
                    entries.append(DegradedInput(name, "stopped", f"last value {t - times[key][index - 1]:.1f} s old"))
            return tuple(entries)

        # camera poses: each joins the first loop whose first drivetrain value arrived after it
        # (the loops take them in arrival order: loop k takes those that arrived before its first
        # drivetrain value and were not taken yet; a loop of a dropped sample takes them too, unused)
        vision = sorted((order, key) for key in self._vision_keys for order in columns[key])
        vision_at = {key: dict(zip(columns[key], zip(times[key], values[key]))) for key in self._vision_keys
                     if key in times}
        # each camera's first observation made (and checked) by PoseObservation itself; the rest
        # copy its checked std and source through the slot setters (the poses are checked Pose2s)
        seen_poses = []
        first_of: dict[str, PoseObservation] = {}
        new, (set_time, set_pose, set_std, set_source) = object.__new__, _OBSERVATION_SETTERS
        for order, key in vision:
            t_v, vision_pose = vision_at[key][order]
            first = first_of.get(key)
            if first is None:
                camera = key[len("vision:"):]
                observation = first_of[key] = PoseObservation(t_v, vision_pose, self.cameras[camera],
                                                              f"vision {camera}")
            else:
                observation = new(PoseObservation)  # = PoseObservation(t_v, vision_pose, std, source)
                set_time(observation, t_v)
                set_pose(observation, vision_pose)
                set_std(observation, first.std_dev_m)
                set_source(observation, first.source)
            seen_poses.append(observation)
        taken_until = np.searchsorted(np.array([order for order, _ in vision], dtype=np.int64),
                                      np.array(first_orders, dtype=np.int64), side="left")
        # loop k takes the poses from the most any loop before it took to its own taken_until
        taken_before = np.maximum.accumulate(np.concatenate(([0], taken_until)))[:-1]
        pose_at, speeds_at = column("pose", False), column("chassis_speeds", False)
        # the loops that make a sample (a pose and chassis speeds held), and the observations of each
        no_value = np.ones(n_loops, dtype=bool)
        no_pose = held_index["pose"] == 0 if "pose" in held_index else no_value
        no_speeds = held_index["chassis_speeds"] == 0 if "chassis_speeds" in held_index else no_value
        dropped = no_pose | no_speeds
        problems: list[InputProblem] = []
        no_pose_list = no_pose.tolist()
        for k in np.flatnonzero(dropped).tolist():
            t = loop_times[k]
            reason, key = ("no pose yet", "pose") if no_pose_list[k] else ("no chassis speeds yet", "chassis_speeds")
            problems.append(InputProblem(key, t, f"sample at {t:.3f} s dropped: {reason}"))
        kept: list[int] = np.flatnonzero(~dropped).tolist()
        observations: list[tuple[PoseObservation, ...]] = [()] * len(kept)
        position = (np.cumsum(~dropped) - 1).tolist()  # a kept loop's place among the kept
        begin, end = taken_before.tolist(), taken_until.tolist()
        for k in np.flatnonzero(~dropped & (taken_until > taken_before)).tolist():
            observations[position[k]] = tuple(seen_poses[begin[k]:end[k]])
        every = len(kept) == n_loops

        def at_kept(items: list) -> list:
            return items if every else [items[k] for k in kept]

        frame_inputs = self._frame_input_keys
        if any(key in held_at for key in frame_inputs):
            inputs = [dict(zip(frame_inputs, row))
                      for row in at_kept(list(zip(*[column(key, False) for key in frame_inputs])))]
        else:
            inputs = list(map(dict.copy, repeat(dict.fromkeys(frame_inputs), len(kept))))
        # every field of every sample and frame set by its slot setter over the whole column
        # (= PhysicsSample(t, pose, ...) and the frame, without the frozen __init__ or a Python loop)
        samples = list(map(object.__new__, repeat(PhysicsSample, len(kept))))
        sample_columns = (at_kept(loop_times), at_kept(pose_at), at_kept(speeds_at),
                          at_kept(column("module_states", True)), at_kept(column("acceleration", True)),
                          at_kept(column("yaw_rate", True)))
        for setter, field_values in zip(_SAMPLE_SETTERS, sample_columns):
            _consume(map(setter, samples, field_values))
        if frame_type is not None:
            frames = list(map(object.__new__, repeat(frame_type, len(kept))))
            setters = slot_setters(frame_type, "sample", "observations", "inputs")
            for setter, field_values in zip(setters, (samples, observations, inputs)):
                _consume(map(setter, frames, field_values))
            return Assembly(tuple(frames), tuple(problems), degraded_at(kept[-1]) if kept else ())
        frames = list(map(object.__new__, repeat(AssembledFrame, len(kept))))
        frame_columns = (samples, observations, inputs, [degraded_at(k) for k in kept], repeat(False))
        for setter, field_values in zip(_FRAME_SETTERS, frame_columns):
            _consume(map(setter, frames, field_values))
        return Assembly(tuple(frames), tuple(problems))

    def waiting_for(self) -> frozenset[str]:
        """Inputs the newest queued loop still lacks that each of the last two loops had (the rest
        of a loop still in flight). The daemon may wait a moment for them before ``assemble()``;
        an offline reader never needs to. Two loops, not one: an input that comes every other loop
        or every fifth (a slow sensor, a power reading at 10 Hz) is not in flight when it is
        missing, and waiting for it cost those loops the whole settle time."""
        drivetrain = [item for item in self._pending if item[1].key in DRIVETRAIN_KEYS]
        loops = self._find_loops(sorted(drivetrain, key=lambda item: (item[1].timestamp_s, item[0])))
        if not loops:
            return frozenset()
        if self._last_loop is None:
            # Before the first loop, every configured input (but cameras and requests) is expected.
            expected = frozenset(k for k in self._configured if not k.startswith(("vision:", REQUEST_KEY_PREFIX)))
        else:
            expected = self._last_members & self._members_before
        newest = loops[-1]
        present = {
            e.key for _, e in self._pending
            if newest.t_s - self.loop_window_s <= e.timestamp_s <= newest.t_s + self.loop_window_s
        }
        return expected - present

    def _apply(self, event: InputEvent, observations: list[PoseObservation]) -> None:
        key, value = event.key, event.value
        if isinstance(value, Invalid):
            self._invalid[key] = (value, event.timestamp_s, True)  # reported when pushed
            return
        bad = self._invalid.get(key)
        if bad is not None:
            self._invalid[key] = (bad[0], bad[1], False)
        self._held[key] = _Held(value, event.timestamp_s)
        if key in self._vision_keys:
            camera = key[len("vision:"):]
            observations.append(
                PoseObservation(event.timestamp_s, value, self.cameras[camera], f"vision {camera}")
            )

    def _fresh(self, key: str, t_s: float) -> Any:
        held = self._held.get(key)
        if held is None or t_s - held.timestamp_s > self.hold_s:
            return None
        return held.value

    def _frame(self, loop: _Loop, observations: list[PoseObservation]) -> AssembledFrame | None:
        pose = self._held.get("pose")
        speeds = self._held.get("chassis_speeds")
        if loop.bad or pose is None or speeds is None:
            reason = "its drivetrain value was invalid" if loop.bad else (
                "no pose yet" if pose is None else "no chassis speeds yet"
            )
            key = "pose" if pose is None or loop.bad else "chassis_speeds"
            self._problem(key, loop.t_s, f"sample at {loop.t_s:.3f} s dropped: {reason}")
            return None
        t = loop.t_s
        sample = PhysicsSample(
            timestamp_s=t,
            pose=pose.value,
            robot_speeds=speeds.value,
            module_states=self._fresh("module_states", t),
            robot_acceleration_mps2=self._fresh("acceleration", t),
            yaw_rate_rad_per_s=self._fresh("yaw_rate", t),
        )
        self._last_loop_s = t
        held = self._held
        inputs = {key: (held[key].value if key in held else None) for key in self._frame_input_keys}
        frame = AssembledFrame(
            sample=sample,
            observations=tuple(observations),
            inputs=inputs,
            degraded=self.degraded(t),
            clock_reset=self._reset_pending,
        )
        self._reset_pending = False
        return frame


#: The slot setters of the frames ``assemble_recording`` builds without the frozen __init__
#: (checked against the classes' field order at import).
_SAMPLE_SETTERS = slot_setters(PhysicsSample, "timestamp_s", "pose", "robot_speeds", "module_states",
                               "robot_acceleration_mps2", "yaw_rate_rad_per_s")
_OBSERVATION_SETTERS = slot_setters(PoseObservation, "timestamp_s", "pose", "std_dev_m", "source")
_FRAME_SETTERS = slot_setters(AssembledFrame, "sample", "observations", "inputs", "degraded", "clock_reset")

#: key -> (value type, number of fields, what a bad value is told it should be)
_SHAPES = {
    "pose": (Pose2, 3, "expected a finite pose (x, y, heading)"),
    "chassis_speeds": (ChassisSpeeds, 3, "expected finite speeds (vx, vy, omega)"),
    "acceleration": (Vector2, 2, "expected a finite (x, y) acceleration"),
}


def event_columns(events: Sequence[InputEvent]) -> dict[str, tuple[list[int], list[float], list[Any]]]:
    """Events per input, for ``SampleAssembler.assemble_columns``: key -> (each event's index in
    ``events``, its time, its value), in the order given."""
    columns: dict[str, tuple[list[int], list[float], list[Any]]] = {}
    for order, event in enumerate(events):
        column = columns.get(event.key)
        if column is None:
            column = columns[event.key] = ([], [], [])
        column[0].append(order)
        column[1].append(event.timestamp_s)
        column[2].append(event.value)
    return columns


def _event_time(item: tuple[int, InputEvent]) -> float:
    return item[1].timestamp_s


def _arrival(item: tuple[int, InputEvent]) -> int:
    return item[0]


def _validate_declared(nt_type: str, value: Any) -> Any:
    if nt_type in ("double", "float", "int"):
        return float(value) if _finite(value) else Invalid(f"expected a finite number, got {_show(value)}")
    if nt_type in ("double[]", "float[]", "int[]"):
        if isinstance(value, (tuple, list)) and _finite(*value):
            return tuple(float(v) for v in value)
        return Invalid(f"expected a list of finite numbers, got {_show(value)}")
    if nt_type == "boolean":
        return value if isinstance(value, bool) else Invalid(f"expected true or false, got {_show(value)}")
    if nt_type == "string":
        return value if isinstance(value, str) else Invalid(f"expected a string, got {_show(value)}")
    return value


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# --- from the wire ---------------------------------------------------------------------------

#: key -> the NT type strings accepted for it.
WIRE_TYPES: dict[str, tuple[str, ...]] = {
    "pose": ("struct:Pose2d",),
    "chassis_speeds": ("struct:ChassisSpeeds",),
    "module_states": ("struct:SwerveModuleState[]",),
    "acceleration": ("struct:Translation2d", "double[]"),
    "yaw_rate": ("double", "float"),
    "battery_voltage": ("double", "float"),
    "total_current": ("double", "float"),
}
LIMELIGHT_TYPES = ("double[]",)
_tuple_new = tuple.__new__


def _fast_floats(kind: type, count: int, fallback: Callable[[bytes], Any]) -> Callable[[bytes], Any]:
    """A decoder for ``count`` finite doubles (``kind`` of them, a NamedTuple); anything else,
    or a sum that overflows, goes to ``fallback`` (the ``structs`` decoder), which gives the value
    or raises with its reason."""
    size = 8 * count
    unpack = struct.Struct(f"<{count}d").unpack

    def decode(data: bytes) -> Any:
        if len(data) == size:
            values = unpack(data)
            total = sum(values)
            if total - total == 0.0:  # nan for a nan or an infinity among them
                return _tuple_new(kind, values)  # = kind(*values), without the NamedTuple's __new__
        return fallback(data)

    return decode


_ARRAY_UNPACKERS: dict[int, Callable[[bytes], tuple[float, ...]]] = {}
_ITER2 = struct.Struct("<2d").iter_unpack


def _fast_module_states(data: bytes) -> tuple[ModuleState, ...]:
    size = len(data)
    if size % 16 == 0 and size <= 1024:  # (64 modules: the unpacker cache stays small)
        unpack = _ARRAY_UNPACKERS.get(size)
        if unpack is None:
            unpack = _ARRAY_UNPACKERS[size] = struct.Struct(f"<{size // 8}d").unpack
        flat = unpack(data)
        total = sum(flat)
        if total - total == 0.0:  # nan for a nan or an infinity (an overflowed sum: the fallback)
            return tuple([_tuple_new(ModuleState, pair) for pair in _ITER2(data)])  # = ModuleState(*pair)
    return structs.decode_module_states(data)


#: (key, type) -> (value type, doubles per value) of the struct inputs ``decode_batch`` decodes;
#: 0 doubles per value: a whole number of module states, as many as the first payload holds.
_BATCH_STRUCTS = {
    ("pose", "struct:Pose2d"): (Pose2, 3),
    ("chassis_speeds", "struct:ChassisSpeeds"): (ChassisSpeeds, 3),
    ("acceleration", "struct:Translation2d"): (Vector2, 2),
    ("module_states", "struct:SwerveModuleState[]"): (ModuleState, 0),
}
#: (key, type) -> struct decoder, for the same core inputs one payload at a time: the
#: ``structs`` decoders' values for the usual payload, their errors for any other.
_STRUCT_DECODERS = {
    "struct:Pose2d": structs.decode_pose2d,
    "struct:ChassisSpeeds": structs.decode_chassis_speeds,
    "struct:Translation2d": structs.decode_translation2d,
}
_FAST_DECODERS = {
    key_type: _fast_module_states if per_value == 0 else _fast_floats(kind, per_value, _STRUCT_DECODERS[key_type[1]])
    for key_type, (kind, per_value) in _BATCH_STRUCTS.items()
}
#: (key, type) of the core scalar inputs, whose float payload is their value.
_PLAIN_SCALARS = frozenset((key, t) for key in _SCALAR_KEYS for t in ("double", "float"))
_NUMERIC_TYPES = ("double", "float", "int")


def wire_types(key: str, *, camera_kind: str = "pose2d", extension_type: str | None = None) -> tuple[str, ...]:
    """The NT type strings an input accepts."""
    if key.startswith("vision:"):
        return LIMELIGHT_TYPES if camera_kind == "limelight" else ("struct:Pose2d",)
    if key in WIRE_TYPES:
        return WIRE_TYPES[key]
    if extension_type in ("double", "float", "int"):
        return _NUMERIC_TYPES
    return (extension_type,) if extension_type else ()


def decode_wire(
    key: str,
    timestamp_s: float,
    type_string: str,
    payload: Any,
    *,
    camera_kind: str = "pose2d",
    extension_type: str | None = None,
) -> InputEvent | None:
    """A raw NT / wpilog value as an event: structs decoded, Limelight arrays unpacked, the wrong
    type or size as ``Invalid``. None for a Limelight frame that saw no tag (no pose, not bad)."""
    fast = _FAST_DECODERS.get((key, type_string))
    if fast is not None and type(payload) is bytes:  # the common case, as the general path does it
        try:
            return InputEvent(key, timestamp_s, fast(payload))
        except structs.StructDecodeError as error:
            return InputEvent(key, timestamp_s, Invalid(str(error)))
    if (key, type_string) in _PLAIN_SCALARS and type(payload) is float:
        return InputEvent(key, timestamp_s, payload)
    accepted = wire_types(key, camera_kind=camera_kind, extension_type=extension_type)
    if type_string not in accepted:
        return InputEvent(
            key, timestamp_s, Invalid(f"wrong NT type: expected {' or '.join(accepted)}, got {type_string}", "wrong type")
        )
    try:
        if type_string.startswith("struct:"):
            if not isinstance(payload, (bytes, bytearray, memoryview)):
                # a value queued under the topic's previous type (or a huge int: bytes(n) allocates n)
                return InputEvent(key, timestamp_s, Invalid(
                    f"{type_string}: expected raw bytes, got {type(payload).__name__} {_show(payload)}"))
            value: Any = structs.DECODERS[type_string](bytes(payload))
            if key == "acceleration":
                value = Vector2(*value)
            return InputEvent(key, timestamp_s, value)
        if key.startswith("vision:") and camera_kind == "limelight":
            return _limelight_event(key, timestamp_s, payload)
        if key == "acceleration":  # double[] of 2
            values = list(payload)
            if len(values) != 2:
                return InputEvent(key, timestamp_s, Invalid(f"expected double[] of 2, got {len(values)} values"))
            return InputEvent(key, timestamp_s, Vector2(*values))
        if isinstance(payload, (list, tuple)):
            return InputEvent(key, timestamp_s, tuple(payload))
        return InputEvent(key, timestamp_s, payload)
    except structs.StructDecodeError as error:
        return InputEvent(key, timestamp_s, Invalid(str(error)))
    except (TypeError, ValueError, KeyError) as error:
        # a payload whose shape does not fit its type string (not iterable, wrong arity ...)
        return InputEvent(key, timestamp_s, Invalid(
            f"{type_string}: cannot read {_show(payload)} ({type(error).__name__}: {error})"))


_new_object = object.__new__
_MICROS = 1e6
_set_event_key, _set_event_time, _set_event_value = slot_setters(InputEvent, "key", "timestamp_s", "value")


def batch_shape(key: str, type_string: str, camera_kind: str = "pose2d") -> tuple | None:
    """How ``decode_batch`` decodes this input's payloads (a recording's, all at once), or None
    for one it leaves to ``decode_wire`` value by value: a Limelight array (its event time
    depends on its payload), an extension input, an input under a type it does not accept."""
    if (key, type_string) in _PLAIN_SCALARS:
        return ("scalar", 1)
    if key.startswith("vision:"):
        return (Pose2, 3) if camera_kind != "limelight" and type_string == "struct:Pose2d" else None
    return _BATCH_STRUCTS.get((key, type_string))


def decode_batch(
    key: str, type_string: str, camera_kind: str, shape: tuple, records: Sequence[tuple[int, int, bytes]], events: list,
    columns: dict[str, tuple[list[int], list[float], list[Any]]] | None = None,
) -> bool:
    """Decode one input's recorded payloads together: ``records`` holds (index in ``events``,
    timestamp in integer us, payload bytes), and each index gets ``decode_wire``'s event for
    that payload. Structs of finite doubles of the usual size unpack in one call; an entry with
    any other payload (a NaN, a short one) goes to ``decode_wire`` value by value. False when a
    scalar payload is not one double or float: WPILib's reader refuses it (a damaged file).

    With ``columns`` (and ``key`` not in it yet), values decoded in one call are not made into
    events: ``columns[key]`` gets (the indexes, the times, the values) those events would hold."""
    slots, times_us, raws = zip(*records)
    kind, per_value = shape
    blob = b"".join(raws)
    sizes = set(map(len, raws))
    values: Sequence[Any] | None = None
    if kind == "scalar":
        size, code = (8, "d") if type_string == "double" else (4, "f")
        if sizes != {size}:
            return False
        values = struct.unpack(f"<{len(raws)}{code}", blob)  # the value is the float itself
    elif len(sizes) == 1:
        size = sizes.pop()
        if per_value == 0:  # module states: a tuple of as many ModuleStates as the payload holds
            per_value = size // 8 if size % 16 == 0 else -1
        if per_value > 0 and size == 8 * per_value:
            flat = struct.unpack(f"<{len(blob) // 8}d", blob)
            total = sum(flat)
            if total - total == 0.0:  # every double finite (an overflowing sum: one by one)
                # (map of tuple.__new__ over repeat(kind) = [kind(*numbers) ...] without a Python
                # loop; a third faster than map over partial(tuple.__new__, kind), no call in between)
                doubles = iter(flat)
                if kind is ModuleState:
                    states = map(_tuple_new, repeat(ModuleState), zip(doubles, doubles))
                    values = list(zip(*[states] * (per_value // 2)))
                else:
                    values = list(map(_tuple_new, repeat(kind), zip(*[doubles] * per_value)))
    if values is None:
        for slot, t_us, raw in records:
            events[slot] = decode_wire(key, t_us / 1e6, type_string, raw, camera_kind=camera_kind)
        return True
    times_s = DecodedFinite(map(_MICROS.__rtruediv__, times_us))  # = [t_us / 1e6 ...]
    if columns is not None and key not in columns:
        # (a scalar's doubles were not checked: a NaN yaw rate is the assembler's to drop)
        columns[key] = (list(slots), times_s, list(values) if kind == "scalar" else DecodedFinite(values))
        return True
    fill_events(key, slots, times_s, values, events)
    return True


def fill_events(key: str, slots: Sequence[int], times_s: Sequence[float], values: Sequence[Any], events: list) -> None:
    """``events[slot] = InputEvent(key, t, value)`` for each (slot, t, value), without the frozen
    __init__ (three slot setters)."""
    new, set_key, set_time, set_value = _new_object, _set_event_key, _set_event_time, _set_event_value
    for slot, t_s, value in zip(slots, times_s, values):
        event = new(InputEvent)  # = InputEvent(key, t_s, value)
        set_key(event, key)
        set_time(event, t_s)
        set_value(event, value)
        events[slot] = event


def _limelight_event(key: str, timestamp_s: float, payload: Any) -> InputEvent | None:
    reading = _limelight_reading(timestamp_s, list(payload))
    return None if reading is None else InputEvent(key, *reading)


def _limelight_reading(timestamp_s: float, values: Sequence[Any], finite: bool = False) -> tuple[float, Any] | None:
    """The one Limelight rule: (capture time s, ``Pose2`` or ``Invalid``) of a botpose array
    received at ``timestamp_s``; None for a frame that saw no tag. ``finite``: every value is
    already known to be a finite float (``limelight_readings`` checked the whole column)."""
    if len(values) < 8:
        return timestamp_s, Invalid(f"Limelight botpose: expected at least 8 values, got {len(values)}")
    if not finite and not _finite(*values[:8]):
        return timestamp_s, Invalid("Limelight botpose: holds a non-finite value")
    if values[7] <= 0:
        return None  # no tag in view: no pose this frame
    latency_s = values[6] / 1000.0
    if latency_s < 0:
        return timestamp_s, Invalid(f"Limelight botpose: negative latency {values[6]} ms")
    # (= Pose2(...), without the NamedTuple's __new__)
    return timestamp_s - latency_s, _tuple_new(Pose2, (float(values[0]), float(values[1]), math.radians(values[5])))


def limelight_readings(times_us: Sequence[int], payloads: Sequence[bytes]) -> list[tuple[float, Any] | None]:
    """``_limelight_reading`` of each recorded botpose payload (the bytes of a ``double[]``, a whole
    number of doubles each) at its integer-us time, as ``decode_wire`` reads them one by one: all
    payloads unpacked in one struct call, and their finiteness checked once over the column (a
    NaN anywhere, or a sum that overflows: each array checked on its own, as the one-by-one path)."""
    sizes = [len(payload) >> 3 for payload in payloads]
    flat = struct.unpack(f"<{sum(sizes)}d", b"".join(payloads))
    total = sum(flat)
    finite = total - total == 0.0  # nan for a nan or an infinity among them
    ends = list(accumulate(sizes))
    arrays = map(flat.__getitem__, map(slice, chain((0,), ends), ends))
    return list(map(_limelight_reading, map(_MICROS.__rtruediv__, times_us), arrays, repeat(finite)))


# --- per-module state topics -------------------------------------------------------------------

MODULE_STATE_TYPE = "struct:SwerveModuleState"
_UNPACK_STATE = struct.Struct("<2d").unpack
#: A module still silent this long after another module's first value is named (a loop's four
#: values arrive within one drain; this is the start-up grace, 5 loops at 50 Hz).
MODULE_MISSING_GRACE_S = 0.1
#: While a module stays silent, the "missing" value repeats this often (robot time), so the name
#: comes back after the assembler forgets everything at a robot clock reset.
MODULE_MISSING_REPEAT_S = 0.5


def module_names(count: int) -> list[str]:
    """The name a person reads for each module, kinematics order."""
    if count == 4:
        return ["front-left module", "front-right module", "back-left module", "back-right module"]
    return [f"module {i}" for i in range(count)]


class ModuleStateCombiner:
    """One ``struct:SwerveModuleState`` topic per module -> ``module_states`` events.

    The one rule for both the daemon (``NtInputs``) and a recording (``read_inputs``), so live and
    replay see the same events. Feed each module's values in arrival order (time order within a
    drain); the values sharing one timestamp make one event at that time (the assembler takes one
    value per input per time), given as soon as every module has a value at that time, else when
    a value with another time arrives (or at ``flush``). The event holds every module's latest
    good value; a value of the wrong type or size makes that time's event ``Invalid`` naming its
    module, and the module keeps its last good value. A module that has sent no usable value
    ``MODULE_MISSING_GRACE_S`` after another module's first is named in an ``Invalid`` event
    (``missing back-left module: ...``), repeated every ``MODULE_MISSING_REPEAT_S``; nothing is
    invented for it.

    ``name_missing=False`` leaves out the "missing" events (frames are the same either way): a
    recording's reader sees the whole file and names an absent module in its ``missing`` instead.
    """

    def __init__(self, topics: Sequence[str], *, name_missing: bool = True) -> None:
        self.topics = tuple(topics)
        self.names = module_names(len(self.topics))
        self.name_missing = name_missing
        self._latest: list[ModuleState | None] = [None] * len(self.topics)
        self._times_s: list[float | None] = [None] * len(self.topics)
        self._open_s: float | None = None  # the timestamp whose values are still being gathered
        self._bad: Invalid | None = None  # the first bad value at that timestamp, with its module
        self._partial_since_s: float | None = None
        self._last_missing_s: float | None = None

    def push(self, index: int, timestamp_s: float, type_string: str, payload: Any) -> tuple[InputEvent, ...]:
        """One value of module ``index``; the ``module_states`` events it completes (0, 1 or 2)."""
        done = self.push_states((index,), (timestamp_s,), (self._decode(type_string, payload),))
        return tuple([event for _, event in done]) if done else ()

    def push_states(
        self, indexes: Sequence[int], times_s: Sequence[float], states: Sequence[ModuleState | Invalid],
    ) -> list[tuple[int, InputEvent]]:
        """Decoded values (``decode_states``) of modules ``indexes`` at ``times_s``, in arrival order:
        the events they complete, each with the number (0-based) of the value that completed it.
        The grouping rule lives here alone; ``push`` is this for one value, a recording's reader
        gives it a whole column."""
        done: list[tuple[int, InputEvent]] = []
        open_s, bad, latest, times = self._open_s, self._bad, self._latest, self._times_s
        for number in range(len(states)):
            t_s, state = times_s[number], states[number]
            if open_s is not None and t_s != open_s:
                closed = self._close(open_s, bad)
                if closed:
                    done += [(number, event) for event in closed]
                bad = None
            open_s = t_s
            if isinstance(state, Invalid):
                if bad is None:
                    where = f"{self.names[indexes[number]]}, {self.topics[indexes[number]]}"
                    bad = Invalid(f"{state.reason} ({where})", state.qualifier)
                continue
            index = indexes[number]
            latest[index] = state
            times[index] = t_s
            if bad is None:
                for t in times:
                    if t != t_s:  # (None, or another time: a module still to come)
                        break
                else:  # every module at this time: no need to wait
                    done += [(number, event) for event in self._close(t_s, None)]
                    open_s = None
        self._open_s, self._bad = open_s, bad
        return done

    def flush(self) -> tuple[InputEvent, ...]:
        """The event still being gathered (at the end of a recording)."""
        if self._open_s is None:
            return ()
        t_s, bad = self._open_s, self._bad
        self._open_s = self._bad = None
        return self._close(t_s, bad)

    def missing(self) -> list[int]:
        """The modules that have sent no usable value yet."""
        return [i for i, state in enumerate(self._latest) if state is None]

    def _close(self, t_s: float, bad: Invalid | None) -> tuple[InputEvent, ...]:
        """The event of the values gathered at ``t_s`` (``bad``: the first bad one)."""
        if bad is not None:
            return (InputEvent("module_states", t_s, bad),)
        latest = self._latest
        if None in latest:
            return self._missing(t_s) if self.name_missing else ()
        self._partial_since_s = self._last_missing_s = None
        return (InputEvent("module_states", t_s, tuple(latest)),)

    def _missing(self, t_s: float) -> tuple[InputEvent, ...]:
        since = self._partial_since_s
        if since is None or t_s < since or (self._last_missing_s is not None and t_s < self._last_missing_s):
            self._partial_since_s, self._last_missing_s = t_s, None  # the first, or the clock went back
            return ()
        if t_s - since < MODULE_MISSING_GRACE_S - 1e-9:  # (1e-9: 0.6 - 0.5 < 0.1 in floats)
            return ()
        if self._last_missing_s is not None and t_s - self._last_missing_s < MODULE_MISSING_REPEAT_S - 1e-9:
            return ()
        self._last_missing_s = t_s
        absent = self.missing()
        which = ", ".join(self.names[i] for i in absent)
        topics = ", ".join(self.topics[i] for i in absent)
        return (InputEvent("module_states", t_s, Invalid(
            f"missing {which}: {topics} sent no usable value; module states are not used rather than invented",
            f"missing {which}")),)

    @staticmethod
    def decode_states(type_strings: Sequence[str], payloads: Sequence[Any]) -> list[ModuleState | Invalid]:
        """Each value as ``push`` decodes it (``_decode``): when every one is 16 bytes of a
        ``struct:SwerveModuleState`` and their doubles' sum is finite (so each is), all unpacked in
        one struct call; any other column value by value, so a bad one keeps its reason."""
        if (set(type_strings) == {MODULE_STATE_TYPE} and set(map(type, payloads)) == {bytes}
                and set(map(len, payloads)) == {16}):
            flat = struct.unpack(f"<{2 * len(payloads)}d", b"".join(payloads))
            total = sum(flat)
            if total - total == 0.0:  # nan for a nan or an infinity (an overflowed sum: value by value)
                doubles = iter(flat)
                return list(map(_tuple_new, repeat(ModuleState), zip(doubles, doubles)))  # = ModuleState(*pair)
        return list(map(ModuleStateCombiner._decode, type_strings, payloads))

    @staticmethod
    def _decode(type_string: str, payload: Any) -> ModuleState | Invalid:
        if type(payload) is bytes and len(payload) == 16 and type_string == MODULE_STATE_TYPE:
            pair = _UNPACK_STATE(payload)
            total = pair[0] + pair[1]
            if total - total == 0.0:  # both finite (nan for a nan, an infinity or an overflow)
                return _tuple_new(ModuleState, pair)  # = decode_module_states(payload)[0]
        if type_string != MODULE_STATE_TYPE:
            return Invalid(f"wrong NT type: expected {MODULE_STATE_TYPE}, got {type_string}", "wrong type")
        if not isinstance(payload, (bytes, bytearray, memoryview)):
            return Invalid(f"{MODULE_STATE_TYPE}: expected raw bytes, got {type(payload).__name__} {_show(payload)}")
        if len(payload) != 16:
            return Invalid(f"{MODULE_STATE_TYPE}: expected 16 bytes, got {len(payload)}")
        try:
            return structs.decode_module_states(bytes(payload))[0]
        except structs.StructDecodeError as error:
            return Invalid(str(error).replace("SwerveModuleState[]", "SwerveModuleState"))
