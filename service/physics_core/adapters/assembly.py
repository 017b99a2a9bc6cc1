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

A value that could not even be decoded travels as ``Invalid(reason)``. ``adapters/wire.py``
(``decode_wire``) turns a raw NT / wpilog value plus its type string into an event, and
``adapters/module_states.py`` combines per-module state topics into ``module_states`` events.

``push(event)`` queues events in arrival order; ``assemble()`` returns an ``Assembly`` with every
robot loop completed so far, as ``AssembledFrame`` objects, plus the ``InputProblem`` list (bad
values, with the input's name and the reason) met on the way. The daemon calls ``assemble()``
once per drain of its NT queues; an offline reader calls it once at the end, or at every
batch marker (``BATCH_MARKER_ENTRY``) of a daemon recording to reproduce the daemon's batches exactly.

Grouping (CONTRACT section 2): a pose or chassis-speeds value starts a robot loop at its time
``t``; a vision value (stamped with its capture time) joins the first loop whose drivetrain value
arrived after it, so feed events in arrival order (a recording's order); the other drivetrain
value within ``loop_window_s`` joins it. Every other value whose time is at most ``t + loop_window_s`` counts for that loop; values later than that wait for the next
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
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

from physics_core.adapters.events import (
    CORE_KEYS,
    DRIVETRAIN_KEYS,
    REQUEST_KEY_PREFIX,
    InputEvent,
    Invalid,
    finite,
    input_name,
    show,
)
from physics_core.core.health import DegradedInput
from physics_core.core.types import ChassisSpeeds, ModuleState, PhysicsSample, Pose2, PoseObservation, Vector2

__all__ = ["AssembledFrame", "Assembly", "InputProblem", "SampleAssembler"]

#: Drivetrain values of one input in a row, each behind the last accepted one but rising, that
#: mean a new robot clock rather than stray values (3 loops, 60 ms at 50 Hz).
RESTART_LOOPS = 3
_SCALAR_KEYS = ("yaw_rate", "battery_voltage", "total_current")
_FLOATS = {float}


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
    """What one ``assemble()`` gives: the robot loops completed, and the values dropped on the way."""

    frames: tuple[AssembledFrame, ...]
    problems: tuple[InputProblem, ...]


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


def _as_kind(value: Any, kind: type, length: int) -> Any:
    """``kind(*floats)`` of a tuple or list of ``length`` finite numbers, else None; a value that
    already is a ``kind`` of floats (decoded from a struct) is kept, not built again."""
    if type(value) is kind and {*map(type, value)} == _FLOATS:
        return value if finite(*value) else None
    if isinstance(value, (tuple, list)) and len(value) == length and finite(*value):
        return kind(*map(float, value))
    return None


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
        #: key -> (the bad value, its time, whether the latest value is still bad)
        self._invalid: dict[str, tuple[Invalid, float, bool]] = {}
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
            self._problem(key, t if finite(t) else math.nan, "not a configured input")
            return
        if not finite(t):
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
            return checked if checked else Invalid(f"{shape[2]}, got {show(value)}")
        if key == "module_states":
            if not isinstance(value, (tuple, list)):
                return Invalid(f"expected a list of module states, got {show(value)}")
            if self.module_count is not None and len(value) != self.module_count:
                return Invalid(f"expected {self.module_count} modules, got {len(value)}", "wrong count")
            states = []
            kept = type(value) is tuple
            for i, state in enumerate(value):
                module = _as_kind(state, ModuleState, 2)
                if module is None:
                    return Invalid(f"module {i}: expected a finite (speed, angle), got {show(state)}")
                states.append(module)
                kept = kept and module is state
            return value if kept else tuple(states)  # a decoded tuple of ModuleStates as it is
        if key in _SCALAR_KEYS:
            return float(value) if finite(value) else Invalid(f"expected a finite number, got {show(value)}")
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


#: key -> (value type, number of fields, what a bad value is told it should be)
_SHAPES = {
    "pose": (Pose2, 3, "expected a finite pose (x, y, heading)"),
    "chassis_speeds": (ChassisSpeeds, 3, "expected finite speeds (vx, vy, omega)"),
    "acceleration": (Vector2, 2, "expected a finite (x, y) acceleration"),
}


def _event_time(item: tuple[int, InputEvent]) -> float:
    return item[1].timestamp_s


def _arrival(item: tuple[int, InputEvent]) -> int:
    return item[0]


def _validate_declared(nt_type: str, value: Any) -> Any:
    if nt_type in ("double", "float", "int"):
        return float(value) if finite(value) else Invalid(f"expected a finite number, got {show(value)}")
    if nt_type in ("double[]", "float[]", "int[]"):
        if isinstance(value, (tuple, list)) and finite(*value):
            return tuple(map(float, value))
        return Invalid(f"expected a list of finite numbers, got {show(value)}")
    if nt_type == "boolean":
        return value if isinstance(value, bool) else Invalid(f"expected true or false, got {show(value)}")
    if nt_type == "string":
        return value if isinstance(value, str) else Invalid(f"expected a string, got {show(value)}")
    return value

