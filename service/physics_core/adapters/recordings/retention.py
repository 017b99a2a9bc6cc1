"""Recording files named and kept as WPILib's ``DataLogManager`` keeps the roboRIO's, so a team
finds the coprocessor's recording of a match by the same name as the robot's and a day at an
event never fills the disk.

Naming: a recording starts as ``FRC_<yyyyMMdd>_<HHmmss>.wpilog`` (UTC, when it was opened); once
``/FMSInfo`` says the FMS is attached with a match, it is renamed once to
``FRC_<yyyyMMdd>_<HHmmss>_<event>_<P|Q|E><match>.wpilog`` (the time of the rename, as
DataLogManager does). Retention: the ``FRC_*.wpilog`` files in the directory are deleted oldest
first (by modification time) while they hold more than ``max_total_bytes`` or the disk has less
than ``min_free_bytes`` free; the file being written is never deleted, and, as DataLogManager
does, the free-space rule stops with ``FREE_SPACE_KEEP_FILES`` files left (the space may be
another program's to give back).
"""

from __future__ import annotations

import os
import re
import shutil
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

__all__ = [
    "FREE_SPACE_KEEP_FILES",
    "MATCH_TYPE_LETTERS",
    "Deleted",
    "match_file_name",
    "prune",
    "recordings_in",
    "start_file_name",
    "unused_path",
]

#: FMSInfo/MatchType (WPILib's MatchType enum: 0 none, 1 practice, 2 qualification, 3 elimination).
MATCH_TYPE_LETTERS = {1: "P", 2: "Q", 3: "E"}
#: The free-space rule leaves at least this many recordings (DataLogManager's kFileCountThreshold).
FREE_SPACE_KEEP_FILES = 10
#: FMSInfo/FMSControlData's "FMS attached" bit (HAL's control word: enabled 1, auto 2, test 4,
#: e-stop 8, FMS attached 16, DS attached 32).
FMS_ATTACHED_BIT = 0x10

_UNSAFE = re.compile(r"[^A-Za-z0-9-]+")


def start_file_name(now_utc: datetime) -> str:
    """The name a recording opens with: ``FRC_20240910_002841.wpilog``."""
    return f"FRC_{now_utc:%Y%m%d_%H%M%S}.wpilog"


def match_file_name(now_utc: datetime, event: str, match_type: int, match_number: int) -> str | None:
    """The name once the match is known (``FRC_20240910_002841_CASJ_Q12.wpilog``), or None while
    FMSInfo names no match (type none, or number 0). The event name keeps only letters, digits and
    hyphens (safe in a file name, never a path)."""
    letter = MATCH_TYPE_LETTERS.get(match_type)
    if letter is None or match_number <= 0:
        return None
    return f"FRC_{now_utc:%Y%m%d_%H%M%S}_{_UNSAFE.sub('', event)}_{letter}{match_number}.wpilog"


@dataclass(frozen=True, slots=True)
class Deleted:
    """A recording the retention deleted, its size, and which limit it was deleted for."""

    path: Path
    size_bytes: int
    reason: str


def recordings_in(directory: Path) -> list[Path]:
    """The ``FRC_*.wpilog`` files in ``directory``, oldest first (modification time, then name)."""
    found = []
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return []
    for entry in entries:
        if entry.name.startswith("FRC_") and entry.name.endswith(".wpilog") and entry.is_file(follow_symlinks=False):
            try:
                found.append((entry.stat(follow_symlinks=False).st_mtime_ns, entry.name, Path(entry.path)))
            except OSError:
                continue  # deleted meanwhile
    return [path for _, _, path in sorted(found)]


def prune(
    directory: Path,
    *,
    writing: Path | None,
    max_total_bytes: int,
    min_free_bytes: int,
    free_bytes=None,
) -> list[Deleted]:
    """Delete the oldest recordings until the directory is within ``max_total_bytes`` and the disk
    has ``min_free_bytes`` free; ``writing`` (the open recording) is never deleted. Returns what
    was deleted. ``free_bytes(directory) -> int`` is the disk's free space (``shutil.disk_usage``
    unless a caller passes one)."""
    free_of = free_bytes or (lambda place: shutil.disk_usage(place).free)
    files = recordings_in(directory)
    sizes = {}
    for path in files:
        try:
            sizes[path] = path.stat().st_size
        except OSError:
            continue
    total = sum(sizes.values())
    try:
        free = free_of(directory)
    except OSError:
        free = None
    candidates = [p for p in files if p in sizes and (writing is None or p.name != writing.name)]
    remaining = len(sizes)
    deleted: list[Deleted] = []
    for path in candidates:
        over_total = total > max_total_bytes
        short_of_space = free is not None and free < min_free_bytes and remaining > FREE_SPACE_KEEP_FILES
        if not (over_total or short_of_space):
            break
        try:
            path.unlink()
        except OSError:
            continue  # someone else's file, or gone: the next one
        size = sizes[path]
        total -= size
        remaining -= 1
        if free is not None:
            free += size
        reason = (f"the recordings held more than {max_total_bytes / 1e6:g} MB" if over_total
                  else f"less than {min_free_bytes / 1e6:g} MB free on the disk")
        deleted.append(Deleted(path, size, reason))
    return deleted


def unused_path(directory: Path, name: str) -> Path:
    """``directory / name``, or with ``_2``, ``_3`` ... before the suffix when that file exists
    (a service restarted within the same second must not overwrite the last recording)."""
    path = directory / name
    stem, suffix = name.rsplit(".", 1)
    n = 1
    while path.exists():
        n += 1
        path = directory / f"{stem}_{n}.{suffix}"
    return path
