"""Which entries of a recording make a mechanism, and in what units: the naming rules, no I/O.

A signal entry's last path component is ``[Motor]<Signal>[Unit]``: ``AppliedVolts``,
``DriveVelocityRadPerSec``, ``TurnPositionRad``, ``SupplyCurrentAmps``, or ours (``Voltage``,
``Velocity``, ``Position``, ``Current``, no unit). The mechanism is the path before it, plus the
motor word when there is one: ``/Flywheel/VelocityRadPerSec`` is ``Flywheel``,
``/Drive/Module2/DriveAppliedVolts`` is ``Drive/Module2/Drive``. A mechanism needs a voltage and a
velocity; position and current are optional. Drive motors (motor word ``Drive``) that share a
parent path are a swerve drive's modules (``Drive/Module0/Drive`` ... ``Drive/Module3/Drive``), each
labelled by its own path component (``Module0``).

Units come from the name (``Rad``, ``Rotations``, ``Deg``, ``Meters``, ``RadPerSec``, ``RPM``, ...)
and are converted to SI: radians for angles, metres for lengths. Our own entries carry no unit
(``si_unit`` is ``None``); the tools then take it from a flag or the mechanism kind.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

__all__ = [
    "BATTERY_ENTRIES",
    "ENABLED_ENTRIES",
    "MechanismEntries",
    "SignalName",
    "UnitScale",
    "discover_mechanisms",
    "parse_signal_name",
    "position_unit",
    "swerve_groups",
    "velocity_unit",
]

#: Boolean entries that say the robot is enabled (DataLogManager's DS logging, AdvantageKit), after
#: :func:`strip_entry_prefixes`.
ENABLED_ENTRIES = ("/DS:enabled", "/DriverStation/Enabled")
#: Battery voltage entries (ours, AdvantageKit's), after :func:`strip_entry_prefixes`.
BATTERY_ENTRIES = ("/Power/BatteryVoltage", "/SystemStats/BatteryVoltage")

SIGNALS = ("voltage", "velocity", "position", "current")


@dataclass(frozen=True)
class UnitScale:
    """A recorded unit, the SI unit it becomes (``rad`` or ``m``) and the factor to it."""

    recorded: str
    si_unit: str
    factor: float


_TAU = 2.0 * math.pi
# Suffix words (lower case) -> unit. Longest first when matching.
_POSITION_UNITS = {
    "rad": UnitScale("rad", "rad", 1.0),
    "radians": UnitScale("rad", "rad", 1.0),
    "rotations": UnitScale("rot", "rad", _TAU),
    "rotation": UnitScale("rot", "rad", _TAU),
    "rot": UnitScale("rot", "rad", _TAU),
    "revs": UnitScale("rot", "rad", _TAU),
    "revolutions": UnitScale("rot", "rad", _TAU),
    "deg": UnitScale("deg", "rad", math.pi / 180.0),
    "degrees": UnitScale("deg", "rad", math.pi / 180.0),
    "meters": UnitScale("m", "m", 1.0),
    "metres": UnitScale("m", "m", 1.0),
    "m": UnitScale("m", "m", 1.0),
    "inches": UnitScale("in", "m", 0.0254),
    "in": UnitScale("in", "m", 0.0254),
    "feet": UnitScale("ft", "m", 0.3048),
    "ft": UnitScale("ft", "m", 0.3048),
}
_VELOCITY_UNITS = {
    "radpersec": UnitScale("rad/s", "rad", 1.0),
    "radpersecond": UnitScale("rad/s", "rad", 1.0),
    "radianspersec": UnitScale("rad/s", "rad", 1.0),
    "radianspersecond": UnitScale("rad/s", "rad", 1.0),
    "rad/s": UnitScale("rad/s", "rad", 1.0),
    "radps": UnitScale("rad/s", "rad", 1.0),
    "rotationspersec": UnitScale("rot/s", "rad", _TAU),
    "rotationspersecond": UnitScale("rot/s", "rad", _TAU),
    "rotpersec": UnitScale("rot/s", "rad", _TAU),
    "revpersec": UnitScale("rot/s", "rad", _TAU),
    "rot/s": UnitScale("rot/s", "rad", _TAU),
    "rev/s": UnitScale("rot/s", "rad", _TAU),
    "rps": UnitScale("rot/s", "rad", _TAU),
    "rpm": UnitScale("rpm", "rad", _TAU / 60.0),
    "degpersec": UnitScale("deg/s", "rad", math.pi / 180.0),
    "degreespersec": UnitScale("deg/s", "rad", math.pi / 180.0),
    "deg/s": UnitScale("deg/s", "rad", math.pi / 180.0),
    "meterspersec": UnitScale("m/s", "m", 1.0),
    "meterspersecond": UnitScale("m/s", "m", 1.0),
    "metrespersec": UnitScale("m/s", "m", 1.0),
    "m/s": UnitScale("m/s", "m", 1.0),
    "mps": UnitScale("m/s", "m", 1.0),
    "inchespersec": UnitScale("in/s", "m", 0.0254),
    "in/s": UnitScale("in/s", "m", 0.0254),
    "feetpersec": UnitScale("ft/s", "m", 0.3048),
    "ft/s": UnitScale("ft/s", "m", 0.3048),
    "fps": UnitScale("ft/s", "m", 0.3048),
}

# Signal words and the unit words that may follow them in an entry name. Current: AdvantageKit's
# plain CurrentAmps first, then supply (what the battery delivers), then stator.
_CURRENT_FORMS = (("supplycurrentamps", "supply"), ("statorcurrentamps", "stator"), ("currentamps", "plain"),
                  ("current", "plain"))
_CURRENT_PREFERENCE = ("plain", "supply", "stator")
_VOLTAGE_FORMS = ("appliedvolts", "appliedvoltage", "voltage", "volts")


@dataclass(frozen=True)
class SignalName:
    """One entry name parsed: its mechanism, which signal it is, and its unit (``None``: not named)."""

    entry: str
    mechanism: str
    motor: str
    signal: str
    unit: UnitScale | None
    variant: str = "plain"


def _forms() -> list[tuple[str, str, UnitScale | None, str]]:
    forms: list[tuple[str, str, UnitScale | None, str]] = []
    for word in _VOLTAGE_FORMS:
        forms.append((word, "voltage", None, "plain"))
    for word, variant in _CURRENT_FORMS:
        forms.append((word, "current", None, variant))
    forms.append(("velocity", "velocity", None, "plain"))
    forms.append(("position", "position", None, "plain"))
    for suffix, unit in _VELOCITY_UNITS.items():
        if "/" not in suffix:
            forms.append(("velocity" + suffix, "velocity", unit, "plain"))
    for suffix, unit in _POSITION_UNITS.items():
        if len(suffix) > 1 and suffix not in ("in", "ft"):
            forms.append(("position" + suffix, "position", unit, "plain"))
    forms.sort(key=lambda f: len(f[0]), reverse=True)
    return forms


_FORMS = _forms()
_MOTOR_WORD = re.compile(r"^[A-Za-z][A-Za-z0-9]*$")


def parse_signal_name(entry: str) -> SignalName | None:
    """``/Drive/Module0/DriveVelocityRadPerSec`` -> mechanism ``Drive/Module0/Drive``, velocity, rad/s.

    ``entry`` has its recorder prefixes stripped already. ``None`` when the name is no signal.
    """
    if entry in BATTERY_ENTRIES:
        return None
    path, _, leaf = entry.rstrip("/").rpartition("/")
    lowered = leaf.lower()
    for word, signal, unit, variant in _FORMS:
        if not lowered.endswith(word):
            continue
        motor = leaf[: len(leaf) - len(word)]
        if motor and not _MOTOR_WORD.match(motor):
            return None
        parts = [p for p in path.split("/") if p]
        if motor:
            parts.append(motor)
        if not parts:
            return None
        return SignalName(entry, "/".join(parts), motor, signal, unit, variant)
    return None


def _unit_from_text(text: str, table: dict[str, UnitScale]) -> UnitScale | None:
    """The unit a name or header ends in: the whole text, its last word, or a long suffix."""
    lowered = text.lower().replace("°", "deg").replace("/sec", "/s").replace("persecond", "persec")
    words = re.split(r"[\s_\-]+", lowered.strip())
    key = "".join(words)
    for candidate in (key, words[-1] if words else ""):
        if candidate in table:
            return table[candidate]
    for suffix in sorted(table, key=len, reverse=True):
        if "/" not in suffix and len(suffix) > 2 and key.endswith(suffix):
            return table[suffix]
    return None


def velocity_unit(text: str) -> UnitScale | None:
    """A velocity unit from free text: ``rad/s``, ``RPM``, ``RotationsPerSec``, ``velocity_mps`` ..."""
    return _unit_from_text(text, _VELOCITY_UNITS)


def position_unit(text: str) -> UnitScale | None:
    """A position unit from free text: ``rad``, ``rotations``, ``deg``, ``m``, ``PositionMeters`` ..."""
    return _unit_from_text(text, _POSITION_UNITS)


@dataclass(frozen=True)
class MechanismEntries:
    """The entries one mechanism is read from, and the units they are in.

    ``entries`` maps a signal (``voltage``, ``velocity``, ``position``, ``current``) to its entry
    name; ``units`` maps ``velocity``/``position`` to the recorded unit (``None``: the name does not
    say). ``module`` is a swerve module's label (``Module2``), ``swerve`` its drive's path.
    """

    name: str
    entries: dict[str, str]
    units: dict[str, UnitScale | None]
    module: str | None = None
    swerve: str | None = None

    @property
    def si_unit(self) -> str | None:
        """``rad`` or ``m`` when the names say, else ``None``."""
        known = [u.si_unit for u in self.units.values() if u is not None]
        return known[0] if known else None

    def unit_conflict(self) -> str | None:
        """A sentence when the velocity and the position are named in different dimensions."""
        v, p = self.units.get("velocity"), self.units.get("position")
        if v is not None and p is not None and v.si_unit != p.si_unit:
            return (f"mechanism {self.name}: velocity {self.entries['velocity']} is in {v.recorded} but position "
                    f"{self.entries['position']} is in {p.recorded}; expected one kind of unit (angle or length)")
        return None


def discover_mechanisms(names: list[str]) -> tuple[dict[str, MechanismEntries], dict[str, list[str]]]:
    """Every mechanism the (prefix-stripped) entry names make, and the incomplete ones.

    Returns ``(complete, incomplete)``: ``complete`` by mechanism name; ``incomplete`` maps a
    name to the signals it has (it lacks a voltage or a velocity).
    """
    found: dict[str, dict[str, list[SignalName]]] = {}
    for entry in names:
        parsed = parse_signal_name(entry)
        if parsed is None:
            continue
        found.setdefault(parsed.mechanism, {}).setdefault(parsed.signal, []).append(parsed)
    complete: dict[str, MechanismEntries] = {}
    incomplete: dict[str, list[str]] = {}
    for mech, signals in found.items():
        if "voltage" not in signals or "velocity" not in signals:
            incomplete[mech] = sorted(signals)
            continue
        entries: dict[str, str] = {}
        units: dict[str, UnitScale | None] = {}
        for signal, candidates in signals.items():
            if signal == "current":
                candidates = sorted(candidates, key=lambda s: _CURRENT_PREFERENCE.index(s.variant))
            chosen = candidates[0]
            entries[signal] = chosen.entry
            if signal in ("velocity", "position"):
                units[signal] = chosen.unit
        complete[mech] = MechanismEntries(mech, entries, units)
    groups = swerve_groups(list(complete))
    for drive, members in groups.items():
        for mech, label in members.items():
            m = complete[mech]
            complete[mech] = MechanismEntries(m.name, m.entries, m.units, module=label, swerve=drive)
    return complete, incomplete


def swerve_groups(mechanisms: list[str]) -> dict[str, dict[str, str]]:
    """Drive motors (last component ``Drive``) sharing a parent path, two or more: a swerve drive.

    ``{"Drive": {"Drive/Module0/Drive": "Module0", ...}}``, modules in name order.
    """
    by_parent: dict[str, dict[str, str]] = {}
    for mech in mechanisms:
        parts = mech.split("/")
        if len(parts) < 2 or parts[-1].lower() != "drive":
            continue
        parent = "/".join(parts[:-2]) or "/"
        by_parent.setdefault(parent, {})[mech] = parts[-2]
    return {parent: dict(sorted(members.items())) for parent, members in by_parent.items() if len(members) >= 2}
