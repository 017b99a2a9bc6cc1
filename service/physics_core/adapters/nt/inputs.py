"""The NT4 input side: subscribe to every configured input and drain every value each cycle.

Each input is a generic subscriber (any type), so a value published under the wrong type still
arrives and is named, instead of silently returning a default as a typed subscriber does.
Struct values arrive as raw bytes and are decoded by ``adapters/structs.py`` through
``adapters/wire.py``'s ``decode_wire``, which rejects a wrong size with its reason. Server timestamps
(microseconds on the robot's clock) become seconds here, once.

Per-module state topics (``[inputs] module_state_topics``) replace the ``SwerveModuleState[]``
topic, as in replay: each drain's per-module values are taken in time order through the same
``ModuleStateCombiner`` the recording reader uses, and kept raw in that order for ``--record``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Sequence

import ntcore
import wpiutil.sync as wpi_sync

from physics_core.adapters.events import InputEvent
from physics_core.adapters.module_states import ModuleStateCombiner
from physics_core.adapters.wire import decode_wire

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
    #: kinematics index of a per-module state topic (key ``module_states``); -1 for the others
    module_index: int = -1


class RawValue(NamedTuple):
    """A value as it came off the wire, kept for ``--record``."""

    topic: str
    type_string: str
    server_time_us: int
    payload: object


def input_specs(config, extension_topics: Sequence = ()) -> list[InputSpec]:
    """The inputs a config asks for (CONTRACT section 3), plus the extensions' topics."""
    specs = []
    per_module = tuple(getattr(config, "module_state_topics", ()) or ())
    for key in ("pose", "chassis_speeds", "module_states", "acceleration", "yaw_rate",
                "battery_voltage", "total_current"):
        topic = config.input_topic(key)
        if key == "module_states" and per_module:
            # one topic per module instead of the array (replay reads them the same way)
            specs.extend(InputSpec(key, t, module_index=i) for i, t in enumerate(per_module))
        elif topic:
            specs.append(InputSpec(key, topic))
    for camera in config.vision:
        specs.append(InputSpec(f"vision:{camera.name}", camera.topic, camera_kind=camera.kind))
    for topic in extension_topics:
        specs.append(InputSpec(topic.key, topic.topic, extension_type=topic.nt_type))
    return specs


def _type_now(type_strings: list[str], topics: list, index: int) -> str:
    """A topic's type string read now and kept: it was announced before the type poller listened
    (or not yet seen)."""
    type_strings[index] = topics[index].getTypeString()
    return type_strings[index]


def _values(queues: list, subs: list, type_strings: list[str], topics: list):
    """(spec, type string, server time us, payload) of every value in the drained ``queues``,
    queue by queue in arrival order; a topic's announcement (no value) is left out."""
    for index, queue in enumerate(queues):
        if not queue:
            continue
        spec = subs[index][0]
        type_string = type_strings[index] or _type_now(type_strings, topics, index)
        for value in queue:
            payload = value.value()
            if payload is not None:
                yield spec, type_string, value.server_time(), payload


