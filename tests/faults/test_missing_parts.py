"""A part the config asks for that cannot load is loud: the daemon logs an error naming the part,
the reason and the fix, and Health says degraded with it for as long as it runs; check-config
exits 1 naming it. The failure is a real ImportError with the dynamic loader's own words, raised
inside a subprocess (an import hook on ``pinocchio``, as a slim image without libgomp gives)."""

from __future__ import annotations

import argparse
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from structlog.testing import capture_logs

from faults_helpers import HandRobot, Outputs, RobotLoop, ServiceProcess, free_port, start_server, stop_server, wait_for
from physics_core.config import parse_config
from physics_core.tools import check_config, platform_check
from physics_core.tools.platform_check import SystemLibrary, explain_import_failure, glibc_problem
from physics_core.tools.wiring import load_parts

LOADER_ERROR = "libgomp.so.1: cannot open shared object file: No such file or directory"
NOT_LOADED = "mass tree (not loaded: libgomp.so.1 missing)"

HOOK = f'''
import sys

class NoOpenMP:
    """pinocchio fails as it does where libgomp1 is not installed."""

    def find_spec(self, name, path=None, target=None):
        if name == "pinocchio":
            raise ImportError("{LOADER_ERROR}")
        return None

sys.meta_path.insert(0, NoOpenMP())
'''


@pytest.fixture
def no_openmp(tmp_path, monkeypatch):
    """Subprocesses started from here cannot import pinocchio (sitecustomize on PYTHONPATH)."""
    hook_dir = tmp_path / "hook"
    hook_dir.mkdir()
    (hook_dir / "sitecustomize.py").write_text(HOOK)
    monkeypatch.setenv("PYTHONPATH", str(hook_dir))
    return hook_dir


def _config(tmp_path: Path) -> Path:
    path = tmp_path / "robot.toml"
    path.write_text(textwrap.dedent(f"""\
        [[mechanism]]
        name = "Elevator"
        kind = "linear"
        mass_kg = 6.0
        position_topic = "/Catalyst/Elevator/Position"

        [service]
        heartbeat_file = "{tmp_path / 'heartbeat'}"
        """))
    return path


def _check_config(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "physics_core.tools.cli", "check-config", str(path)],
                          capture_output=True, text=True, timeout=60)


def _run_daemon(config: Path, frames: int = 60) -> tuple[list[dict], Outputs, list]:
    """The daemon against a robot on a real NT server on 127.0.0.1; its log lines, the outputs,
    and every Health/Status from its first frame while the robot ran (at least ``frames``)."""
    port = free_port()
    server = start_server(port)
    outputs, robot = Outputs(server), HandRobot(server)
    position = robot.generic("/Catalyst/Elevator/Position", "double")
    try:
        service = ServiceProcess(config, port)
        try:
            with RobotLoop(robot):
                position.setDouble(0.4)
                assert wait_for(lambda: len(outputs.series("SampleTimestamp")) >= frames, 30.0), service.stderr[-10:]
                statuses = outputs.series("Health/Status")
        finally:
            assert service.stop() == 0, service.stderr[-10:]
        running = [i for i, s in enumerate(statuses) if not s.startswith("not running")]
        return service.events(), outputs, statuses[running[0]:]

    finally:
        robot.close()
        outputs.close()
        stop_server(server)


def test_a_part_that_cannot_load_is_an_error_and_health_names_it_while_it_lasts(tmp_path, no_openmp):
    events, outputs, statuses = _run_daemon(_config(tmp_path))
    errors = {e["part"]: e for e in events if e["event"] == "part_unavailable"}
    # the mechanisms ask for the mass tree, the defaults for planning; both import pinocchio
    assert sorted(errors) == ["mass tree", "planning"]
    for error in errors.values():
        assert error["level"] == "error"
        assert LOADER_ERROR in error["reason"]
        assert error["fix"] == "sudo apt install libgomp1"
    assert errors["mass tree"]["asked_for_by"] == "[[mechanism]] tables"
    assert not any(e["event"] == "extension_unavailable" for e in events)
    started = next(e for e in events if e["event"] == "service_started")
    assert started["extensions"] == ["identification"]  # the default battery topics ask for it; no pinocchio
    assert len(statuses) >= 50 and all(s.startswith("degraded - ") and NOT_LOADED in s for s in statuses)
    degraded = outputs.last("Health/DegradedInputs")
    assert NOT_LOADED in degraded and "planning (not loaded: libgomp.so.1 missing)" in degraded
    assert outputs.last("Health/Healthy") is False
    assert outputs.series("Mass/CenterOfMass") == []


def test_control_with_every_part_loading_the_daemon_is_silent_about_parts(tmp_path):
    events, outputs, statuses = _run_daemon(_config(tmp_path), frames=20)
    assert [e for e in events if e["event"] == "part_unavailable"] == []
    assert not any("not loaded" in s for s in statuses)
    assert not any("not loaded" in entry for entry in outputs.last("Health/DegradedInputs"))
    assert outputs.series("Mass/CenterOfMass")


