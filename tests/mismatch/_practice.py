"""Load the seeded AdvantageKit-format swerve log writer (``bench/practice_log.py``) for the tests."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

_PATH = Path(__file__).resolve().parents[2] / "bench" / "practice_log.py"
_spec = importlib.util.spec_from_file_location("practice_log", _PATH)
assert _spec is not None and _spec.loader is not None
practice = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("practice_log", practice)  # dataclasses look their module up by name
_spec.loader.exec_module(practice)
