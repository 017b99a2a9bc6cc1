"""Where the project's shared material is: the real recordings and the reference's facts.

It sits beside the repository (``../shared``, as DEVELOPERS.md puts it). A checkout elsewhere can
point at it with ``PHYSICS_CORE_SHARED``; ``/work/shared`` is the last place looked.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["REAL_DATA", "REFERENCE", "SHARED", "TEAM302_WPILOG", "TEAM581_SYSID"]


def _find_shared() -> Path:
    repo = Path(__file__).resolve().parent.parent
    candidates = [Path(p) for p in (os.environ.get("PHYSICS_CORE_SHARED"),) if p]
    candidates += [repo.parent / "shared", Path("/work/shared")]
    for candidate in candidates:
        if (candidate / "data" / "real").is_dir():
            return candidate
    return candidates[0]  # absent: tests that need it fail naming this path


SHARED = _find_shared()
REAL_DATA = SHARED / "data" / "real"
REFERENCE = SHARED / "reference"
TEAM302_WPILOG = REAL_DATA / "team302-2024-swerve-practice.wpilog"
TEAM581_SYSID = REAL_DATA / "team581-2022-compbot-drivetrain-sysid.json"
