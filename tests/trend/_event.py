"""Load the seeded synthetic event writer (``bench/trend_event.py``) for the tests."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

_PATH = Path(__file__).resolve().parents[2] / "bench" / "trend_event.py"
_spec = importlib.util.spec_from_file_location("trend_event", _PATH)
assert _spec is not None and _spec.loader is not None
trend_event = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("trend_event", trend_event)  # dataclasses look their module up by name
_spec.loader.exec_module(trend_event)
