"""Jam or intake? Motor signals alone cannot tell, so only a piece sensor decides.

A jam and a successful intake draw the same current at the same zero speed. ``JamDetector`` calls a
stall once the mechanism has been commanded, drawing at least the stall current and moving no
faster than the stall velocity for the hold time; then a piece sensor says ACQUIRED or JAMMED, and
without one it reports STALLED and leaves the decision to you rather than guessing.
"""

from __future__ import annotations

import enum
import math

from physics_core.core.numerics import java_format
from physics_core.errors import ConfigurationError

__all__ = ["JamDetector", "JamState"]


class JamState(enum.Enum):
    OK = "OK"  # moving, or not commanded
    ACQUIRED = "ACQUIRED"  # stalled with a piece held
    JAMMED = "JAMMED"  # stalled with no piece
    STALLED = "STALLED"  # stalled, and no piece sensor to say why


class JamDetector:
    """Stall classification for one mechanism; velocity in the mechanism's units, current in A."""

    def __init__(
        self,
        name: str,
        stall_current_a: float = 30.0,
        stall_velocity: float = 1.0,
        hold_s: float = 0.25,
        has_piece_sensor: bool = False,
    ) -> None:
        if name is None or not str(name).strip():
            raise ConfigurationError("JamDetector.name: a mechanism name is required, got a blank name")
        if not (stall_current_a > 0.0):
            raise ConfigurationError(f"JamDetector({name}).stall_current_a: must be > 0, got {stall_current_a!r}")
        if not (stall_velocity >= 0.0):
            raise ConfigurationError(f"JamDetector({name}).stall_velocity: must be >= 0, got {stall_velocity!r}")
        if not (hold_s >= 0.0):
            raise ConfigurationError(f"JamDetector({name}).hold_s: must be >= 0, got {hold_s!r}")
        self._name = str(name)
        self._stall_current_a = float(stall_current_a)
        self._stall_velocity = float(stall_velocity)
        self._hold_s = float(hold_s)
        self._has_sensor = bool(has_piece_sensor)
        self._stall_start_s: float | None = None
        self._last_timestamp_s = 0.0
        self._state = JamState.OK

    @property
    def name(self) -> str:
        return self._name

    def update(
        self, timestamp_s: float, current_a: float, velocity: float, commanded: bool, piece_held: bool | None = None
    ) -> JamState:
        """One loop: robot time (s), current (A), velocity, whether it is being driven, and the
        piece sensor's reading (required when the detector has a sensor)."""
        if self._has_sensor and piece_held is None:
            raise ValueError(f"JamDetector({self._name}).update: this detector has a piece sensor; pass piece_held")
        self._last_timestamp_s = timestamp_s
        stalling = (
            bool(commanded)
            and math.isfinite(current_a)
            and math.isfinite(velocity)
            and abs(current_a) >= self._stall_current_a
            and abs(velocity) <= self._stall_velocity
        )
        if not stalling:
            self._stall_start_s = None
            self._state = JamState.OK
            return self._state
        if self._stall_start_s is None:
            self._stall_start_s = timestamp_s
        if timestamp_s - self._stall_start_s < self._hold_s:
            self._state = JamState.OK  # a start-up current spike, not a stall yet
        elif not self._has_sensor:
            self._state = JamState.STALLED
        else:
            self._state = JamState.ACQUIRED if piece_held else JamState.JAMMED
        return self._state

    def state(self) -> JamState:
        return self._state

    def is_jammed(self) -> bool:
        return self._state is JamState.JAMMED

    def has_acquired(self) -> bool:
        return self._state is JamState.ACQUIRED

    def stall_duration_s(self) -> float:
        if self._stall_start_s is None:
            return 0.0
        return max(0.0, self._last_timestamp_s - self._stall_start_s)

    def reset(self) -> None:
        """Clear the stall and the state; the last timestamp is kept."""
        self._stall_start_s = None
        self._state = JamState.OK

    def describe(self) -> str:
        d = java_format(self.stall_duration_s(), 2)
        if self._state is JamState.ACQUIRED:
            return f"{self._name}: piece acquired (stalled {d} s)"
        if self._state is JamState.JAMMED:
            return f"{self._name}: JAMMED - stalled {d} s with no piece"
        if self._state is JamState.STALLED:
            return f"{self._name}: stalled {d} s - no piece sensor configured, cannot tell jam from acquisition"
        return f"{self._name}: running normally"
