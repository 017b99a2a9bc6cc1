"""The NT4 output side: every ``TelemetryValue`` as a topic under the output root.

Publishers are created on a value's first appearance (a topic with no source is never
published) and kept for the life of the service, because a garbage-collected publisher
unpublishes its topic. Struct values go out as raw bytes under their ``struct:`` type string,
with their schemas registered once; scalars carry the NT ``unit`` property. A value that is not
finite is never sent: it is skipped and reported back to the caller.
"""

from __future__ import annotations

import math
import struct
from typing import Iterable

import ntcore

from physics_core.adapters import structs
from physics_core.core.telemetry import TelemetryValue

__all__ = ["OUTPUT_OPTIONS", "NtOutputs", "is_finite_value"]

#: Every frame's value goes out, repeats included (latched values are re-sent each loop).
OUTPUT_OPTIONS = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True)


def is_finite_value(nt_type: str, value: object) -> bool:
    """False for anything that would put a NaN or infinity (or garbage) on the wire."""
    if nt_type == "double":
        return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if nt_type == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    if nt_type == "boolean":
        return isinstance(value, bool)
    if nt_type == "string":
        return isinstance(value, str)
    if nt_type == "string[]":
        return isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value)
    if nt_type == "double[]" or nt_type.startswith("struct:"):
        if not isinstance(value, (list, tuple)):
            return False
        flat = [v for s in value for v in s] if nt_type.endswith("[]") and value and isinstance(value[0], (list, tuple)) else value
        return all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in flat
        )
    return False


_NUMBER_TYPES = frozenset((float, int))
_STRING_TYPES = frozenset((str,))


def _numbers_ok(value: object) -> bool:
    """A flat tuple or list of plain finite floats and ints: the hot path's exact check (anything
    else, a float subclass or a nested array, goes to ``is_finite_value``)."""
    return (
        (value.__class__ is tuple or value.__class__ is list)
        and _NUMBER_TYPES.issuperset(map(type, value))
        and all(map(math.isfinite, value))
    )


# One writer per NT type: check the value (fast paths for the plain types the core makes, the
# full ``is_finite_value`` otherwise), set it, and say whether it went out.


def _write_double(publisher, v, time_us: int) -> bool:
    if v.__class__ is float:
        if not math.isfinite(v):
            return False
    elif not is_finite_value("double", v):
        return False
    publisher.setDouble(float(v), time_us)
    return True


def _write_int(publisher, v, time_us: int) -> bool:
    if v.__class__ is not int and not is_finite_value("int", v):
        return False
    v = int(v)
    if not -(1 << 63) <= v < (1 << 63):
        return False  # an NT int is 64-bit: a larger one cannot go out
    publisher.setInteger(v, time_us)
    return True


def _write_boolean(publisher, v, time_us: int) -> bool:
    if v is not True and v is not False:
        return False
    publisher.setBoolean(v, time_us)
    return True


def _write_string(publisher, v, time_us: int) -> bool:
    if v.__class__ is not str and not is_finite_value("string", v):
        return False
    publisher.setString(v, time_us)
    return True


def _write_string_array(publisher, v, time_us: int) -> bool:
    if not (
        (v.__class__ is list or v.__class__ is tuple) and _STRING_TYPES.issuperset(map(type, v))
    ) and not is_finite_value("string[]", v):
        return False
    publisher.setStringArray(list(v), time_us)
    return True


def _write_double_array(publisher, v, time_us: int) -> bool:
    if not _numbers_ok(v):
        if not is_finite_value("double[]", v):
            return False
        if v and isinstance(v[0], (list, tuple)):
            v = [x for row in v for x in row]  # the flat array is_finite_value checked
    publisher.setDoubleArray([float(x) for x in v], time_us)
    return True


def _struct_writer(nt_type: str):
    encode = structs.ENCODERS[nt_type]

    def write(publisher, v, time_us: int) -> bool:
        if not _numbers_ok(v) and not is_finite_value(nt_type, v):
            return False
        publisher.setRaw(encode(v), time_us)
        return True

    return write


_WRITERS = {
    "double": _write_double,
    "int": _write_int,
    "boolean": _write_boolean,
    "string": _write_string,
    "string[]": _write_string_array,
    "double[]": _write_double_array,
}


class NtOutputs:
    """Publishes telemetry under ``root`` (``/Catalyst/Physics``) and flushes once per frame."""

    def __init__(self, inst: ntcore.NetworkTableInstance, root: str) -> None:
        if not root.startswith("/") or root.endswith("/"):
            raise ValueError(f"NtOutputs.root: must start with '/' and not end with one, got {root!r}")
        self.inst = inst
        self.root = root
        #: suffix -> (NT type, publisher, writer), made on the topic's first finite value
        self._publishers: dict[str, tuple[str, ntcore.GenericPublisher, object]] = {}
        self._schemas: set[str] = set()

    @property
    def topics(self) -> dict[str, str]:
        """Full topic name -> NT type, for every topic published so far."""
        return {f"{self.root}/{suffix}": entry[0] for suffix, entry in self._publishers.items()}

    def _entry(self, value: TelemetryValue):
        """The (type, publisher, writer) of a suffix seen for the first time, or None for a type
        this adapter cannot publish."""
        nt_type = value.nt_type
        if nt_type.startswith("struct:"):
            type_name = structs.struct_type_name(nt_type)
            if type_name not in structs.SCHEMAS or nt_type not in structs.ENCODERS:
                return None
            writer = _struct_writer(nt_type)
            for nested, schema in structs.schema_closure(type_name):
                if nested not in self._schemas:
                    self.inst.addSchema(f"struct:{nested}", "structschema", schema)
                    self._schemas.add(nested)
        else:
            writer = _WRITERS.get(nt_type)
            if writer is None:
                return None
        properties = {"unit": value.unit} if value.unit else {}
        topic = self.inst.getTopic(f"{self.root}/{value.suffix}")
        entry = (nt_type, topic.genericPublishEx(nt_type, properties, OUTPUT_OPTIONS), writer)
        self._publishers[value.suffix] = entry
        return entry

    def publish(self, values: Iterable[TelemetryValue], time_us: int) -> list[str]:
        """Set every value, stamped ``time_us`` (local NT time; 0 = now). Returns the suffixes
        skipped: not finite, an unknown type, a type that changed since the first frame, or a
        value NT cannot carry (an int past 64 bits, a string that is not valid UTF-8)."""
        skipped: list[str] = []
        publishers = self._publishers
        for value in values:
            suffix = value.suffix
            entry = publishers.get(suffix)
            if entry is None:
                # A topic is announced only once it has a finite value to carry.
                if not is_finite_value(value.nt_type, value.value):
                    skipped.append(suffix)
                    continue
                entry = self._entry(value)
                if entry is None:
                    skipped.append(suffix)
                    continue
            elif entry[0] != value.nt_type:
                skipped.append(suffix)
                continue
            try:
                sent = entry[2](entry[1], value.value, time_us)
            except (TypeError, ValueError, OverflowError, struct.error):
                sent = False  # a shape or encoding the wire cannot carry: skipped, not a crash
            if not sent:
                skipped.append(suffix)
        return skipped

    def renew(self) -> None:
        """Drop every publisher so the next frame creates them afresh. ntcore ignores a value
        stamped earlier than its topic's last one, so after the robot clock goes back the old
        publishers would silently swallow every new frame."""
        self._publishers.clear()

    def flush(self) -> None:
        """Send this frame now (one flush per frame: the robot gets it now, not at the next NT tick)."""
        self.inst.flush()

    def close(self) -> None:
        self._publishers.clear()
