"""The daemon and replay run one frame step (``frame_step.FrameStep``): neither writes out the
core, extension and telemetry calls of a frame itself, and replay does not reach into the daemon."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "service" / "physics_core"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    return {node.module or "" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)} | {
        alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names
    }


def _core_calls(path: Path) -> set[str]:
    """The methods called on anything named ``core`` (``core.update``, ``self.core.analyze``)."""
    return {node.func.attr for node in ast.walk(ast.parse(path.read_text()))
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
            and ast.unparse(node.func.value).split(".")[-1] == "core"}


def test_replay_does_not_import_the_daemon():
    for path in (PACKAGE / "tools" / "replay.py", PACKAGE / "simulation" / "replay.py"):
        assert "physics_core.tools.daemon" not in _imports(path), path


def test_the_frame_is_stepped_in_frame_step_only():
    for path in (PACKAGE / "tools" / "daemon.py", PACKAGE / "simulation" / "replay.py"):
        assert "physics_core.frame_step" in _imports(path), path
        assert not _core_calls(path) & {"update", "observe", "analyze", "telemetry", "predict_launch_state"}, path
