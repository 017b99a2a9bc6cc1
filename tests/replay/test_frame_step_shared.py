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


def test_a_replay_names_the_extensions_degraded_inputs_as_the_daemon_does():
    """Replay merges the extensions' degraded inputs into its health as the daemon's frame does
    (it once reported the core's alone); a config without mechanisms stays as the core says."""
    from physics_core.config import parse_config
    from physics_core.core.types import ChassisSpeeds, PhysicsSample, Pose2
    from physics_core.simulation.replay import PhysicsReplay
    from physics_core.tools.wiring import build_core, build_extensions

    samples = [PhysicsSample(0.02 * i, Pose2(0.02 * i, 0.0, 0.0), ChassisSpeeds(1.0, 0.0, 0.0)) for i in range(1, 60)]
    replay = PhysicsReplay(samples)
    with_arm = parse_config({"inputs": {"acceleration": "", "yaw_rate": "", "module_states": ""},
                             "mechanism": [{"name": "Elevator", "mass_kg": 5.0}]})
    result = replay.run(lambda: build_core(with_arm), extensions=build_extensions(with_arm))
    assert "Elevator position" in result.degraded_inputs
    assert result.health_status.startswith("degraded - missing") and "Elevator position" in result.health_status
    plain = parse_config({"inputs": {"acceleration": "", "yaw_rate": "", "module_states": ""}})
    control = replay.run(lambda: build_core(plain), extensions=build_extensions(plain))
    assert control.degraded_inputs == () and control.health_status == "healthy (BALANCED)"
