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
from dataclasses import dataclass, field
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
    """

    path: str
    events: list = field(default_factory=list)
    batch_ends: list[int] = field(default_factory=list)
    sources: dict[str, str] = field(default_factory=dict)
    missing: dict[str, str] = field(default_factory=dict)
    outputs: dict[str, list[tuple[int, Any]]] = field(default_factory=dict)
    undecodable: dict[str, int] = field(default_factory=dict)
    record_count: int = 0

    @property
    def first_s(self) -> float | None:
        return min((e.timestamp_s for e in self.events), default=None)

    @property
    def last_s(self) -> float | None:
        return max((e.timestamp_s for e in self.events), default=None)


def _normalise(topic: str) -> str:
    return strip_entry_prefixes(topic)


#: an entry's last payload not decoded yet (None is a value a payload may decode to)
_UNDECODED = object()


class _Entry:
    """How ``read_inputs`` treats one started entry, and the last payload it read from it: a
    payload repeated back to back (a robot standing still) is read and decoded once."""

    __slots__ = ("kind", "key", "type_string", "camera_kind", "module", "getter", "nt_type",
                 "last_raw", "last_value", "decoded")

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


def _entry_for(start, marker_names, output_prefixes, output_root, per_module, wanted, sources) -> _Entry | None:
    """How ``read_inputs`` treats a started entry; None to skip it."""
    name, type_string = start.name, start.type
    if name in marker_names:
        return _Entry("marker", "", type_string)
    if output_prefixes and name.startswith(output_prefixes):
        return _Entry("output", name.split(output_root, 1)[1], type_string)
    normalised = _normalise(name)
    if normalised in per_module:
        sources.setdefault("module_states", "")
        return _Entry("module", "module_states", type_string, module=per_module[normalised])
    match = wanted.get(normalised)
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
    with without_gc_passes():  # the events are acyclic: the collector's passes cost up to half the read
        return _read_inputs(path, config, extra_topics, keep_outputs)


def _read_inputs(path, config, extra_topics, keep_outputs) -> RecordedInputs:
    from physics_core.adapters.assembly import (
        BATCH_MARKER_ENTRY,
        InputEvent,
        Invalid,
        ModuleStateCombiner,
        decode_wire,
        input_name,
        module_names,
    )

    source = str(path)
    reader = _open_reader(path)
    result = RecordedInputs(path=source)

    wanted: dict[str, tuple[str, str]] = {}  # normalised topic -> (key, camera kind)
    for key, topic in config.inputs.items():
        if topic:
            wanted[_normalise(topic)] = (key, "pose2d")
    for camera in config.vision:
        wanted[_normalise(camera.topic)] = (f"vision:{camera.name}", camera.kind)
    extension_types: dict[str, str] = {}
    for topic, (key, nt_type) in (extra_topics or {}).items():
        wanted.setdefault(_normalise(topic), (key, "pose2d"))
        extension_types[key] = nt_type
    module_topics = tuple(getattr(config, "module_state_topics", ()) or ())
    per_module = {_normalise(t): i for i, t in enumerate(module_topics)}
    if per_module:
        wanted.pop(_normalise(config.inputs.get("module_states", "") or "/"), None)
    output_prefixes = tuple(
        p for p in {config.network.output_root + "/", "NT:" + config.network.output_root + "/"}
    )
    marker_names = {BATCH_MARKER_ENTRY, "NT:" + BATCH_MARKER_ENTRY}

    entries: dict[int, _Entry] = {}
    # The daemon's NtInputs combines with the same rule; an absent module is named in ``missing``.
    combiner = ModuleStateCombiner(module_topics, name_missing=False)
    module_seen: set[int] = set()
    events = result.events
    append = events.append
    previous: tuple | None = None
    count = 0
    output_root = config.network.output_root + "/"
    try:
        for record in reader:
            count += 1
            entry_id = record.getEntry()
            if entry_id == 0:  # a control record: start, finish or metadata
                if record.isStart():
                    start = record.getStartData()
                    entries.pop(start.entry, None)
                    started = _entry_for(start, marker_names, output_prefixes if keep_outputs else (),
                                         output_root, per_module, wanted, result.sources)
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
            key = entry.key
            if kind == "output":
                result.outputs.setdefault(key, []).append((t_us, value))
                continue
            t_s = t_us / 1e6
            if kind == "module":
                module_seen.add(entry.module)
                for event in combiner.push(entry.module, t_s, entry.type_string, value):
                    if isinstance(event.value, Invalid):
                        result.undecodable[key] = result.undecodable.get(key, 0) + 1
                    append(event)
                continue
            if decoded is not _UNDECODED:  # the payload decoded just before (it has no time in it)
                append(InputEvent(key, t_s, decoded))
                continue
            event = decode_wire(
                key, t_s, entry.nt_type, value, camera_kind=entry.camera_kind, extension_type=extension_types.get(key),
            )
            if event is not None:
                append(event)
                if entry.camera_kind != "limelight":  # a Limelight event's time depends on its payload
                    entry.decoded = event.value
        result.record_count = count
    except RecordingError:
        raise
    except Exception as exc:
        raise RecordingError(source, f"the file is damaged part-way through ({exc})") from None
    events.extend(combiner.flush())  # the last time's module values (no value after them)

    if per_module:
        names = module_names(len(module_topics))
        absent = [i for i in range(len(module_topics)) if i not in module_seen]
        if absent:
            which = ", ".join(f"{names[i]} ({module_topics[i]})" for i in absent)
            result.missing[input_name("module_states")] = (
                f"{which} not in the recording; module states are not used rather than invented"
            )
        result.sources["module_states"] = ", ".join(module_topics)
    for key, topic in config.inputs.items():
        if topic and key not in result.sources:
            if key == "module_states" and per_module:
                continue
            result.missing[input_name(key)] = f"no entry for {topic} in the recording"
    for camera in config.vision:
        if f"vision:{camera.name}" not in result.sources:
            result.missing[input_name(f"vision:{camera.name}")] = f"no entry for {camera.topic} in the recording"
    return result
