"""The NT4 input side: subscribe to every configured input and drain every value each cycle.

Each input is a generic subscriber (any type), so a value published under the wrong type still
arrives and is named, instead of silently returning a default as a typed subscriber does.
Struct values arrive as raw bytes and are decoded by ``adapters/structs.py`` through
``assembly.decode_wire``, which rejects a wrong size with its reason. Server timestamps
(microseconds on the robot's clock) become seconds here, once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, NamedTuple, Sequence

import ntcore

from physics_core.adapters.assembly import InputEvent, decode_wire

__all__ = ["INPUT_OPTIONS", "InputSpec", "NtInputs", "RawValue", "input_specs"]

#: Deliver every value (send-all, a deep queue, a 10 ms server period), repeats included.
INPUT_OPTIONS = ntcore.PubSubOptions(
    sendAll=True, keepDuplicates=True, pollStorage=100, periodic=0.01
)


@dataclass(frozen=True, slots=True)
class InputSpec:
    """One subscribed topic: the assembler key, the topic, and how to decode it."""

    key: str
    topic: str
    camera_kind: str = "pose2d"
    extension_type: str | None = None


class RawValue(NamedTuple):
    """A value as it came off the wire, kept for ``--record``."""

    topic: str
    type_string: str
    server_time_us: int
    payload: object


def input_specs(config, extension_topics: Sequence = ()) -> list[InputSpec]:
    """The inputs a config asks for (CONTRACT section 3), plus the extensions' topics."""
    specs = []
    for key in ("pose", "chassis_speeds", "module_states", "acceleration", "yaw_rate",
                "battery_voltage", "total_current"):
        topic = config.input_topic(key)
        if topic:
            specs.append(InputSpec(key, topic))
    for camera in config.vision:
        specs.append(InputSpec(f"vision:{camera.name}", camera.topic, camera_kind=camera.kind))
    for topic in extension_topics:
        specs.append(InputSpec(topic.key, topic.topic, extension_type=topic.nt_type))
    return specs


class NtInputs:
    """Generic subscribers for every input; ``drain()`` returns what arrived since the last call."""

    def __init__(self, inst: ntcore.NetworkTableInstance, specs: Sequence[InputSpec]) -> None:
        self.inst = inst
        self.specs = tuple(specs)
        # Held for the life of the service: a dropped subscriber stops receiving. Cameras are
        # drained first: a drain cannot tell arrival order across topics, and a pose captured
        # before a loop's drivetrain value belongs with that loop (the assembler's rule).
        ordered = sorted(self.specs, key=lambda spec: not spec.key.startswith("vision:"))
        self._subs = [
            (spec, inst.getTopic(spec.topic).genericSubscribe(INPUT_OPTIONS)) for spec in ordered
        ]
        self._listeners: list[ntcore.NetworkTableListener] = []

    def on_value(self, callback: Callable[[], None]) -> None:
        """Call ``callback`` (on an ntcore thread) whenever any input value arrives."""
        mask = ntcore.EventFlags.kValueAll
        for _, sub in self._subs:
            self._listeners.append(
                ntcore.NetworkTableListener.createListener(sub, mask, lambda _event: callback())
            )

    def drain(self) -> tuple[list[InputEvent], list[RawValue]]:
        """Every value received since the last drain, as events (and as raw values)."""
        events: list[InputEvent] = []
        raw: list[RawValue] = []
        for spec, sub in self._subs:
            queue = sub.readQueue()
            if not queue:
                continue
            type_string = sub.getTopic().getTypeString()
            for value in queue:
                if value.type() == ntcore.NetworkTableType.kUnassigned:
                    continue  # the announcement of a topic, not a value
                server_us = value.server_time()
                payload = value.value()
                raw.append(RawValue(spec.topic, type_string, server_us, payload))
                event = decode_wire(
                    spec.key,
                    server_us / 1e6,
                    type_string,
                    payload,
                    camera_kind=spec.camera_kind,
                    extension_type=spec.extension_type,
                )
                if event is not None:
                    events.append(event)
        return events, raw

    def close(self) -> None:
        """Close the listeners (a live listener at exit aborts the process) and drop subscribers."""
        for listener in self._listeners:
            listener.close()
        self._listeners.clear()
        self._subs.clear()
