"""The match the FMS says the robot is in, from the ``/FMSInfo`` table robot code publishes
(WPILib's DriverStation): what names a recording once the match is known."""

from __future__ import annotations

import math

import ntcore

from physics_core.adapters.recordings.retention import FMS_ATTACHED_BIT, MATCH_TYPE_LETTERS

__all__ = ["FmsMatchWatcher"]

_TOPICS = ("EventName", "MatchType", "MatchNumber", "FMSControlData")


class FmsMatchWatcher:
    """Reads ``/FMSInfo``; ``match()`` is (event, match type, match number) while the FMS is
    attached and names a match, else None. Integers arrive as int (WPILib 2024 on) or double
    (older robot code); both are read."""

    def __init__(self, inst: ntcore.NetworkTableInstance) -> None:
        self._subs = {name: inst.getTopic(f"/FMSInfo/{name}").genericSubscribe() for name in _TOPICS}

    def _value(self, name: str):
        value = self._subs[name].get()
        return value.value() if value.isValid() else None

    def match(self) -> tuple[str, int, int] | None:
        event, kind, number, control = (self._value(name) for name in _TOPICS)
        numbers = (kind, number, control)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in numbers):
            return None
        if not int(control) & FMS_ATTACHED_BIT or int(kind) not in MATCH_TYPE_LETTERS or int(number) <= 0:
            return None
        return (event if isinstance(event, str) else ""), int(kind), int(number)

    def close(self) -> None:
        """Drop the subscribers (a generic subscriber is released when its last reference goes)."""
        self._subs.clear()
