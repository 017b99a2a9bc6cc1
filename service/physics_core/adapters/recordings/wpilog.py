""".wpilog recordings in and out: the daemon's ``--record``, WPILib DataLogManager, AdvantageKit.

Writing: :class:`WpilogRecorder` writes the WPILib DataLog format (``wpiutil/doc/datalog.adoc``)
directly, because robotpy 2026 has no concrete file writer outside the HAL-bound DataLogManager.
Entries start on first use; struct entries publish their schemas (``/.schema/struct:...``) first,
so AdvantageScope and ``DataLogReader`` decode them.

Reading: :func:`read_inputs` turns a recording into the assembler's timestamped input events
(``pose``, ``chassis_speeds``, ``module_states``, ``acceleration``, ``yaw_rate``,
``battery_voltage``, ``total_current``, ``vision:<camera>``), mapping entry names through the
config's ``[inputs]`` topics after stripping the prefixes recorders add (``NT:``,
``/RealOutputs/``, ``/AdvantageKit/``, ``/Catalyst/``). A value that cannot be decoded is counted
and named, never raised mid-file.
"""

from __future__ import annotations

import struct
from bisect import bisect_left
from dataclasses import dataclass, field
from itertools import accumulate, compress
from operator import add, attrgetter
from pathlib import Path
from typing import Any, BinaryIO, Sequence

from physics_core.adapters import structs
from physics_core.adapters.recordings.errors import RecordingError
from physics_core.adapters.recordings.mechanism_log import strip_entry_prefixes
from physics_core.core.telemetry import TelemetryValue
from physics_core.gc_pause import without_gc_passes

__all__ = ["RecordedEntry", "RecordedInputs", "WpilogRecorder", "read_entries", "read_inputs", "seconds_to_us"]

_HEADER_MAGIC = b"WPILOG"
_VERSION = 0x0100
_CONTROL_START = 0
_CONTROL_FINISH = 1
_CONTROL_SET_METADATA = 2
_DOUBLE = struct.Struct("<d")
_INT64 = struct.Struct("<q")
_UINT32 = struct.Struct("<I")


def seconds_to_us(t_s: float) -> int:
    """Robot-clock seconds to the integer microseconds a DataLog stores."""
    return int(round(t_s * 1e6))


