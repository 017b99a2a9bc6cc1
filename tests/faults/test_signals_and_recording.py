"""``physics-core run`` as systemd runs it, a robot publishing at 100 Hz: SIGTERM and SIGINT end it
with exit 0 and a closed, readable recording holding every frame the robot saw; a recording
directory that cannot be created, or a disk that fills, costs the recording only, said once."""

from __future__ import annotations

import json
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from wpiutil.log import DataLogReader

from faults_helpers import (
    HandRobot,
    Outputs,
    RobotLoop,
    ServiceProcess,
    free_port,
    start_server,
    stop_server,
    wait_for,
    write_config,
)


@pytest.fixture
def robot_server():
    port = free_port()
    server = start_server(port)
    outputs = Outputs(server)
    robot = HandRobot(server)
    yield server, port, outputs, robot
    robot.close()
    outputs.close()
    stop_server(server)


def read_recording(path: Path) -> dict[str, list]:
    """Every record of a .wpilog, by entry name (the reader fails on a truncated file)."""
    reader = DataLogReader(str(path))
    assert reader.isValid(), f"{path} is not a readable .wpilog"
    names, records = {}, {}
    for record in reader:
        if record.isStart():
            data = record.getStartData()
            names[data.entry] = (data.name, data.type)
        elif not record.isControl():
            name, kind = names[record.getEntry()]
            value = record.getDouble() if kind == "double" else record.getRaw()
            records.setdefault(name, []).append(value)
    return records


def run_until_frames(server_bits, tmp_path, *, frames: int = 40, **kwargs) -> tuple[ServiceProcess, list]:
    _, port, outputs, robot = server_bits
    service = ServiceProcess(write_config(tmp_path), port, **kwargs)
    with RobotLoop(robot):
        seen = wait_for(lambda: len(outputs.series("SampleTimestamp")) >= frames, 20.0)
        return service, seen


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_under_load_exits_0_with_the_recording_closed_and_readable(robot_server, tmp_path, signum):
    _, port, outputs, robot = robot_server
    record_dir = tmp_path / "rec"
    service = ServiceProcess(write_config(tmp_path), port, record=record_dir)
    with RobotLoop(robot):
        assert wait_for(lambda: len(outputs.series("SampleTimestamp")) >= 60, 20.0), service.stderr[-20:]
        code = service.stop(signum)  # while the robot is still publishing
    assert code == 0, service.stderr[-20:]
    events = service.events()  # every stdout line is a JSON object, for journald
    names = [e["event"] for e in events]
    assert {"event": "stop_requested", "signal": signum.name}.items() <= next(
        e for e in events if e["event"] == "stop_requested").items()
    assert names[-1] == "service_stopped"
    recordings = list(record_dir.glob("*.wpilog"))
    assert len(recordings) == 1
    recorded = read_recording(recordings[0])
    seen = set(outputs.series("SampleTimestamp"))
    assert seen and seen <= set(recorded["NT:/Catalyst/Physics/SampleTimestamp"])
    assert len(recorded["NT:/Catalyst/Swerve/Pose"]) >= len(seen)


#: a log line whose writing is interrupted by SIGTERM, as a daemon's can be at any moment
_SIGNAL_MID_LINE = """
import signal, sys
import structlog
from physics_core.tools import logging_setup
from physics_core.tools.stop_signals import StopOnSignal

class SignalMidLine:
    raised = False
    def write(self, text):
        if not SignalMidLine.raised:  # inside structlog's print, holding its lock for this stream
            SignalMidLine.raised = True
            signal.raise_signal(signal.SIGTERM)
        sys.stdout.write(text)
    def flush(self):
        sys.stdout.flush()

logging_setup.configure("info", json=True, stream=SignalMidLine())
log = structlog.get_logger(component="test")
stop = StopOnSignal().install()
log.info("health_changed", status="nominal")
stop.log_request(log)
log.info("service_stopped", stopped=stop.is_set())
"""


def test_a_signal_that_lands_while_a_log_line_is_written_still_stops_the_loop():
    """The bug: the SIGTERM handler logged ``stop_requested`` itself. A signal that arrived while
    the main thread was writing a log line ran the handler inside that write, holding structlog's
    print lock, and the handler's own line waited on it forever (1 in 20 SIGTERMs under load)."""
    done = subprocess.run([sys.executable, "-c", _SIGNAL_MID_LINE], capture_output=True, text=True, timeout=30)
    assert done.returncode == 0, done.stderr[-2000:]
    events = [json.loads(line) for line in done.stdout.splitlines() if line.strip()]
    assert [e["event"] for e in events] == ["health_changed", "stop_requested", "service_stopped"]
    assert events[1]["signal"] == "SIGTERM" and events[2]["stopped"] is True


def _recording_events(service: ServiceProcess) -> list[dict]:
    return [e for e in service.events() if e["event"].startswith("recording_")]


def test_a_recording_directory_that_cannot_be_made_costs_the_recording_only(robot_server, tmp_path):
    blocker = tmp_path / "not-a-directory"
    blocker.write_text("a file where the recording directory should be")
    _, port, outputs, robot = robot_server
    service = ServiceProcess(write_config(tmp_path), port, record=blocker / "rec")
    with RobotLoop(robot):
        assert wait_for(lambda: len(outputs.series("SampleTimestamp")) >= 40, 20.0), service.stderr[-20:]
        code = service.stop()
    assert code == 0, service.stderr[-20:]
    said = _recording_events(service)
    assert [e["event"] for e in said] == ["recording_unavailable"], said
    assert str(blocker) in said[0]["path"] and said[0]["reason"]


def _fills_up(service_factory, outputs, robot) -> ServiceProcess:
    service = service_factory()
    with RobotLoop(robot):
        assert wait_for(lambda: any(e["event"] == "recording_stopped" for e in _safe_events(service)), 20.0), (
            service.lines[-5:], service.stderr[-20:])
        before = len(outputs.series("SampleTimestamp"))
        assert wait_for(lambda: len(outputs.series("SampleTimestamp")) >= before + 50, 10.0)  # carries on
        code = service.stop()
    assert code == 0, service.stderr[-20:]
    return service


def _safe_events(service):
    try:
        return service.events()
    except ValueError:
        return []


def test_a_recording_that_hits_a_file_size_limit_stops_once_and_the_service_carries_on(robot_server, tmp_path):
    _, port, outputs, robot = robot_server
    limit = 48 * 1024

    def small_files():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    service = _fills_up(lambda: ServiceProcess(write_config(tmp_path), port, record=tmp_path / "rec",
                                               preexec_fn=small_files), outputs, robot)
    said = _recording_events(service)
    assert [e["event"] for e in said] == ["recording_stopped"], said


def test_a_full_disk_stops_the_recording_once_and_the_service_carries_on(robot_server, tmp_path):
    mount = tmp_path / "full"
    mount.mkdir()
    made = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mount)],
                          capture_output=True, text=True)
    if made.returncode != 0:
        pytest.skip(f"cannot mount a tiny tmpfs here ({made.stderr.strip() or 'not root'}); "
                    "the file-size-limit test covers the same write failure")
    try:
        _, port, outputs, robot = robot_server
        service = _fills_up(lambda: ServiceProcess(write_config(tmp_path), port, record=mount), outputs, robot)
        said = _recording_events(service)
        assert [e["event"] for e in said] == ["recording_stopped"], said
        assert "space" in said[0]["reason"].lower()
    finally:
        subprocess.run(["umount", str(mount)], capture_output=True)
