"""Load the benchmark's seeded generator (``bench/mismatch_cases.py``) for the tests."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

from shared_data import TEAM581_SYSID

_PATH = Path(__file__).resolve().parents[2] / "bench" / "mismatch_cases.py"
_spec = importlib.util.spec_from_file_location("mismatch_cases", _PATH)
assert _spec is not None and _spec.loader is not None
cases = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("mismatch_cases", cases)  # dataclasses look their module up by name
_spec.loader.exec_module(cases)

REAL_581 = TEAM581_SYSID
