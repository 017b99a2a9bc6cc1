"""What the recording verbs (``mismatch``, ``trend``) share: a recording turned into the mismatch
analysis's arrays, and the progress bar they draw over many files or effects."""

from __future__ import annotations

import sys

import numpy as np

from physics_core.adapters.recordings.mechanism_log import (
    ANGLE_UNITS,
    MechanismRecording,
    RecordingError,
    with_kind_units,
)
from physics_core.mismatch.simulate import MechanismData

__all__ = ["ProgressBar", "kind_from_name", "mechanism_data"]


def kind_from_name(name: str) -> str:
    """The mechanism kind a name says (``left_drive`` a drivetrain, ``shooter_top`` a flywheel), else simple."""
    lowered = name.lower()
    for word, kind in (("drivetrain", "drivetrain"), ("drive", "drivetrain"), ("arm", "arm"),
                       ("elevator", "elevator"), ("flywheel", "flywheel"), ("shooter", "flywheel")):
        if word in lowered:
            return kind
    return "simple"


def mechanism_data(recordings: tuple[MechanismRecording, ...], side: str, kind: str | None,
                   angle_units: str | None, name: str | None, notes: list[str] | None = None) -> MechanismData:
    """Pick or pool drivetrain sides (or several recordings of one mechanism), and turn them into
    the analysis's plain arrays. ``kind`` ``None``: a drivetrain side or module is a drivetrain,
    else the name says (:func:`kind_from_name`).

    A recording without a position gets the integral of its velocity, unless the kind needs where
    the mechanism is (an arm's gravity): then ``RecordingError``.
    """
    if len(recordings) == 2 and side in ("left", "right"):
        recordings = tuple(r for r in recordings if r.side == side)
    first = recordings[0]
    inferred = kind or ("drivetrain" if first.side is not None or first.module is not None
                        else kind_from_name(name or first.name))
    resolved = []
    for rec in recordings:
        rec, note = with_kind_units(rec, inferred)
        if note and notes is not None and note not in notes:
            notes.append(note)
        if rec.position is None:
            if inferred == "arm":
                raise RecordingError(
                    rec.source, f"{rec.name} has no position, and an arm's gravity depends on its angle; "
                    "log the position (PositionRad, PositionDeg ...) or name it with --position-entry"
                )
            rec = rec.with_position_from_velocity()
        resolved.append(rec)
    recordings = tuple(resolved)
    first = recordings[0]
    segments: list[tuple[str, int, int]] = []
    offset = 0
    for rec in recordings:
        prefix = f"{rec.side} " if rec.side and len(recordings) > 1 else ""
        for seg_name, start, stop in rec.segments:
            segments.append((prefix + seg_name, start + offset, stop + offset))
        offset += len(rec)

    def column(attr: str) -> np.ndarray | None:
        parts = [getattr(r, attr) for r in recordings]
        return None if any(p is None for p in parts) else np.concatenate(parts)

    units = first.units
    angle = 1.0
    if inferred == "arm":
        angle = ANGLE_UNITS.get(units, 1.0)
    base_name = name or (first.name.rsplit(" ", 1)[0] if first.side and len(recordings) > 1 else first.name)
    return MechanismData(
        name=base_name,
        kind=inferred,
        units=units,
        time_s=np.concatenate([r.time_s for r in recordings]),
        voltage_v=np.concatenate([r.voltage_v for r in recordings]),
        position=np.concatenate([r.position for r in recordings]),
        velocity=np.concatenate([r.velocity for r in recordings]),
        current_a=column("current_a"),
        battery_v=column("battery_v"),
        segments=tuple(segments),
        angle_rad_per_unit=angle,
    )


class ProgressBar:
    """A text bar on stderr, redrawn in place; silent unless enabled."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = max(1, total)
        self.done = 0
        self.enabled = enabled

    def step(self, label: str) -> None:
        self.done = min(self.total - 1, self.done + 1)
        self._draw(label)

    def finish(self) -> None:
        self.done = self.total
        self._draw("done")
        if self.enabled:
            sys.stderr.write("\n")

    def _draw(self, label: str) -> None:
        if not self.enabled:
            return
        width = 30
        filled = int(width * self.done / self.total)
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {100 * self.done // self.total:3d}% {label:<20s}")
        sys.stderr.flush()
