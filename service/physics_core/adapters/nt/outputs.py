"""The NT4 output side: every ``TelemetryValue`` as a topic under the output root.

Publishers are created on a value's first appearance (a topic with no source is never
published) and kept for the life of the service, because a garbage-collected publisher
unpublishes its topic. Struct values go out as raw bytes under their ``struct:`` type string,
with their schemas registered once; scalars carry the NT ``unit`` property. A value that is not
finite is never sent: it is skipped and reported back to the caller.
"""

from __future__ import annotations

import math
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


class NtOutputs:
    """Publishes telemetry under ``root`` (``/Catalyst/Physics``) and flushes once per frame."""

    def __init__(self, inst: ntcore.NetworkTableInstance, root: str) -> None:
        if not root.startswith("/") or root.endswith("/"):
            raise ValueError(f"NtOutputs.root: must start with '/' and not end with one, got {root!r}")
        self.inst = inst
        self.root = root
        self._publishers: dict[str, tuple[str, ntcore.GenericPublisher]] = {}
        self._schemas: set[str] = set()

    @property
    def topics(self) -> dict[str, str]:
        """Full topic name -> NT type, for every topic published so far."""
        return {f"{self.root}/{suffix}": nt_type for suffix, (nt_type, _) in self._publishers.items()}

    def _publisher(self, value: TelemetryValue) -> ntcore.GenericPublisher | None:
        known = self._publishers.get(value.suffix)
        if known is not None:
            return known[1] if known[0] == value.nt_type else None
        if value.nt_type.startswith("struct:"):
            type_name = structs.struct_type_name(value.nt_type)
            if type_name not in structs.SCHEMAS or value.nt_type not in structs.ENCODERS:
                return None
            for nested, schema in structs.schema_closure(type_name):
                if nested not in self._schemas:
                    self.inst.addSchema(f"struct:{nested}", "structschema", schema)
                    self._schemas.add(nested)
        properties = {"unit": value.unit} if value.unit else {}
        topic = self.inst.getTopic(f"{self.root}/{value.suffix}")
        publisher = topic.genericPublishEx(value.nt_type, properties, OUTPUT_OPTIONS)
        self._publishers[value.suffix] = (value.nt_type, publisher)
        return publisher

    def publish(self, values: Iterable[TelemetryValue], time_us: int) -> list[str]:
        """Set every value, stamped ``time_us`` (local NT time; 0 = now). Returns the suffixes
        skipped: not finite, an unknown type, or a type that changed since the first frame."""
        skipped: list[str] = []
        for value in values:
            if not is_finite_value(value.nt_type, value.value):
                skipped.append(value.suffix)
                continue
            publisher = self._publisher(value)
            if publisher is None:
                skipped.append(value.suffix)
                continue
            nt_type = value.nt_type
            v = value.value
            if nt_type == "double":
                publisher.setDouble(float(v), time_us)
            elif nt_type == "int":
                publisher.setInteger(int(v), time_us)
            elif nt_type == "boolean":
                publisher.setBoolean(v, time_us)
            elif nt_type == "string":
                publisher.setString(v, time_us)
            elif nt_type == "double[]":
                publisher.setDoubleArray([float(x) for x in v], time_us)
            elif nt_type == "string[]":
                publisher.setStringArray(list(v), time_us)
            else:
                publisher.setRaw(structs.ENCODERS[nt_type](v), time_us)
        return skipped

    def renew(self) -> None:
        """Drop every publisher so the next frame creates them afresh. ntcore ignores a value
        stamped earlier than its topic's last one, so after the robot clock goes back the old
        publishers would silently swallow every new frame."""
        self._publishers.clear()

    def flush(self) -> None:
        """Send this frame now (one flush per frame: ~0.3 ms to the robot instead of a tick)."""
        self.inst.flush()

    def close(self) -> None:
        self._publishers.clear()
