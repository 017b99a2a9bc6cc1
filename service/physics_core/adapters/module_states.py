"""Per-module state topics (``[inputs] module_state_topics``) combined into ``module_states`` events.

One ``struct:SwerveModuleState`` topic per module replaces the ``SwerveModuleState[]`` topic; the
daemon's ``NtInputs`` and the recording reader both combine them through ``ModuleStateCombiner``,
so live and replay see the same events.
"""

from __future__ import annotations

from typing import Any, Sequence

from physics_core.adapters import structs
from physics_core.adapters.events import InputEvent, Invalid, show
from physics_core.config import module_names
from physics_core.core.types import ModuleState

__all__ = ["MODULE_MISSING_GRACE_S", "MODULE_MISSING_REPEAT_S", "MODULE_STATE_TYPE", "ModuleStateCombiner",
           "module_names"]

MODULE_STATE_TYPE = "struct:SwerveModuleState"
#: A module still silent this long after another module's first value is named (a loop's four
#: values arrive within one drain; this is the start-up grace, 5 loops at 50 Hz).
MODULE_MISSING_GRACE_S = 0.1
#: While a module stays silent, the "missing" value repeats this often (robot time), so the name
#: comes back after the assembler forgets everything at a robot clock reset.
MODULE_MISSING_REPEAT_S = 0.5


class ModuleStateCombiner:
    """One ``struct:SwerveModuleState`` topic per module -> ``module_states`` events.

    Feed each module's values in arrival order (time order within a drain); the values sharing
    one timestamp make one event at that time (the assembler takes one value per input per time),
    given as soon as every module has a value at that time, else when a value with another time
    arrives (or at ``flush``). The event holds every module's latest good value; a value of the
    wrong type or size makes that time's event ``Invalid`` naming its module, and the module keeps
    its last good value. A module that has sent no usable value ``MODULE_MISSING_GRACE_S`` after
    another module's first is named in an ``Invalid`` event (``missing back-left module: ...``),
    repeated every ``MODULE_MISSING_REPEAT_S``; nothing is invented for it.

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
        done: tuple[InputEvent, ...] = ()
        if self._open_s is not None and timestamp_s != self._open_s:
            done = self._close(self._open_s, self._bad)
            self._bad = None
        self._open_s = timestamp_s
        state = self._decode(type_string, payload)
        if isinstance(state, Invalid):
            if self._bad is None:
                self._bad = Invalid(f"{state.reason} ({self.names[index]}, {self.topics[index]})", state.qualifier)
            return done
        self._latest[index] = state
        self._times_s[index] = timestamp_s
        if self._bad is None and all(t == timestamp_s for t in self._times_s):
            # every module has a value at this time: no need to wait for another time
            done += self._close(timestamp_s, None)
            self._open_s = None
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
    def _decode(type_string: str, payload: Any) -> ModuleState | Invalid:
        if type_string != MODULE_STATE_TYPE:
            return Invalid(f"wrong NT type: expected {MODULE_STATE_TYPE}, got {type_string}", "wrong type")
        if not isinstance(payload, (bytes, bytearray, memoryview)):
            return Invalid(f"{MODULE_STATE_TYPE}: expected raw bytes, got {type(payload).__name__} {show(payload)}")
        if len(payload) != 16:
            return Invalid(f"{MODULE_STATE_TYPE}: expected 16 bytes, got {len(payload)}")
        try:
            return structs.decode_module_states(bytes(payload))[0]
        except structs.StructDecodeError as error:
            return Invalid(str(error).replace("SwerveModuleState[]", "SwerveModuleState"))
