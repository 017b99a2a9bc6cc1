"""Load one mechanism's voltage, position and velocity from a recording, whatever wrote it.

Three formats, chosen by content (not only by extension):

* **WPILib DataLog** (``.wpilog``, from DataLogManager or AdvantageKit). A mechanism ``NAME`` is the
  entries whose names end in ``/NAME/Voltage``, ``/NAME/Velocity`` and ``/NAME/Position``, with an
  optional ``/NAME/Current`` and ``/Catalyst/Power/BatteryVoltage``. The prefixes ``NT:``,
  ``/RealOutputs/``, ``/AdvantageKit/`` and ``/Catalyst/`` are stripped first. Values are read as
  doubles (``float`` and ``int64`` entries are accepted too). The rows are the velocity entry's
  timestamps; every other signal is its latest value at or before that time, and the recording
  starts once every signal present has arrived. ``units`` is ``"units"``: a DataLog does not say.
* **WPILib SysId JSON, 2022-2023 layout**: keys ``slow-forward``, ``slow-backward``,
  ``fast-forward``, ``fast-backward`` (any subset), optional ``test``, ``units`` and
  ``unitsPerRotation``. A mechanism row is ``[t s, volts, position, velocity]``; a drivetrain row is
  ``[t s, left V, right V, left pos, right pos, left vel, right vel, gyro angle, gyro rate]``.
  Positions and velocities are stored in rotations and are multiplied by ``unitsPerRotation`` here,
  so a ``"Radians"`` file comes back in rad and rad/s (``units = "rad"``). Each test becomes one
  named segment; segments are laid out in recording order (by their first timestamp), so
  ``time_s`` never goes backwards, but it jumps between segments: difference only inside one.
* **CSV** with a header row naming the columns ``time,voltage,position,velocity`` and optionally
  ``current`` and ``battery_voltage`` (any order). ``units`` is ``"units"``.

**Drivetrain SysId JSON.** A drivetrain file holds two mechanisms, the left and right sides.
``load_mechanism_recording(path, side="left")`` (or ``"right"``) returns that side alone, named
``"<test> left"`` with ``side = "left"``; without ``side`` it raises a ``RecordingError`` that says
so. ``load_mechanism_recordings(path)`` returns every mechanism in the file as a tuple: ``(left,
right)`` for a drivetrain, ``(recording,)`` otherwise. Fitting "both sides together" means pooling
the two sides' rows.

Bad values never crash a reader and never reach the arrays: a row (or DataLog value) that is not a
finite number is dropped and counted in ``dropped_rows``. A file that cannot be read at all raises
``RecordingError`` whose one-line message names the file and what was wrong.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from physics_core.adapters.recordings.errors import RecordingError

__all__ = [
    "MechanismRecording",
    "RecordingError",
    "SYSID_TESTS",
    "load_mechanism_recording",
    "load_mechanism_recordings",
    "strip_entry_prefixes",
]

#: The SysId 2022-2023 test names: quasistatic (slow ramp) and dynamic (step), each way.
SYSID_TESTS = ("slow-forward", "slow-backward", "fast-forward", "fast-backward")

_PREFIXES = ("NT:", "/RealOutputs/", "/AdvantageKit/", "/Catalyst/")
_SYSID_UNITS = {
    "meters": "m",
    "feet": "ft",
    "inches": "in",
    "radians": "rad",
    "rotations": "rot",
    "degrees": "deg",
}
_DRIVETRAIN_COLUMNS = {"left": (1, 3, 5), "right": (2, 4, 6)}
_NUMERIC_LOG_TYPES = ("double", "float", "int64")


@dataclass(frozen=True)
class MechanismRecording:
    """One mechanism's recorded motion, as arrays of equal length (one entry per row).

    ``position`` is in ``units`` and ``velocity`` in ``units``/s; ``segments`` names row ranges
    ``(name, start, stop)`` with ``stop`` exclusive (a whole recording is one segment, ``"all"``).
    ``side`` is ``"left"``/``"right"`` for one side of a drivetrain, else ``None``;
    ``sysid_test`` is a SysId JSON's test type, ``None`` for the other formats.
    """

    name: str
    time_s: np.ndarray
    voltage_v: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    current_a: np.ndarray | None
    battery_v: np.ndarray | None
    units: str
    segments: tuple[tuple[str, int, int], ...]
    side: str | None = None
    source: str = ""
    dropped_rows: int = 0
    sysid_test: str | None = None  # a SysId JSON's "test" ("Simple", "Elevator", "Arm", "Drivetrain")

    def __len__(self) -> int:
        return int(self.time_s.shape[0])

    def segment(self, name: str) -> MechanismRecording | None:
        """The rows of one named segment as a recording of its own, or ``None`` if absent."""
        for seg_name, start, stop in self.segments:
            if seg_name == name:
                return MechanismRecording(
                    name=self.name,
                    time_s=self.time_s[start:stop],
                    voltage_v=self.voltage_v[start:stop],
                    position=self.position[start:stop],
                    velocity=self.velocity[start:stop],
                    current_a=None if self.current_a is None else self.current_a[start:stop],
                    battery_v=None if self.battery_v is None else self.battery_v[start:stop],
                    units=self.units,
                    segments=((seg_name, 0, stop - start),),
                    side=self.side,
                    source=self.source,
                    sysid_test=self.sysid_test,
                )
        return None


def strip_entry_prefixes(entry_name: str) -> str:
    """``NT:/AdvantageKit/RealOutputs/Elevator/Voltage`` -> ``/Elevator/Voltage``."""
    name = entry_name
    while True:
        if name.startswith("NT:"):
            name = name[3:]
        if not name.startswith("/"):
            name = "/" + name
        for prefix in _PREFIXES[1:]:
            if name.startswith(prefix):
                name = "/" + name[len(prefix):]
                break
        else:
            return name


def load_mechanism_recordings(
    path: str | Path, mechanism: str | None = None
) -> tuple[MechanismRecording, ...]:
    """Every mechanism the file holds: ``(left, right)`` for a drivetrain SysId JSON, else one."""
    kind, payload = _open(path)
    if kind == "sysid":
        test = _sysid_test(path, payload)
        if test.startswith("drivetrain"):
            return tuple(_from_sysid(path, payload, mechanism, side) for side in ("left", "right"))
        return (_from_sysid(path, payload, mechanism, None),)
    if kind == "csv":
        return (_from_csv(path, payload, mechanism),)
    return (_from_wpilog(path, mechanism),)


def load_mechanism_recording(
    path: str | Path, mechanism: str | None = None, side: str | None = None
) -> MechanismRecording:
    """One mechanism from a ``.wpilog``, a SysId JSON or a CSV; see the module docstring.

    ``mechanism`` picks the ``NAME`` in a DataLog (needed only when it holds several) and names the
    result for the other formats; ``side`` (``"left"``/``"right"``) picks a drivetrain side.
    """
    if side is not None and side not in _DRIVETRAIN_COLUMNS:
        raise RecordingError(str(path), f"side must be 'left' or 'right', got {side!r}")
    kind, payload = _open(path)
    if kind == "sysid":
        test = _sysid_test(path, payload)
        if test.startswith("drivetrain"):
            if side is None:
                raise RecordingError(
                    str(path),
                    "is a drivetrain SysId recording with a left and a right side; pass "
                    "side='left' or side='right', or load both with load_mechanism_recordings",
                )
            return _from_sysid(path, payload, mechanism, side)
        if side is not None:
            raise RecordingError(str(path), f"side {side!r} given, but this is a {test} recording, not a drivetrain")
        return _from_sysid(path, payload, mechanism, None)
    if side is not None:
        raise RecordingError(str(path), f"side {side!r} applies only to a drivetrain SysId JSON")
    if kind == "csv":
        return _from_csv(path, payload, mechanism)
    return _from_wpilog(path, mechanism)


# --- format detection ---------------------------------------------------------------------------


def _open(path: str | Path) -> tuple[str, Any]:
    """Decide the format from the file's first bytes: ``("wpilog", None)``, ``("sysid", dict)``
    or ``("csv", text)``."""
    p = Path(path)
    if not p.is_file():
        raise RecordingError(str(path), "no such file")
    try:
        head = p.read_bytes()[:8]
    except OSError as exc:
        raise RecordingError(str(path), f"cannot be read ({exc.strerror or exc})") from None
    if head.startswith(b"WPILOG"):
        return "wpilog", None
    try:
        text = p.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise RecordingError(
            str(path), "is neither a WPILib .wpilog, a SysId JSON nor a text CSV (binary content)"
        ) from None
    stripped = text.lstrip()
    if stripped.startswith("{") or p.suffix.lower() == ".json":
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise RecordingError(str(path), f"is not valid JSON ({exc.msg} at line {exc.lineno})") from None
        if not isinstance(doc, dict):
            raise RecordingError(str(path), "is JSON but not a SysId object (expected {...} at the top)")
        return "sysid", doc
    if p.suffix.lower() == ".wpilog":
        raise RecordingError(str(path), "is not a WPILib DataLog (no WPILOG header)")
    return "csv", text


# --- SysId JSON ---------------------------------------------------------------------------------


def _sysid_test(path: str | Path, doc: dict) -> str:
    tests = [key for key in SYSID_TESTS if key in doc]
    if not tests:
        raise RecordingError(
            str(path),
            "is not a SysId recording: none of the keys " + ", ".join(SYSID_TESTS) + " is present",
        )
    declared = doc.get("test")
    if isinstance(declared, str) and declared.strip():
        return declared.strip().lower()
    # Older files without a "test" key: a drivetrain row has 9 columns, a mechanism row 4.
    for key in tests:
        rows = doc[key]
        if isinstance(rows, list) and rows and isinstance(rows[0], list):
            return "drivetrain" if len(rows[0]) >= 9 else "simple"
    return "simple"


def _from_sysid(path: str | Path, doc: dict, mechanism: str | None, side: str | None) -> MechanismRecording:
    test = _sysid_test(path, doc)
    is_drivetrain = test.startswith("drivetrain")
    per_rotation = doc.get("unitsPerRotation", 1.0)
    if not _is_finite_number(per_rotation) or per_rotation == 0:
        raise RecordingError(str(path), f"unitsPerRotation must be a non-zero number, got {per_rotation!r}")
    units_name = doc.get("units", "")
    units = _SYSID_UNITS.get(str(units_name).lower(), "units") if units_name else "units"
    if is_drivetrain:
        assert side is not None
        columns = _DRIVETRAIN_COLUMNS[side]
        width = 9
    else:
        columns = (1, 2, 3)
        width = 4

    pieces: list[tuple[str, np.ndarray]] = []
    dropped = 0
    for key in SYSID_TESTS:
        if key not in doc:
            continue
        rows = doc[key]
        if not isinstance(rows, list):
            raise RecordingError(str(path), f"{key} must be a list of rows, got {type(rows).__name__}")
        good: list[tuple[float, float, float, float]] = []
        for i, row in enumerate(rows):
            if not isinstance(row, list) or len(row) < width:
                length = len(row) if isinstance(row, list) else type(row).__name__
                raise RecordingError(
                    str(path), f"{key} row {i} has {length} columns, expected {width} for a {test} test"
                )
            values = (row[0], row[columns[0]], row[columns[1]], row[columns[2]])
            if all(_is_finite_number(v) for v in values):
                good.append(tuple(float(v) for v in values))  # type: ignore[arg-type]
            else:
                dropped += 1
        if good:
            pieces.append((key, np.asarray(good, dtype=float)))
    if not pieces:
        raise RecordingError(str(path), "holds no usable rows in any SysId test")
    pieces.sort(key=lambda item: item[1][0, 0])

    segments = []
    start = 0
    for key, block in pieces:
        segments.append((key, start, start + block.shape[0]))
        start += block.shape[0]
    data = np.concatenate([block for _, block in pieces], axis=0)
    base_name = mechanism or str(doc.get("test") or "Mechanism")
    return MechanismRecording(
        name=f"{base_name} {side}" if side else base_name,
        time_s=data[:, 0].copy(),
        voltage_v=data[:, 1].copy(),
        position=data[:, 2] * float(per_rotation),
        velocity=data[:, 3] * float(per_rotation),
        current_a=None,
        battery_v=None,
        units=units,
        segments=tuple(segments),
        side=side,
        source=str(path),
        dropped_rows=dropped,
        sysid_test=str(doc.get("test") or test),
    )


# --- CSV ----------------------------------------------------------------------------------------

_CSV_REQUIRED = ("time", "voltage", "position", "velocity")
_CSV_OPTIONAL = ("current", "battery_voltage")


def _from_csv(path: str | Path, text: str, mechanism: str | None) -> MechanismRecording:
    reader = csv.reader(text.splitlines())
    header = next(reader, None)
    if header is None:
        raise RecordingError(str(path), "is empty (expected a header row time,voltage,position,velocity)")
    names = [h.strip().lower() for h in header]
    missing = [c for c in _CSV_REQUIRED if c not in names]
    if missing:
        raise RecordingError(
            str(path),
            f"CSV header lacks {', '.join(missing)} (expected time,voltage,position,velocity[,current], "
            f"got {','.join(h.strip() for h in header)})",
        )
    wanted = list(_CSV_REQUIRED) + [c for c in _CSV_OPTIONAL if c in names]
    index = [names.index(c) for c in wanted]
    rows: list[list[float]] = []
    dropped = 0
    last_t = -math.inf
    for row in reader:
        if not row or all(not cell.strip() for cell in row):
            continue
        try:
            values = [float(row[i]) for i in index]
        except (ValueError, IndexError):
            dropped += 1
            continue
        if not all(math.isfinite(v) for v in values) or not values[0] > last_t:
            dropped += 1
            continue
        last_t = values[0]
        rows.append(values)
    if len(rows) < 2:
        raise RecordingError(str(path), f"has {len(rows)} usable data rows, expected at least 2")
    data = np.asarray(rows, dtype=float)
    column = {name: data[:, k].copy() for k, name in enumerate(wanted)}
    return MechanismRecording(
        name=mechanism or Path(path).stem,
        time_s=column["time"],
        voltage_v=column["voltage"],
        position=column["position"],
        velocity=column["velocity"],
        current_a=column.get("current"),
        battery_v=column.get("battery_voltage"),
        units="units",
        segments=(("all", 0, data.shape[0]),),
        side=None,
        source=str(path),
        dropped_rows=dropped,
    )


# --- WPILib DataLog -----------------------------------------------------------------------------


def _from_wpilog(path: str | Path, mechanism: str | None) -> MechanismRecording:
    from wpiutil.log import DataLogReader  # only this format needs wpiutil

    reader = DataLogReader(str(path))
    if not reader.isValid():
        raise RecordingError(str(path), "is not a valid WPILib DataLog (bad header)")
    entries: dict[int, tuple[str, str]] = {}  # id -> (normalised name, type)
    values: dict[int, list[tuple[int, float]]] = {}
    for record in reader:
        if record.isStart():
            start = record.getStartData()
            entries[start.entry] = (strip_entry_prefixes(start.name), start.type)
            values.setdefault(start.entry, [])
            continue
        if record.isControl():
            continue
        entry_id = record.getEntry()
        info = entries.get(entry_id)
        if info is None or not _wanted_name(info[0]) or info[1] not in _NUMERIC_LOG_TYPES:
            continue
        try:
            if info[1] == "double":
                value = record.getDouble()
            elif info[1] == "float":
                value = record.getFloat()
            else:
                value = float(record.getInteger())
        except (TypeError, ValueError, RuntimeError):
            continue
        values[entry_id].append((record.getTimestamp(), value))

    by_name: dict[str, tuple[int, str]] = {}
    for entry_id, (name, log_type) in entries.items():
        if not _wanted_name(name):
            continue
        # The same signal under two prefixes: keep the one with more values.
        if name not in by_name or len(values[entry_id]) > len(values[by_name[name][0]]):
            by_name[name] = (entry_id, log_type)

    name = _choose_mechanism(path, by_name, mechanism)
    signals: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    dropped = 0
    for signal in ("Voltage", "Velocity", "Position", "Current"):
        key = f"/{name}/{signal}"
        found = _find_suffix(by_name, key)
        if found is None:
            continue
        entry_id, log_type = by_name[found]
        if log_type not in _NUMERIC_LOG_TYPES:
            raise RecordingError(str(path), f"entry {found} is {log_type}, expected double")
        t_s, v, bad = _clean_series(values[entry_id])
        dropped += bad
        signals[signal] = (t_s, v)
    battery = _find_suffix(by_name, "/Power/BatteryVoltage")
    if battery is not None and by_name[battery][1] in _NUMERIC_LOG_TYPES:
        t_s, v, bad = _clean_series(values[by_name[battery][0]])
        dropped += bad
        if t_s.size:
            signals["Battery"] = (t_s, v)
    for required in ("Voltage", "Velocity", "Position"):
        if required not in signals or signals[required][0].size == 0:
            raise RecordingError(str(path), f"mechanism {name} has no finite values in its {required} entry")

    base_t = signals["Velocity"][0]
    first = max(series[0][0] for series in signals.values())
    base_t = base_t[base_t >= first]
    if base_t.size < 2:
        raise RecordingError(
            str(path), f"mechanism {name} has {base_t.size} rows once every signal has arrived, expected at least 2"
        )
    aligned = {signal: _hold(series, base_t) for signal, series in signals.items()}
    return MechanismRecording(
        name=name,
        time_s=base_t,
        voltage_v=aligned["Voltage"],
        position=aligned["Position"],
        velocity=aligned["Velocity"],
        current_a=aligned.get("Current"),
        battery_v=aligned.get("Battery"),
        units="units",
        segments=(("all", 0, int(base_t.size)),),
        side=None,
        source=str(path),
        dropped_rows=dropped,
    )


def _wanted_name(name: str) -> bool:
    return name.endswith(("/Voltage", "/Velocity", "/Position", "/Current", "/Power/BatteryVoltage"))


def _find_suffix(by_name: dict[str, tuple[int, str]], suffix: str) -> str | None:
    matches = sorted(n for n in by_name if n.endswith(suffix))
    if not matches:
        return None
    # Prefer the shortest name: "/Elevator/Voltage" over "/Sim/Elevator/Voltage".
    return min(matches, key=len)


def _choose_mechanism(path: str | Path, by_name: dict[str, tuple[int, str]], mechanism: str | None) -> str:
    if mechanism:
        needed = [s for s in ("Voltage", "Velocity", "Position") if _find_suffix(by_name, f"/{mechanism}/{s}") is None]
        if needed:
            raise RecordingError(
                str(path),
                f"mechanism {mechanism} lacks {', '.join(f'/{mechanism}/{s}' for s in needed)} "
                "(expected Voltage, Velocity and Position entries)",
            )
        return mechanism
    candidates = sorted(
        {
            n.rsplit("/", 2)[-2]
            for n in by_name
            if n.endswith("/Voltage")
            and all(_find_suffix(by_name, f"/{n.rsplit('/', 2)[-2]}/{s}") for s in ("Velocity", "Position"))
        }
    )
    if not candidates:
        raise RecordingError(
            str(path), "holds no mechanism: no NAME has all of /NAME/Voltage, /NAME/Velocity and /NAME/Position"
        )
    if len(candidates) > 1:
        raise RecordingError(
            str(path), f"holds several mechanisms ({', '.join(candidates)}); choose one with --mechanism"
        )
    return candidates[0]


def _clean_series(points: list[tuple[int, float]]) -> tuple[np.ndarray, np.ndarray, int]:
    """Microsecond timestamps to seconds, sorted, non-finite values dropped (and counted)."""
    if not points:
        return np.empty(0), np.empty(0), 0
    arr = np.asarray(points, dtype=float)
    order = np.argsort(arr[:, 0], kind="stable")
    arr = arr[order]
    finite = np.isfinite(arr[:, 1])
    return arr[finite, 0] * 1e-6, arr[finite, 1], int((~finite).sum())


def _hold(series: tuple[np.ndarray, np.ndarray], at_t_s: np.ndarray) -> np.ndarray:
    """The latest value at or before each time (sample and hold)."""
    t_s, v = series
    index = np.searchsorted(t_s, at_t_s, side="right") - 1
    return v[np.clip(index, 0, None)]


def _is_finite_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
