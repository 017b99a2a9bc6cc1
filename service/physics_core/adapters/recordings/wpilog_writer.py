"""Writing .wpilog recordings: the daemon's ``--record``, replay's ``--out``, test and bench logs.

:class:`WpilogRecorder` writes the WPILib DataLog format (``wpiutil/doc/datalog.adoc``) directly,
because robotpy 2026 has no concrete file writer outside the HAL-bound DataLogManager. Entries
start on first use; struct entries publish their schemas (``/.schema/struct:...``) first, so
AdvantageScope and ``DataLogReader`` decode them. Reading is ``wpilog_reader.py``'s.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any, BinaryIO, Sequence

from physics_core.adapters import structs
from physics_core.adapters.recordings.errors import RecordingError
from physics_core.core.telemetry import TelemetryValue

__all__ = ["BATCH_MARKER_ENTRY", "WpilogRecorder", "seconds_to_us"]

#: A daemon recording's marker: one record after each batch the daemon assembled, so a replay
#: assembles exactly where the daemon did.
BATCH_MARKER_ENTRY = "/PhysicsCore/Batch"

_HEADER_MAGIC = b"WPILOG"
_VERSION = 0x0100
_CONTROL_START = 0
_CONTROL_FINISH = 1
_CONTROL_SET_METADATA = 2
_DOUBLE = struct.Struct("<d")
_INT64 = struct.Struct("<q")
_UINT32 = struct.Struct("<I")


#: NT type of a ``TelemetryValue`` -> the typed append that records it (structs: ``append_struct``).
_APPEND_BY_NT_TYPE = {
    "double": "append_double",
    "int": "append_int",
    "boolean": "append_boolean",
    "string": "append_string",
    "double[]": "append_double_array",
    "string[]": "append_string_array",
}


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
        method = _APPEND_BY_NT_TYPE.get(nt_type)
        if method is not None:
            getattr(self, method)(name, timestamp_us, value.value)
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
