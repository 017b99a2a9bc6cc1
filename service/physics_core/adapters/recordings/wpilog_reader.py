"""Reading .wpilog recordings (the daemon's ``--record``, WPILib DataLogManager, AdvantageKit)
through WPILib's ``DataLogReader``.

:func:`read_inputs` turns a recording into the assembler's timestamped input events (``pose``,
``chassis_speeds``, ``module_states``, ``acceleration``, ``yaw_rate``, ``battery_voltage``,
``total_current``, ``vision:<camera>``), mapping entry names through the config's ``[inputs]``
topics after stripping the prefixes recorders add (``NT:``, ``/RealOutputs/``, ``/AdvantageKit/``,
``/Catalyst/``). Values decode through the daemon's own ``decode_wire`` and
``ModuleStateCombiner``, so replay sees the events the daemon saw. A value that cannot be
decoded is counted and named, never raised mid-file. :func:`read_entries` lists a recording's
entries.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wpiutil.log import DataLogReader

from physics_core.adapters.events import InputEvent, Invalid, input_name
from physics_core.adapters.module_states import ModuleStateCombiner, module_names
from physics_core.adapters.recordings.errors import RecordingError
from physics_core.adapters.recordings.mechanism_log import strip_entry_prefixes
from physics_core.adapters.recordings.wpilog_writer import BATCH_MARKER_ENTRY
from physics_core.adapters.wire import decode_wire
from physics_core.gc_pause import without_gc_passes

__all__ = ["RecordedEntry", "RecordedInputs", "read_entries", "read_inputs"]

#: wpilog type string -> ``DataLogRecord``'s typed getter; any other type is read as raw bytes.
_GETTERS = {
    "double": "getDouble",
    "float": "getFloat",
    "int64": "getInteger",
    "boolean": "getBoolean",
    "string": "getString",
    "double[]": "getDoubleArray",
    "float[]": "getFloatArray",
    "int64[]": "getIntegerArray",
    "boolean[]": "getBooleanArray",
    "string[]": "getStringArray",
}
#: wpilog type string -> the NT type string ``decode_wire`` expects.
_NT_TYPE = {"int64": "int", "int64[]": "int[]"}


@dataclass(frozen=True, slots=True)
class RecordedEntry:
    """One entry of a recording: its id, name, type and how many values it holds."""

    entry_id: int
    name: str
    type_string: str
    metadata: str
    count: int


def _open_reader(path: str | Path) -> DataLogReader:
    source = str(path)
    if not Path(path).is_file():
        raise RecordingError(source, "no such file")
    try:
        reader = DataLogReader(source)
    except Exception as exc:  # the C++ reader raises plain RuntimeErrors for unreadable files
        raise RecordingError(source, f"cannot open as a .wpilog ({exc})") from None
    if not reader.isValid():
        raise RecordingError(source, "not a .wpilog file (no WPILOG header, or a version this reader does not know)")
    return reader


def read_entries(path: str | Path) -> list[RecordedEntry]:
    """Every entry in a recording with its value count, in the order they were started."""
    reader = _open_reader(path)
    entries: dict[int, list] = {}
    order: list[list] = []
    try:
        for record in reader:
            if record.isStart():
                start = record.getStartData()
                row = [start.entry, start.name, start.type, start.metadata, 0]
                entries[start.entry] = row
                order.append(row)
            elif not record.isControl():
                row = entries.get(record.getEntry())
                if row is not None:
                    row[4] += 1
    except Exception as exc:
        raise RecordingError(str(path), f"the file is damaged part-way through ({exc})") from None
    return [RecordedEntry(*row) for row in order]


@dataclass
class RecordedInputs:
    """A recording turned into the assembler's input events, and what it lacked.

    ``events`` are in file order; ``batch_ends`` holds, for a daemon recording, the number of
    events pushed before each batch marker, so a replay can assemble exactly where the daemon did.
    ``sources`` maps each input key to the entry (or entries) it came from; ``missing`` names each
    configured input the recording cannot supply, with the reason. ``outputs`` holds the recorded
    values of entries under the output root: suffix -> [(timestamp_us, value)].
    """

    path: str
    events: list[InputEvent] = field(default_factory=list)
    batch_ends: list[int] = field(default_factory=list)
    sources: dict[str, str] = field(default_factory=dict)
    missing: dict[str, str] = field(default_factory=dict)
    outputs: dict[str, list[tuple[int, Any]]] = field(default_factory=dict)
    undecodable: dict[str, int] = field(default_factory=dict)
    record_count: int = 0
    #: kinematics indexes of the per-module state entries the recording has
    modules_seen: set[int] = field(default_factory=set)

    @property
    def event_count(self) -> int:
        return len(self.events)

    @property
    def first_s(self) -> float | None:
        return min((e.timestamp_s for e in self.events), default=None)

    @property
    def last_s(self) -> float | None:
        return max((e.timestamp_s for e in self.events), default=None)


@dataclass(frozen=True, slots=True)
class _Entry:
    """How ``read_inputs`` treats one started entry."""

    kind: str  # "marker", "output", "module" or "input"
    key: str  # the input key, or the output's suffix
    type_string: str
    camera_kind: str = ""
    module: int = -1  # kinematics index of a per-module state entry


class _Plan:
    """What ``read_inputs`` looks for in a recording, from the config."""

    def __init__(self, config, extra_topics, keep_outputs: bool) -> None:
        self.wanted: dict[str, tuple[str, str]] = {}  # normalised topic -> (key, camera kind)
        for key, topic in config.inputs.items():
            if topic:
                self.wanted[strip_entry_prefixes(topic)] = (key, "pose2d")
        for camera in config.vision:
            self.wanted[strip_entry_prefixes(camera.topic)] = (f"vision:{camera.name}", camera.kind)
        self.extension_types: dict[str, str] = {}
        for topic, (key, nt_type) in (extra_topics or {}).items():
            self.wanted.setdefault(strip_entry_prefixes(topic), (key, "pose2d"))
            self.extension_types[key] = nt_type
        self.module_topics = tuple(getattr(config, "module_state_topics", ()) or ())
        self.per_module = {strip_entry_prefixes(t): i for i, t in enumerate(self.module_topics)}
        if self.per_module:
            self.wanted.pop(strip_entry_prefixes(config.inputs.get("module_states", "") or "/"), None)
        self.output_root = config.network.output_root + "/"
        self.output_prefixes = (
            tuple(p for p in {self.output_root, "NT:" + self.output_root}) if keep_outputs else ()
        )
        self.marker_names = {BATCH_MARKER_ENTRY, "NT:" + BATCH_MARKER_ENTRY}

    def entry_for(self, name: str, type_string: str, sources: dict[str, str]) -> _Entry | None:
        """How ``read_inputs`` treats a started entry; None to skip it."""
        if name in self.marker_names:
            return _Entry("marker", "", type_string)
        if self.output_prefixes and name.startswith(self.output_prefixes):
            return _Entry("output", name.split(self.output_root, 1)[1], type_string)
        normalised = strip_entry_prefixes(name)
        if normalised in self.per_module:
            sources.setdefault("module_states", "")
            return _Entry("module", "module_states", type_string, module=self.per_module[normalised])
        match = self.wanted.get(normalised)
        if match is None:
            return None
        key, camera_kind = match
        sources[key] = name
        return _Entry("input", key, type_string, camera_kind)


def read_inputs(
    path: str | Path,
    config,
    *,
    extra_topics: dict[str, tuple[str, str]] | None = None,
    keep_outputs: bool = True,
) -> RecordedInputs:
    """Read a .wpilog into input events for ``config``'s inputs (see the module docstring).

    ``extra_topics`` maps the topics frame extensions read (mechanism positions, identifier
    voltages) to their (key, declared NT type), so a replay feeds its extensions too.

    Per-module state entries (``[inputs] module_state_topics``) go through the daemon's own
    ``ModuleStateCombiner``: one ``module_states`` event whenever one of them changes and all of
    them are known (a value of the wrong type or size is an ``Invalid`` event naming its module);
    when one of them is not in the recording at all, no module states are produced and the module
    is named in ``missing`` (nothing is invented for it).
    """
    with without_gc_passes():  # the events hold no cycles: nothing for the collector to find
        plan = _Plan(config, extra_topics, keep_outputs)
        result = _read(path, plan)
        _name_missing(result, plan, config)
        return result


def _read(path, plan: _Plan) -> RecordedInputs:
    """Every record through WPILib's ``DataLogReader``, each wanted one into ``result``."""
    source = str(path)
    reader = _open_reader(path)
    result = RecordedInputs(path=source)
    events, outputs, undecodable = result.events, result.outputs, result.undecodable
    # an absent module is named in ``missing`` (``_name_missing``), not by the combiner
    combiner = ModuleStateCombiner(plan.module_topics, name_missing=False)
    entries: dict[int, _Entry] = {}
    previous: tuple | None = None
    count = 0
    try:
        for record in reader:
            count += 1
            entry_id = record.getEntry()
            if entry_id == 0:  # a control record: start, finish or metadata
                if record.isStart():
                    start = record.getStartData()
                    entries.pop(start.entry, None)
                    started = plan.entry_for(start.name, start.type, result.sources)
                    if started is not None:
                        entries[start.entry] = started
                elif record.isFinish():
                    entries.pop(record.getFinishEntry(), None)
                continue
            entry = entries.get(entry_id)
            if entry is None:
                continue
            t_us = record.getTimestamp()
            raw = record.getRaw()
            # WPILib's reader hands back the last whole record a second time at a truncated tail
            # (a robot that lost power mid-write); a byte-identical repeat is never new data.
            fingerprint = (entry_id, t_us, raw)
            if fingerprint == previous:
                continue
            previous = fingerprint
            if entry.kind == "marker":
                result.batch_ends.append(len(events))
                continue
            getter = _GETTERS.get(entry.type_string)
            value = raw if getter is None else getattr(record, getter)()
            if isinstance(value, list):
                value = tuple(value)
            if entry.kind == "output":
                outputs.setdefault(entry.key, []).append((t_us, value))
            elif entry.kind == "module":
                result.modules_seen.add(entry.module)
                for event in combiner.push(entry.module, t_us / 1e6, entry.type_string, value):
                    if isinstance(event.value, Invalid):
                        undecodable[entry.key] = undecodable.get(entry.key, 0) + 1
                    events.append(event)
            else:
                event = decode_wire(
                    entry.key, t_us / 1e6, _NT_TYPE.get(entry.type_string, entry.type_string), value,
                    camera_kind=entry.camera_kind, extension_type=plan.extension_types.get(entry.key),
                )
                if event is not None:
                    events.append(event)
        result.record_count = count
    except RecordingError:
        raise
    except Exception as exc:
        raise RecordingError(source, f"the file is damaged part-way through ({exc})") from None
    events.extend(combiner.flush())  # the last time's module values: no value came after them
    return result


def _name_missing(result: RecordedInputs, plan: _Plan, config) -> None:
    """Fill ``result.missing``: each configured input the recording cannot supply, and why."""
    module_topics = plan.module_topics
    if plan.per_module:
        names = module_names(len(module_topics))
        absent = [i for i in range(len(module_topics)) if i not in result.modules_seen]
        if absent:
            which = ", ".join(f"{names[i]} ({module_topics[i]})" for i in absent)
            result.missing[input_name("module_states")] = (
                f"{which} not in the recording; module states are not used rather than invented"
            )
        result.sources["module_states"] = ", ".join(module_topics)
    for key, topic in config.inputs.items():
        if topic and key not in result.sources:
            if key == "module_states" and plan.per_module:
                continue
            result.missing[input_name(key)] = f"no entry for {topic} in the recording"
    for camera in config.vision:
        if f"vision:{camera.name}" not in result.sources:
            result.missing[input_name(f"vision:{camera.name}")] = f"no entry for {camera.topic} in the recording"