def test_check_config_exits_1_naming_each_part_that_cannot_load(tmp_path, no_openmp):
    result = _check_config(_config(tmp_path))
    assert result.returncode == 1, result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 2, lines
    assert lines[0].startswith(f"{tmp_path / 'robot.toml'}: mass tree (asked for by [[mechanism]] tables) cannot load: ")
    assert lines[1].startswith(f"{tmp_path / 'robot.toml'}: planning ")
    assert all(LOADER_ERROR in line and line.endswith("fix: sudo apt install libgomp1") for line in lines)
    assert result.stdout.splitlines()[-1] == "parts loaded: identification"  # the one without pinocchio


def test_control_check_config_exits_0_when_every_part_loads(tmp_path):
    result = _check_config(_config(tmp_path))
    assert (result.returncode, result.stderr) == (0, "")
    assert result.stdout.splitlines()[-1] == "parts loaded: mass tree, identification, planning"


def test_a_part_the_config_does_not_ask_for_is_not_even_imported(monkeypatch):
    monkeypatch.setitem(sys.modules, "physics_core.models.mass_extension", None)  # import raises ImportError
    no_planning = {"constraints": {"enabled": False}, "capability": {"enabled": False}}
    with capture_logs() as logs:
        loaded = load_parts(parse_config(no_planning), logger=_structlog())
    assert (loaded.unavailable, logs, loaded.loaded) == ([], [], ["identification"])
    arm = {"name": "Arm", "kind": "rotational", "mass_kg": 3.0, "position_topic": "/Arm"}
    with capture_logs() as logs:
        loaded = load_parts(parse_config({**no_planning, "mechanism": [arm]}), logger=_structlog())
    assert [(m.part.name, m.fix) for m in loaded.unavailable] == [
        ("mass tree", "reinstall Physics Core (pip install --force-reinstall physics-core)")]
    assert [(e["event"], e["log_level"], e["part"]) for e in logs] == [("part_unavailable", "error", "mass tree")]
    assert loaded.loaded == ["identification"]


def _structlog():
    import structlog

    return structlog.get_logger()


@pytest.mark.parametrize("error, short, fix", [
    (ImportError(LOADER_ERROR), "libgomp.so.1 missing", "sudo apt install libgomp1"),
    (OSError("libatomic.so.1: cannot open shared object file: No such file or directory"),
     "libatomic.so.1 missing", "sudo apt install libatomic1"),
    (ImportError("libquadmath.so.0: cannot open shared object file: No such file or directory"),
     "libquadmath.so.0 missing", "sudo apt install libquadmath0"),
    (ImportError("libfoo.so.3: cannot open shared object file: No such file or directory"),
     "libfoo.so.3 missing", "install the system package that provides libfoo.so.3 (apt-file search libfoo.so.3)"),
    (ModuleNotFoundError("No module named 'pinocchio'", name="pinocchio"), "no module pinocchio",
     "pip install pin into Physics Core's venv"),
])
def test_an_import_failure_names_its_fix(error, short, fix):
    assert explain_import_failure(error) == (short, fix)


def test_each_library_is_looked_for_only_where_its_wheels_link_it(monkeypatch):
    absent = {"libatomic.so.1", "libquadmath.so.0"}

    def dlopen(soname):
        if soname in absent:
            raise OSError(f"{soname}: cannot open shared object file: No such file or directory")

    monkeypatch.setattr(platform_check.ctypes, "CDLL", dlopen)
    assert [lib.apt_package for lib in platform_check.missing_libraries("aarch64")] == ["libatomic1"]
    assert [lib.apt_package for lib in platform_check.missing_libraries("x86_64")] == ["libquadmath0"]


def test_glibc_floor_is_checked_on_aarch64_only():
    assert glibc_problem("x86_64", (2, 31)) is None
    assert glibc_problem("aarch64", (2, 35)) is None and glibc_problem("aarch64", (2, 36)) is None
    old = glibc_problem("aarch64", (2, 31))
    assert old.startswith("platform: glibc 2.31 is older than the 2.35 the aarch64 wheels need")
    assert "no glibc found" in glibc_problem("aarch64", None)
    assert platform_check.glibc_version() is not None  # this machine is glibc (Debian)


def test_check_config_names_a_missing_system_library_with_its_apt_command(tmp_path, monkeypatch, capsys):
    """A real dlopen failure: a soname no machine has, in place of the known list."""
    missing = SystemLibrary("libphysicscore-absent.so.9", "libphysicscore-absent9", "a test")
    monkeypatch.setattr(platform_check, "SYSTEM_LIBRARIES", (*platform_check.SYSTEM_LIBRARIES, missing))
    config = tmp_path / "robot.toml"
    config.write_text("[constraints]\nenabled = false\n[capability]\nenabled = false\n")
    code = check_config.run(argparse.Namespace(file=str(config)))
    err = capsys.readouterr().err.splitlines()
    assert code == 1
    assert err == ["platform: libphysicscore-absent.so.9 missing (needed by a test): sudo apt install libphysicscore-absent9"]
    monkeypatch.setattr(platform_check, "SYSTEM_LIBRARIES", platform_check.SYSTEM_LIBRARIES[:-1])
    assert check_config.run(argparse.Namespace(file=str(config))) == 0