def _uint_bytes(value: int) -> bytes:
    """The shortest little-endian encoding (1..8 bytes) of a non-negative integer."""
    length = max(1, (value.bit_length() + 7) // 8)
    return value.to_bytes(length, "little")


class WpilogRecorder:
    """Writes a .wpilog file; typed ``append_*`` methods start each entry on first use.

    Timestamps are integer microseconds on the robot clock (``seconds_to_us`` converts), so a
    recording keeps NT server times exactly. Use as a context manager, or call :meth:`close`.
    """

    def __init__(self, path: str | Path, extra_header: str = "physics-core") -> None:
        self.path = str(path)
        try:
            self._file: BinaryIO = open(path, "wb")  # noqa: SIM115 - closed in close()
        except OSError as exc:
            raise RecordingError(self.path, f"cannot create the recording ({exc.strerror or exc})") from None
        header = extra_header.encode("utf-8")
        self._file.write(_HEADER_MAGIC + _VERSION.to_bytes(2, "little") + _UINT32.pack(len(header)) + header)
        self._entries: dict[str, tuple[int, str]] = {}
        self._schemas_written: set[str] = set()
        self._next_id = 1
        self._buffer: list[bytes] = []
        self._buffered = 0
        self.closed = False

    # --- low level ---------------------------------------------------------------------------

    def _record(self, entry_id: int, timestamp_us: int, payload: bytes) -> None:
        if timestamp_us < 0:
            timestamp_us = 0
        eid = _uint_bytes(entry_id)[:4]
        size = _uint_bytes(len(payload))
        ts = _uint_bytes(timestamp_us)
        header = (len(eid) - 1) | ((len(size) - 1) << 2) | ((len(ts) - 1) << 4)
        chunk = bytes((header,)) + eid + size + ts + payload
        self._buffer.append(chunk)
        self._buffered += len(chunk)
        if self._buffered > 1 << 16:
            self.flush()

    def start(self, name: str, type_string: str, timestamp_us: int = 0, metadata: str = "") -> int:
        """Start an entry (or return the id it already has); a type clash is an error."""
        known = self._entries.get(name)
        if known is not None:
            if known[1] != type_string:
                raise ValueError(
                    f"{self.path}: entry {name!r} was started as {known[1]}, cannot append {type_string}"
                )
            return known[0]
        entry_id = self._next_id
        self._next_id += 1
        encoded = [s.encode("utf-8") for s in (name, type_string, metadata)]
        payload = bytes((_CONTROL_START,)) + _UINT32.pack(entry_id)
        for part in encoded:
            payload += _UINT32.pack(len(part)) + part
        self._record(0, timestamp_us, payload)
        self._entries[name] = (entry_id, type_string)
        return entry_id

    def finish(self, name: str, timestamp_us: int) -> None:
        known = self._entries.pop(name, None)
        if known is not None:
            self._record(0, timestamp_us, bytes((_CONTROL_FINISH,)) + _UINT32.pack(known[0]))

    def set_metadata(self, name: str, metadata: str, timestamp_us: int) -> None:
        known = self._entries.get(name)
        if known is None:
            raise ValueError(f"{self.path}: entry {name!r} has not been started")
        text = metadata.encode("utf-8")
        payload = bytes((_CONTROL_SET_METADATA,)) + _UINT32.pack(known[0]) + _UINT32.pack(len(text)) + text
        self._record(0, timestamp_us, payload)

    def _append(self, name: str, type_string: str, timestamp_us: int, payload: bytes) -> None:
        entry_id = self.start(name, type_string, timestamp_us)
        self._record(entry_id, timestamp_us, payload)

    # --- typed appends -----------------------------------------------------------------------

    def append_double(self, name: str, timestamp_us: int, value: float) -> None:
        self._append(name, "double", timestamp_us, _DOUBLE.pack(float(value)))

    def append_int(self, name: str, timestamp_us: int, value: int) -> None:
        self._append(name, "int64", timestamp_us, _INT64.pack(int(value)))

    def append_boolean(self, name: str, timestamp_us: int, value: bool) -> None:
        self._append(name, "boolean", timestamp_us, b"\x01" if value else b"\x00")

    def append_string(self, name: str, timestamp_us: int, value: str) -> None:
        self._append(name, "string", timestamp_us, str(value).encode("utf-8"))

    def append_double_array(self, name: str, timestamp_us: int, values: Sequence[float]) -> None:
        payload = struct.pack(f"<{len(values)}d", *values)
        self._append(name, "double[]", timestamp_us, payload)

    def append_string_array(self, name: str, timestamp_us: int, values: Sequence[str]) -> None:
        parts = [_UINT32.pack(len(values))]
        for value in values:
            text = str(value).encode("utf-8")
            parts.append(_UINT32.pack(len(text)) + text)
        self._append(name, "string[]", timestamp_us, b"".join(parts))

    def _write_schemas(self, type_name: str, timestamp_us: int) -> None:
        for nested, schema in structs.schema_closure(type_name):
            if nested in self._schemas_written:
                continue
            self._append(f"/.schema/struct:{nested}", "structschema", timestamp_us, schema.encode("utf-8"))
            self._schemas_written.add(nested)

    def append_struct(self, name: str, timestamp_us: int, type_string: str, value: Any) -> None:
        """A struct value (``struct:Pose2d`` as an (x, y, heading) tuple, ...) or its raw bytes.

        Raw bytes need only the type's schema, not an encoder: an input recorded as it arrived
        (one ``struct:SwerveModuleState`` per module) is a type the product never writes itself."""
        raw = isinstance(value, (bytes, bytearray))
        type_name = structs.struct_type_name(type_string)
        if not raw and type_string not in structs.ENCODERS:
            raise ValueError(f"{self.path}: no encoder for {type_string} (entry {name!r})")
        if type_name not in structs.SCHEMA_DEPENDENCIES:
            raise ValueError(f"{self.path}: no schema for {type_string} (entry {name!r})")
        self._write_schemas(type_name, timestamp_us)
        payload = value if raw else structs.ENCODERS[type_string](value)
        self._append(name, type_string, timestamp_us, bytes(payload))

    def append_telemetry(self, prefix: str, timestamp_us: int, value: TelemetryValue) -> None:
        """One ``TelemetryValue`` under ``prefix`` (``NT:/Catalyst/Physics``), by its NT type."""
        name = f"{prefix}/{value.suffix}"
        nt_type = value.nt_type
        if nt_type == "double":
            self.append_double(name, timestamp_us, value.value)
        elif nt_type == "int":
            self.append_int(name, timestamp_us, value.value)
        elif nt_type == "boolean":
            self.append_boolean(name, timestamp_us, value.value)
        elif nt_type == "string":
            self.append_string(name, timestamp_us, value.value)
        elif nt_type == "double[]":
            self.append_double_array(name, timestamp_us, value.value)
        elif nt_type == "string[]":
            self.append_string_array(name, timestamp_us, value.value)
        elif nt_type.startswith("struct:"):
            self.append_struct(name, timestamp_us, nt_type, value.value)
        else:
            raise ValueError(f"{self.path}: cannot record NT type {nt_type!r} ({name})")

    # --- lifecycle ---------------------------------------------------------------------------

    def flush(self) -> None:
        if self._buffer and not self.closed:
            self._file.write(b"".join(self._buffer))
            self._buffer.clear()
            self._buffered = 0
            self._file.flush()

    def close(self) -> None:
        if not self.closed:
            self.flush()
            self._file.close()
            self.closed = True

    def __enter__(self) -> WpilogRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# --- reading -----------------------------------------------------------------------------------

_SCALAR_GETTERS = {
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
#: wpilog type string -> the NT type string the assembler's decoder expects.
_NT_TYPE = {"int64": "int", "int64[]": "int[]"}


@dataclass(frozen=True, slots=True)
class RecordedEntry:
    """One entry of a recording: its id, name, type and how many values it holds."""

    entry_id: int
    name: str
    type_string: str
    metadata: str
    count: int


def _open_reader(path: str | Path):
    from wpiutil.log import DataLogReader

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


def _value(record, type_string: str) -> Any:
    """A record's payload as a plain value: bytes for structs and raw, else the typed getter."""
    getter = _SCALAR_GETTERS.get(type_string)
    if getter is None:
        return bytes(record.getRaw())
    value = getattr(record, getter)()
    if isinstance(value, list):
        return tuple(value)
    return value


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

    The scanner hands most inputs over as columns (``input_columns``) and makes their
    ``InputEvent`` objects only when ``events`` is first read: a replay never needs them.
    """

    path: str
    batch_ends: list[int] = field(default_factory=list)
    sources: dict[str, str] = field(default_factory=dict)
    missing: dict[str, str] = field(default_factory=dict)
    outputs: dict[str, list[tuple[int, Any]]] = field(default_factory=dict)
    undecodable: dict[str, int] = field(default_factory=dict)
    record_count: int = 0
    #: kinematics indexes of the per-module state entries the recording has
    modules_seen: set[int] = field(default_factory=set)
    #: the events in file order, None where a column of ``_columns`` holds the event
    _events: list = field(default_factory=list, repr=False)
    #: key -> (indexes in ``_events``, times s, values) of events not made yet
    _columns: dict[str, tuple[list[int], list[float], list[Any]]] = field(default_factory=dict, repr=False)

    @property
    def events(self) -> list:
        """Every input event in file order (the columns' events made on first use)."""
        if self._columns:
            from physics_core.adapters.assembly import fill_events

            for key, (slots, times_s, values) in self._columns.items():
                fill_events(key, slots, times_s, values, self._events)
            self._columns = {}
        return self._events

    @property
    def event_count(self) -> int:
        return len(self._events)

    def input_columns(self) -> dict[str, tuple[list[int], list[float], list[Any]]]:
        """The events per input (``SampleAssembler.assemble_columns``): key -> (each event's index
        in ``events``, its time, its value), without making the events not made yet."""
        from physics_core.adapters.assembly import event_columns

        if not self._columns:
            return event_columns(self._events)
        columns = dict(self._columns)
        if sum(len(column[0]) for column in columns.values()) == len(self._events):
            return columns  # every event is in a column
        made = [(order, event) for order, event in enumerate(self._events) if event is not None]
        for key, (orders, times_s, values) in event_columns([event for _, event in made]).items():
            orders = [made[i][0] for i in orders]
            if key in columns:  # two entries for one input: merged in file order
                merged = sorted(zip(columns[key][0] + orders, columns[key][1] + times_s, columns[key][2] + values),
                                key=_first)
                orders, times_s, values = (list(part) for part in zip(*merged))
            columns[key] = (orders, times_s, values)
        return columns

    @property
    def first_s(self) -> float | None:
        return min((e.timestamp_s for e in self.events), default=None)

    @property
    def last_s(self) -> float | None:
        return max((e.timestamp_s for e in self.events), default=None)


def _first(item: tuple) -> Any:
    return item[0]


def _normalise(topic: str) -> str:
    return strip_entry_prefixes(topic)


#: an entry's last payload not decoded yet (None is a value a payload may decode to)
_UNDECODED = object()
_MODULE_OF, _TYPE_OF, _KEY_OF = attrgetter("module"), attrgetter("type_string"), attrgetter("key")
_MICROS = 1e6


class _Entry:
    """How ``read_inputs`` treats one started entry, and the last payload it read from it: a
    payload repeated back to back (a robot standing still) is read and decoded once.

    ``batch`` (the scanner's path only): how the entry's payloads decode all at once, or None;
    ``records`` then gathers (event index, timestamp us, payload) to decode after the scan.
    ``late`` (the scanner's path only): for a per-module state or Limelight entry, whose records
    give 0, 1 or 2 events each, the list its records go to (byte offset, events before it,
    timestamp us, payload, entry), to decode after the scan and put their events in place then."""

    __slots__ = ("kind", "key", "type_string", "camera_kind", "module", "getter", "nt_type",
                 "last_raw", "last_value", "decoded", "batch", "records", "late")

    def __init__(self, kind: str, key: str, type_string: str, camera_kind: str = "", module: int = -1) -> None:
        self.kind = kind  # "marker", "output", "module" or "input"
        self.key = key  # the input key, or the output's suffix
        self.type_string = type_string
        self.camera_kind = camera_kind
        self.module = module  # kinematics index of a per-module state entry
        self.getter = _SCALAR_GETTERS.get(type_string)
        self.nt_type = _NT_TYPE.get(type_string, type_string)
        self.last_raw: Any = None
        self.last_value: Any = None
        self.decoded: Any = _UNDECODED  # last_raw's decoded value, once decoded
        self.batch: tuple | None = None
        self.records: list[tuple[int, int, bytes]] = []
        self.late: list | None = None


class _Plan:
    """What ``read_inputs`` looks for in a recording, from the config: the same for both readers."""

    def __init__(self, config, extra_topics, keep_outputs: bool) -> None:
        from physics_core.adapters.assembly import BATCH_MARKER_ENTRY

        self.wanted: dict[str, tuple[str, str]] = {}  # normalised topic -> (key, camera kind)
        for key, topic in config.inputs.items():
            if topic:
                self.wanted[_normalise(topic)] = (key, "pose2d")
        for camera in config.vision:
            self.wanted[_normalise(camera.topic)] = (f"vision:{camera.name}", camera.kind)
        self.extension_types: dict[str, str] = {}
        for topic, (key, nt_type) in (extra_topics or {}).items():
            self.wanted.setdefault(_normalise(topic), (key, "pose2d"))
            self.extension_types[key] = nt_type
        self.module_topics = tuple(getattr(config, "module_state_topics", ()) or ())
        self.per_module = {_normalise(t): i for i, t in enumerate(self.module_topics)}
        if self.per_module:
            self.wanted.pop(_normalise(config.inputs.get("module_states", "") or "/"), None)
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
        normalised = _normalise(name)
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
    scanner: bool = True,
) -> RecordedInputs:
    """Read a .wpilog into input events for ``config``'s inputs (see the module docstring).

    ``extra_topics`` maps the topics frame extensions read (mechanism positions, identifier
    voltages) to their (key, declared NT type), so a replay feeds its extensions too.

    Per-module state entries (``[inputs] module_state_topics``) go through the daemon's own
    ``ModuleStateCombiner``: one ``module_states`` event whenever one of them changes and all of
    them are known (a value of the wrong type or size is an ``Invalid`` event naming its module);
    when one of them is not in the recording at all, no module states are produced and the module
    is named in ``missing`` (nothing is invented for it).

    A well-formed file is read by this module's own record scanner (``_scan``), several times
    faster than WPILib's ``DataLogReader``; anything it does not read exactly as that reader does
    goes to the reader (``scanner=False`` forces that, for the tests comparing the two).
    """
    with without_gc_passes():  # the events are acyclic: the collector's passes cost up to half the read
        plan = _Plan(config, extra_topics, keep_outputs)
        result = _scan(path, plan) if scanner else None
        if result is None:
            result = _read_with_reader(path, plan)
        _name_missing(result, plan, config)
        return result


class _RecordSink:
    """Where both readers put a wanted record's value once they have it: an output's value, a
    module's state through the combiner (as the daemon's NtInputs combines them), or an input's
    event, decoded once per distinct payload. One piece, so the scanner cannot drift from the
    reader it must equal."""

    __slots__ = ("result", "combiner", "module_seen", "append", "extension_types", "_event", "_invalid", "_decode")

    def __init__(self, result: RecordedInputs, plan: _Plan, events: list) -> None:
        # (imported here as the readers did: assembly is not loaded until a recording is read)
        from physics_core.adapters.assembly import InputEvent, Invalid, ModuleStateCombiner, decode_wire

        self._event, self._invalid, self._decode = InputEvent, Invalid, decode_wire
        self.result = result
        # an absent module is named in ``missing`` (``_name_missing``), not by the combiner
        self.combiner = ModuleStateCombiner(plan.module_topics, name_missing=False)
        self.module_seen: set[int] = set()
        self.append = events.append
        self.extension_types = plan.extension_types

    def take(self, entry: _Entry, t_us: int, value: Any, decoded: Any) -> None:
        """One record of ``entry`` (not a marker) with its value; ``decoded`` is its payload's
        decoded value when the same payload came just before, else ``_UNDECODED``."""
        key = entry.key
        kind = entry.kind
        if kind == "output":
            self.result.outputs.setdefault(key, []).append((t_us, value))
            return
        t_s = t_us / 1e6
        append = self.append
        if kind == "module":
            self.module_seen.add(entry.module)
            undecodable, invalid = self.result.undecodable, self._invalid
            for event in self.combiner.push(entry.module, t_s, entry.type_string, value):
                if isinstance(event.value, invalid):
                    undecodable[key] = undecodable.get(key, 0) + 1
                append(event)
            return
        if decoded is not _UNDECODED:  # the payload decoded just before (it has no time in it)
            append(self._event(key, t_s, decoded))
            return
        event = self._decode(
            key, t_s, entry.nt_type, value, camera_kind=entry.camera_kind,
            extension_type=self.extension_types.get(key),
        )
        if event is not None:
            append(event)
            if entry.camera_kind != "limelight":  # a Limelight event's time depends on its payload
                entry.decoded = event.value

    def finish(self, events: list) -> None:
        """The last time's module values (no value came after them) and the modules seen."""
        events.extend(self.combiner.flush())
        self.result.modules_seen = self.module_seen


def _read_with_reader(path, plan: _Plan) -> RecordedInputs:
    """The general reader: every record through WPILib's ``DataLogReader``."""
    source = str(path)
    reader = _open_reader(path)
    result = RecordedInputs(path=source)
    entries: dict[int, _Entry] = {}
    events = result.events
    sink = _RecordSink(result, plan, events)
    take = sink.take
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
            kind = entry.kind
            if kind == "marker":
                result.batch_ends.append(len(events))
                continue
            if raw == entry.last_raw:
                value, decoded = entry.last_value, entry.decoded
            else:
                getter = entry.getter
                value = raw if getter is None else getattr(record, getter)()
                if isinstance(value, list):
                    value = tuple(value)
                entry.last_raw, entry.last_value = raw, value
                decoded = entry.decoded = _UNDECODED
            take(entry, t_us, value, decoded)
        result.record_count = count
    except RecordingError:
        raise
    except Exception as exc:
        raise RecordingError(source, f"the file is damaged part-way through ({exc})") from None
    sink.finish(events)
    return result


def _name_missing(result: RecordedInputs, plan: _Plan, config) -> None:
    """Fill ``result.missing``: each configured input the recording cannot supply, and why."""
    from physics_core.adapters.assembly import input_name, module_names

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


# --- the record scanner --------------------------------------------------------------------------


class _NeedsReader(Exception):
    """Something in the file the scanner does not read exactly as WPILib's reader does."""


def _header_table() -> tuple:
    """Per record header byte: (unpacker of its entry id, payload size and timestamp, header
    length, mask of the timestamp's bytes); no unpacker for a 3-byte id or size or the spare
    bit 7 (the reader's). A 3, 5, 6 or 7-byte timestamp is read as the next standard width and
    masked (the bytes after it are the payload's, or the next record's); an 8-byte one is read
    signed, as the reader's int64."""
    codes = {1: "B", 2: "H", 4: "I"}
    time_codes = {1: "B", 2: "H", 3: "I", 4: "I", 5: "Q", 6: "Q", 7: "Q", 8: "q"}
    table = []
    for header in range(256):
        id_len, size_len, ts_len = (header & 3) + 1, ((header >> 2) & 3) + 1, ((header >> 4) & 7) + 1
        unpack = None
        if header < 128 and id_len in codes and size_len in codes:
            unpack = struct.Struct("<" + codes[id_len] + codes[size_len] + time_codes[ts_len]).unpack_from
        mask = -1 if ts_len in (1, 2, 4, 8) else (1 << (8 * ts_len)) - 1
        table.append((unpack, 1 + id_len + size_len + ts_len, mask))
    return tuple(table)


#: the entries-list value of entry id 0, control records
_CONTROL = object()
#: the scanner's entry ids are below this (a larger one: the file goes to WPILib's reader)
_MAX_LISTED_ID = 1 << 16
_HEADERS = _header_table()


def _fixed(fmt: str, size: int) -> Any:
    unpack = struct.Struct(fmt).unpack

    def get(raw: bytes) -> Any:
        if len(raw) != size:
            raise _NeedsReader  # the reader's getter raises: it reports a damaged file
        return unpack(raw)[0]

    return get


def _array(code: str, size: int) -> Any:
    def get(raw: bytes) -> tuple:
        if len(raw) % size:
            raise _NeedsReader
        return struct.unpack(f"<{len(raw) // size}{code}", raw)

    return get


def _string(raw: bytes) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise _NeedsReader from None


def _boolean(raw: bytes) -> bool:
    if len(raw) != 1:
        raise _NeedsReader
    return raw[0] != 0


def _string_array(raw: bytes) -> tuple[str, ...]:
    """``getStringArray``: a count, then each string with its length; anything left over, or
    short, is what the reader refuses too."""
    if len(raw) < 4:
        raise _NeedsReader
    count = _UINT32.unpack_from(raw, 0)[0]
    offset, values = 4, []
    for _ in range(count):
        if offset + 4 > len(raw):
            raise _NeedsReader
        length = _UINT32.unpack_from(raw, offset)[0]
        offset += 4
        if offset + length > len(raw):
            raise _NeedsReader
        values.append(_string(raw[offset:offset + length]))
        offset += length
    if offset != len(raw):
        raise _NeedsReader
    return tuple(values)


#: wpilog type -> the value ``DataLogReader``'s typed getter gives (a list as a tuple); a payload
#: that getter refuses raises ``_NeedsReader``. Types not here are raw bytes.
_GETTERS = {
    "double": _fixed("<d", 8),
    "float": _fixed("<f", 4),
    "int64": _fixed("<q", 8),
    "boolean": _boolean,
    "string": _string,
    "double[]": _array("d", 8),
    "float[]": _array("f", 4),
    "int64[]": _array("q", 8),
    "boolean[]": lambda raw: tuple(b != 0 for b in raw),
    "string[]": _string_array,
}
assert set(_GETTERS) == set(_SCALAR_GETTERS)


def _start(payload: bytes) -> tuple[int, str, str] | None:
    """(entry id, name, type) of a start record; None for another control record. A control
    record the reader would read differently (malformed, or not one of the three kinds) raises."""
    size = len(payload)
    if size >= 17 and payload[0] == _CONTROL_START:
        entry_id = _UINT32.unpack_from(payload, 1)[0]
        offset, parts = 5, []
        for _ in range(3):
            if offset + 4 > size:
                raise _NeedsReader
            length = _UINT32.unpack_from(payload, offset)[0]
            offset += 4
            if offset + length > size:
                raise _NeedsReader
            parts.append(_string(payload[offset:offset + length]))
            offset += length
        if offset != size or entry_id >= 1 << 31:
            raise _NeedsReader
        return entry_id, parts[0], parts[1]
    if (size == 5 and payload[0] == _CONTROL_FINISH) or (size >= 9 and payload[0] == _CONTROL_SET_METADATA):
        return None
    raise _NeedsReader


def _scan(path, plan: _Plan) -> RecordedInputs | None:
    """Read a recording by walking its records over the file's bytes (``wpiutil/doc/datalog.adoc``):
    only wanted entries' payloads are sliced, and an input's struct or double payloads are decoded
    together after the walk. The same result as ``_read_with_reader``; None for a file it does not
    read exactly as that reader does (not a file, not a version 1.0 header, a truncated or damaged
    record, a 3-byte id or size, a payload a typed getter refuses), which then goes to the reader."""
    from physics_core.adapters.assembly import batch_shape, decode_batch

    try:
        with open(path, "rb") as file:
            data = file.read()
    except (OSError, TypeError, ValueError):
        return None
    n = len(data)
    if n < 12 or data[:6] != _HEADER_MAGIC or int.from_bytes(data[6:8], "little") != _VERSION:
        return None
    pos = 12 + _UINT32.unpack_from(data, 8)[0]
    result = RecordedInputs(path=str(path))
    control = _CONTROL
    # entry id -> its _Entry (None: not read): a list of the ids a 1 or 2-byte id can hold, indexed
    # faster than a dict's get (~2 ms of the team 302 log's ~30); a larger id (rare: ids are given
    # from 1 up) goes to the reader
    entries: list[Any] = [None] * _MAX_LISTED_ID
    entries[0] = control
    batched: list[_Entry] = []
    columns = result._columns
    events = result._events
    append = events.append
    sink = _RecordSink(result, plan, events)
    take = sink.take
    headers = _HEADERS
    previous_id, previous_t, previous_raw = -1, -1, b""
    count = 0
    #: the records set aside (``_Entry.late``): the per-module states', the Limelight arrays'
    module_records: list[tuple[int, int, int, bytes, _Entry]] = []
    camera_records: list[tuple[int, int, int, bytes, _Entry]] = []
    markers: list[tuple[int, int]] = []  # (events before it, byte offset) of each batch marker
    try:
        while pos < n:
            unpack, header_len, mask = headers[data[pos]]
            if unpack is None:
                return None
            entry_id, size, t_us = unpack(data, pos + 1)
            body = pos + header_len
            pos = body + size
            count += 1
            entry = entries[entry_id]  # (an IndexError for a larger id: the reader's)
            if entry is None:
                continue  # an entry replay does not read (most records of a real robot's log)
            if entry is control:
                if pos > n:
                    return None
                start = _start(data[body:pos])
                if start is not None:
                    started_id, name, type_string = start
                    if started_id == 0:
                        return None
                    started = entries[started_id] = plan.entry_for(name, type_string, result.sources)
                    if started is not None:
                        if started.kind == "input":
                            started.batch = batch_shape(started.key, started.nt_type, started.camera_kind)
                            if started.batch is not None:
                                batched.append(started)
                        if _sets_aside(started):
                            started.late = module_records if started.kind == "module" else camera_records
                elif data[body] == _CONTROL_FINISH:
                    finished = _UINT32.unpack_from(data, body + 1)[0]
                    if finished and finished < _MAX_LISTED_ID:
                        entries[finished] = None
                continue
            t_us &= mask
            if t_us < 0:
                return None  # an 8-byte time the reader reads as a negative int64
            raw = data[body:pos]
            # (the reader's truncated-tail repeat never reaches here: a truncated file goes to it)
            if entry_id == previous_id and t_us == previous_t and raw == previous_raw:
                continue
            previous_id, previous_t, previous_raw = entry_id, t_us, raw
            if entry.batch is not None:
                entry.records.append((len(events), t_us, raw))
                append(None)  # filled after the walk
                continue
            late = entry.late
            if late is not None:
                late.append((body, len(events), t_us, raw, entry))
                continue
            kind = entry.kind
            if kind == "marker":
                markers.append((len(events), body))
                continue
            if raw == entry.last_raw:
                value, decoded = entry.last_value, entry.decoded
            else:
                getter = _GETTERS.get(entry.type_string)
                value = raw if getter is None else getter(raw)
                entry.last_raw, entry.last_value = raw, value
                decoded = entry.decoded = _UNDECODED
            take(entry, t_us, value, decoded)
    except (_NeedsReader, struct.error, IndexError):
        return None
    if pos != n:
        return None  # a truncated last record: the reader's own handling of it
    for entry in batched:
        if entry.records and not decode_batch(entry.key, entry.nt_type, entry.camera_kind, entry.batch,
                                              entry.records, events, columns):
            return None
    try:
        made = _late_events(module_records, camera_records, sink)
    except _NeedsReader:
        return None
    events = _put_in_place(result, made, markers)
    result.record_count = count
    sink.finish(events)
    return result


def _sets_aside(entry: _Entry) -> bool:
    """Whether the scanner reads this entry's records after the walk (``_late_events``): a
    per-module state entry (the combiner's values come as one column) or a Limelight ``double[]``."""
    return entry.kind == "module" or (entry.camera_kind == "limelight" and entry.type_string == "double[]")


def _late_events(module_records: list, camera_records: list, sink: _RecordSink) -> list[tuple[int, int, str, float, Any]]:
    """The events of the records the walk set aside, as (their record's byte offset, events before
    that record, key, time s, value), in file order: the per-module states through the sink's
    combiner as one column (``ModuleStateCombiner.decode_states`` and ``push_states``, the rule
    ``take`` applies one value at a time), the Limelight arrays through
    ``assembly.limelight_readings``. Raises ``_NeedsReader`` for a payload a typed getter refuses."""
    from physics_core.adapters.assembly import limelight_readings

    made: list[tuple[int, int, str, float, Any]] = []
    if module_records:
        offsets, positions, times_us, payloads, entries = zip(*module_records)
        types = list(map(_TYPE_OF, entries))
        if not set(types).isdisjoint(_GETTERS):  # a module entry of a typed value: its getter's value
            payloads = [raw if _GETTERS.get(type_string) is None else _GETTERS[type_string](raw)
                        for type_string, raw in zip(types, payloads)]
        combiner = sink.combiner
        modules = list(map(_MODULE_OF, entries))
        states = combiner.decode_states(types, payloads)
        undecodable, invalid = sink.result.undecodable, sink._invalid
        for number, event in combiner.push_states(modules, list(map(_MICROS.__rtruediv__, times_us)), states):
            if isinstance(event.value, invalid):
                undecodable["module_states"] = undecodable.get("module_states", 0) + 1
            made.append((offsets[number], positions[number], event.key, event.timestamp_s, event.value))
        sink.module_seen.update(modules)
    if camera_records:
        offsets, positions, times_us, payloads, entries = zip(*camera_records)
        if any(map((7).__and__, map(len, payloads))):
            raise _NeedsReader  # not a whole number of doubles: getDoubleArray refuses it
        sort = bool(made)
        for offset, position, key, reading in zip(offsets, positions, map(_KEY_OF, entries),
                                                  limelight_readings(times_us, payloads)):
            if reading is not None:
                made.append((offset, position, key, *reading))
        if sort:
            made.sort(key=_first)
    return made


def _put_in_place(result: RecordedInputs, made: list[tuple[int, int, str, float, Any]],
                  markers: list[tuple[int, int]]) -> list:
    """Put the late records' events where the one-by-one path appends them: each before the
    event that came after its record in the file. The events and input columns made so far move
    up by the events put before them, and so do the batch markers; the late events of one input
    with no column yet make its column (``RecordedInputs._columns``), else they go in ``events``.
    Returns the new event list (also ``result._events``)."""
    events, columns = result._events, result._columns
    if not made:
        result.batch_ends.extend(position for position, _ in markers)
        return events
    offsets, positions, keys, times_s, values = zip(*made)
    result.batch_ends.extend(position + bisect_left(offsets, offset) for position, offset in markers)
    marks = [0] * (len(events) + 1)
    for position in positions:
        marks[position] += 1
    before = list(accumulate(marks))  # before[i]: late events put before old event i
    placed: list = [None] * (len(events) + len(made))
    for old in compress(range(len(events)), events):  # the events made already (not in a column)
        placed[old + before[old]] = events[old]
    for key, (old_slots, column_times_s, column_values) in list(columns.items()):
        columns[key] = (list(map(add, old_slots, map(before.__getitem__, old_slots))), column_times_s, column_values)
    slots = list(map(add, positions, range(len(positions))))  # each after the late ones before it
    if len(set(keys)) == 1 and keys[0] not in columns:  # the usual case: one camera's column
        columns[keys[0]] = (slots, list(times_s), list(values))
    else:
        from physics_core.adapters.assembly import InputEvent

        own: dict[str, tuple[list[int], list[float], list[Any]]] = {}
        for slot, key, t_s, value in zip(slots, keys, times_s, values):
            if key in columns:  # another entry of this input is a column already: an event here
                placed[slot] = InputEvent(key, t_s, value)
                continue
            column = own.get(key)
            if column is None:
                column = own[key] = ([], [], [])
            column[0].append(slot)
            column[1].append(t_s)
            column[2].append(value)
        columns.update(own)
    result._events = placed
    return placed
