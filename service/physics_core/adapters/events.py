"""What the seam takes: one input value as an ``InputEvent``, the input keys and their names.

The NT adapter (``adapters/nt/inputs.py``) and the recording reader
(``adapters/recordings/wpilog_reader.py``) make these events through ``adapters/wire.py`` and
``adapters/module_states.py``; ``adapters/assembly.py`` groups them into samples. This module
imports none of them: every one of them imports it, and the readers never import the assembler.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = [
    "CORE_KEYS",
    "DRIVETRAIN_KEYS",
    "REQUEST_KEY_PREFIX",
    "InputEvent",
    "Invalid",
    "finite",
    "input_name",
    "show",
]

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
#: An extension key with this prefix is a question robot code may never ask (a capability
#: request): its absence is normal, so the assembler's ``degraded()`` never names it.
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


def show(value: Any) -> str:
    """A value as a reason quotes it: its repr, cut to 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def finite(*values: Any) -> bool:
    """Every value a finite int or float (a bool is not a number here)."""
    for v in values:
        if type(v) is float:  # nearly every value: one check instead of three
            if not math.isfinite(v):
                return False
        elif not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            return False
    return True