class NtInputs:
    """Generic subscribers for every input; ``drain()`` returns what arrived since the last call.

    The loop waits on the subscribers' own handles (ntcore signals a subscriber's handle when a
    value joins its queue, repeats of a robot standing still included), so no listener makes an
    event object per value that only wakes the loop: a drain reads each queue and nothing else.
    """

    def __init__(self, inst: ntcore.NetworkTableInstance, specs: Sequence[InputSpec]) -> None:
        self.inst = inst
        self.specs = tuple(specs)
        # Held for the life of the service: a dropped subscriber stops receiving. Cameras are
        # drained first: a drain cannot tell arrival order across topics, and a pose captured
        # before a loop's drivetrain value belongs with that loop (the assembler's rule).
        whole = [spec for spec in self.specs if spec.module_index < 0]
        ordered = sorted(whole, key=lambda spec: not spec.key.startswith("vision:"))
        self._subs = [
            (spec, inst.getTopic(spec.topic).genericSubscribe(INPUT_OPTIONS)) for spec in ordered
        ]
        modules = sorted((spec for spec in self.specs if spec.module_index >= 0), key=lambda spec: spec.module_index)
        if [spec.module_index for spec in modules] != list(range(len(modules))):
            raise ValueError(
                f"NtInputs: per-module specs must be indexed 0..{len(modules) - 1}, "
                f"got {[spec.module_index for spec in modules]}"
            )
        self._module_subs = [
            (spec, inst.getTopic(spec.topic).genericSubscribe(INPUT_OPTIONS)) for spec in modules
        ]
        self.combiner = ModuleStateCombiner([spec.topic for spec in modules]) if modules else None
        self._wake_handle: int | None = None
        self._wait_handles: list[int] = []
        # Each topic's type string, read once and again only when a topic is (re)announced, not
        # looked up at every queue read. ntcore queues an announcement's event here before that
        # topic's next value, so a drain that reads this poller after the value queues labels
        # every value with the type current after its read, as a lookup there would.
        self._topics = [sub.getTopic() for _, sub in self._subs]
        self._module_topics = [sub.getTopic() for _, sub in self._module_subs]
        self._type_strings = [topic.getTypeString() for topic in self._topics]
        self._module_type_strings = [topic.getTypeString() for topic in self._module_topics]
        self._topic_poller: ntcore.NetworkTableListenerPoller | None = ntcore.NetworkTableListenerPoller(inst)
        announce = ntcore.EventFlags.kPublish | ntcore.EventFlags.kUnpublish | ntcore.EventFlags.kProperties
        for _, sub in self._subs + self._module_subs:
            self._topic_poller.addListener(sub, announce)

    def _refresh_types(self) -> None:
        """Re-read every input's type string (a topic was announced, unpublished or changed)."""
        self._type_strings = [topic.getTypeString() for topic in self._topics]
        self._module_type_strings = [topic.getTypeString() for topic in self._module_topics]

    def enable_wait(self) -> None:
        """Make ``wait()`` usable: it waits on every subscriber's handle (a C++ signal, so a value
        wakes the loop with no Python call on an ntcore thread) and on an event for ``wake()``."""
        if self._wake_handle is not None:
            return
        self._wake_handle = wpi_sync.createEvent(False, False)
        # robotpy binds a subscriber's NT handle as _m_subHandle (GenericSubscriber has no getter)
        self._wait_handles = [sub._m_subHandle for _, sub in self._subs + self._module_subs]
        self._wait_handles.append(self._wake_handle)

    def wait(self, timeout_s: float) -> bool:
        """Block (GIL released) until an input value arrives, ``wake()`` is called or
        ``timeout_s`` passes; True unless it timed out. The wait reads no value: they stay queued
        for ``drain()``, so call it after every wait."""
        if not self._wait_handles:
            raise RuntimeError("NtInputs.wait: call enable_wait() first (or the inputs are closed)")
        _, timed_out = wpi_sync.waitForObjects(self._wait_handles, max(0.0, timeout_s))
        return not timed_out

    def wake(self) -> None:
        """Wake a ``wait()`` (any thread; a connection event, a stop request)."""
        if self._wake_handle is not None:
            wpi_sync.setEvent(self._wake_handle)

    def drain(self, keep_raw: bool = True) -> tuple[list[InputEvent], list[RawValue]]:
        """Every value received since the last drain, as events (and, with ``keep_raw``, as raw
        values for ``--record``; an empty list without). Each input's values in arrival order,
        the inputs in subscription order (cameras first), per-module values in time order."""
        events: list[InputEvent] = []
        raw: list[RawValue] = []
        queues = [sub.readQueue() for _, sub in self._subs]
        module_queues = [sub.readQueue() for _, sub in self._module_subs] if self._module_subs else None
        poller = self._topic_poller
        if poller is not None and poller.readQueue():  # after the queues: see the comment above
            self._refresh_types()
        for spec, type_string, server_us, payload in _values(queues, self._subs, self._type_strings, self._topics):
            if keep_raw:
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
        if module_queues is not None:
            self._drain_modules(module_queues, events, raw if keep_raw else None)
        return events, raw

    def _drain_modules(self, queues: list, events: list[InputEvent], raw: list[RawValue] | None) -> None:
        """The per-module values of this drain in time order (module order at one time), each
        through the combiner: a drain holds each topic's values in a row, and combining them
        topic by topic would pair one module's newest value with another's oldest."""
        arrived = sorted(
            _values(queues, self._module_subs, self._module_type_strings, self._module_topics),
            key=lambda item: (item[2], item[0].module_index),
        )
        combiner = self.combiner
        for spec, type_string, server_us, payload in arrived:
            if raw is not None:
                raw.append(RawValue(spec.topic, type_string, server_us, payload))
            events.extend(combiner.push(spec.module_index, server_us / 1e6, type_string, payload))

    def close(self) -> None:
        """Close the type poller and the wake event (a live poller at exit aborts the process) and
        drop the subscribers."""
        if self._topic_poller is not None:
            self._topic_poller.close()
            self._topic_poller = None
        if self._wake_handle is not None:
            wpi_sync.destroyEvent(self._wake_handle)
            self._wake_handle = None
        self._wait_handles = []
        self._subs.clear()
        self._module_subs.clear()
