"""``physics-core run``: the coprocessor daemon, an NT4 client between robot code and the core.

Per robot loop: drain every input queue, assemble one sample (``adapters/assembly.py``, the
seam ``replay`` shares), run the frame step replay also runs (``frame_step.py``: the extensions'
``prepare``, ``PhysicsCore.update`` and ``observe``, the extensions' ``step``), then publish
CONTRACT section 4.1 and 4.2 stamped with the sample's robot time, and flush once. This module
keeps the NT loop, the recording and the systemd upkeep; what a config builds is ``wiring.py``. With no sample the ``Health/*`` topics and
``Heartbeat`` are refreshed at 10 Hz saying how stale the estimate is. The robot going away is
normal: ntcore keeps retrying, the loop keeps running, and a robot clock that goes back resets
the estimate.

In-process API (tests, the demo, the benchmark)::

    service = Service(config, server="127.0.0.1", port=port, heartbeat_file=tmp / "hb")
    with service.run_in_thread():          # start(), the loop in a thread, then stop()
        service.wait_connected(5.0)
        ...                                 # service.core, .frames_published, .outputs.topics
    # or drive it by hand: service.start(); service.step(); ...; service.stop()

``strict=True`` makes the loop re-raise a failure (tests); in service a failure in one frame is
logged (rate-limited), counted and skipped.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import stat
import statistics
import threading
import time
from collections import deque
from dataclasses import replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterator, Sequence

import ntcore
import structlog

from physics_core.adapters.recordings.wpilog_writer import BATCH_MARKER_ENTRY
from physics_core.adapters.nt.inputs import NtInputs, RawValue, input_specs
from physics_core.adapters.nt.outputs import NtOutputs
from physics_core.core.health import DegradedInput, PhysicsHealth, merge_degraded
from physics_core.core.telemetry import TelemetryValue
from physics_core.errors import ConfigurationError
from physics_core.frame_step import FrameStep
from physics_core.tools import sd_notify
from physics_core.tools.stop_signals import StopOnSignal
from physics_core.tools.wiring import build_assembler, build_core, extension_input_topics, load_parts

__all__ = [
    "Service",
    "add_arguments",
    "run",
    "team_addresses",
    "team_to_address",
]

# Lazy, with its context: bound at import it would freeze structlog's defaults (console
# lines, no level filter) before logging_setup.configure() runs.
log = structlog.get_logger(component="daemon")

#: Health/* and Heartbeat are refreshed this often when no sample arrives (s).
STALE_REFRESH_S = 0.1
#: How long a loop's first value waits for the rest of that loop still in flight (s).
LOOP_SETTLE_S = 0.005
#: The heartbeat file is touched this often (s); Docker's HEALTHCHECK reads its age.
HEARTBEAT_FILE_PERIOD_S = 1.0
#: The recording's name (FMSInfo) and the directory's size are checked this often (s).
RECORDING_CHECK_PERIOD_S = 1.0
#: A repeated problem with the same input is logged at most this often (s), with a count.
PROBLEM_LOG_PERIOD_S = 5.0

def team_to_address(team: int) -> str:
    """The roboRIO's address for an FRC team number: 10.TE.AM.2 (team 1234 -> 10.12.34.2)."""
    if isinstance(team, bool) or not isinstance(team, int) or not 1 <= team <= 25599:
        raise ValueError(f"team: must be a team number from 1 to 25599, got {team!r}")
    return f"10.{team // 100}.{team % 100}.2"


def team_addresses(team: int) -> list[str]:
    """Where ntcore looks for a team's robot, in order: the radio network, USB, then mDNS."""
    return [team_to_address(team), "172.22.11.2", f"roboRIO-{team}-FRC.local", f"roboRIO-{team}-FRC.lan"]


def config_write_risk(path: str | Path) -> str | None:
    """Why this process could change the config file it reads, or None when it cannot. NT4 has no
    authentication, so a service that can rewrite its own config (or is root) turns a bug in it
    into a changed robot model; install the file owned by root, mode 0644, in a root-owned
    directory, and run the service as its own user (docs/security.md)."""
    euid = os.geteuid()
    if euid == 0:
        return "the service runs as root"
    groups = {os.getegid(), *os.getgroups()}
    target = Path(path).resolve()
    for place, what in ((target, "the config file"), (target.parent, "its directory")):
        try:
            info = os.stat(place)
        except OSError:
            continue
        if info.st_uid == euid:
            return f"{what} belongs to the service's own user"
        if info.st_mode & stat.S_IWOTH:
            return f"{what} is writable by every user"
        if info.st_mode & stat.S_IWGRP and info.st_gid in groups:
            return f"{what} is writable by the service's group"
    return None


class _RateLimited:
    """Logs a repeating condition when it first appears, then at most once a period with a count."""

    def __init__(self, period_s: float) -> None:
        self.period_s = period_s
        self._last: dict[str, tuple[float, int]] = {}

    def should_log(self, key: str, now: float) -> int | None:
        last = self._last.get(key)
        if last is None or now - last[0] >= self.period_s:
            count = 1 if last is None else last[1] + 1
            self._last[key] = (now, 0)
            return count
        self._last[key] = (last[0], last[1] + 1)
        return None


def _percentiles(values) -> tuple[float, float] | None:
    ordered = sorted(values)
    if not ordered:
        return None
    return statistics.median(ordered), ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))]


class Service:
    """The daemon as an object: NT client, assembler, core, extensions and publishers."""

    def __init__(
        self,
        config,
        *,
        server: str | None = None,
        team: int | None = None,
        port: int | None = None,
        record_dir: str | Path | None = None,
        heartbeat_file: str | Path | None = None,
        strict: bool = False,
        extensions: Sequence | None = None,
    ) -> None:
        self.config = config
        network = config.network
        self.port = int(port if port is not None else network.port)
        if server:
            self.servers = [server]
        elif team is not None:
            self.servers = team_addresses(team)
        elif network.server:
            self.servers = [network.server]
        elif network.team is not None:
            self.servers = team_addresses(network.team)
        else:
            raise ConfigurationError(
                f"{config.source}: network: no NT server; pass --server HOST or --team N, "
                "or set [network] server or team"
            )
        self.identity = network.identity or "physics-core"
        self.root = network.output_root
        self.record_dir = Path(record_dir) if record_dir else None
        self.heartbeat_file = Path(heartbeat_file if heartbeat_file is not None else config.service.heartbeat_file)
        self.strict = strict
        loaded = load_parts(config, log) if extensions is None else None
        self.extensions = list(loaded.extensions if loaded is not None else extensions)
        #: the parts the config asks for that cannot load, named in Health/DegradedInputs while it runs
        self.unavailable_parts = tuple(p.degraded for p in loaded.unavailable) if loaded else ()
        self._ext_topics = extension_input_topics(self.extensions)
        ext_inputs = {topic.key: topic.nt_type for topic in self._ext_topics}
        self.core = build_core(config)
        self.assembler = build_assembler(config, ext_inputs)
        self.frame_step = FrameStep(self.core, self.extensions, flight_time_s=config.launch.flight_time_s)

        self.inst: ntcore.NetworkTableInstance | None = None
        self.inputs: NtInputs | None = None
        self.outputs: NtOutputs | None = None
        self.recorder = None
        self.recording_path: Path | None = None
        self._fms = None  # the /FMSInfo reader that names the recording once the match is known
        self._recording_named_for_match = False
        self._fms_match_seen = None
        self._last_recording_check_mono = -math.inf
        self._connection_events: deque = deque()
        self._connection_listener = None
        self.connected = False
        self.started = False

        self.heartbeat = 0
        self.frames_published = 0
        self.stale_refreshes = 0
        self.problem_count = 0
        self.failure_count = 0
        self.skipped_outputs = 0
        self.clock_resets = 0
        #: steps that waited (LOOP_SETTLE_S at most) for the rest of a loop still in flight
        self.settle_waits = 0
        self._offset_us: int | None = None
        self._last_publish_mono = -math.inf
        self._last_frame_mono: float | None = None
        self._last_sample_s: float | None = None
        self._degraded: tuple[str, ...] = ()
        self._last_status: str | None = None
        self._last_kind: str | None = None
        self._latencies_ms: deque[float] = deque(maxlen=3000)
        #: CPU time of the loop thread per frame (ms), for the summary line and bench/nt_latency.py:
        #: the whole step that published it, its wait included (a blocked wait costs no CPU; its
        #: wake-up does, and a wait that read values would otherwise hide that work)
        self._cpu_ms: deque[float] = deque(maxlen=3000)
        #: the thread running ``run()`` (bench/nt_latency.py reads its CPU clock), None before
        self.loop_thread_id: int | None = None
        self._problem_log = _RateLimited(PROBLEM_LOG_PERIOD_S)
        self._failure_log = _RateLimited(PROBLEM_LOG_PERIOD_S)
        self._watchdog_s = sd_notify.watchdog_interval_s()
        self._last_watchdog_mono = -math.inf
        self._last_heartbeat_file_mono = -math.inf
        self._heartbeat_file_ok = True
        self._summary_mono = time.monotonic()
        self._window = {"frames": 0, "problems": 0, "refreshes": 0}
        self._thread_error: BaseException | None = None

    # --- lifecycle -------------------------------------------------------------------------

    def start(self) -> None:
        """Subscribe, start the NT client and (with ``record_dir``) the recording; READY=1."""
        if self.started:
            return
        inst = ntcore.NetworkTableInstance.create()
        self.inst = inst
        self.inputs = NtInputs(inst, input_specs(self.config, self._ext_topics))
        self.outputs = NtOutputs(inst, self.root)
        # the loop waits on the input subscribers' own NT handles (no Python call per value)
        self.inputs.enable_wait()
        self._connection_listener = ntcore.NetworkTableListener.createConnectionListener(
            inst, True, self._on_connection
        )
        if self.record_dir is not None:
            self._open_recording()
        inst.startClient4(self.identity)
        inst.setServer([(host, self.port) for host in self.servers])
        self.started = True
        where = f"{', '.join(self.servers)} port {self.port}"
        log.info("service_started", identity=self.identity, server=where, output_root=self.root,
                 profile=self.core.profile.value, extensions=[e.name for e in self.extensions],
                 inputs=[s.topic for s in self.inputs.specs],
                 recording=str(self.recording_path) if self.recording_path else None)
        sd_notify.notify(f"READY=1\nSTATUS=waiting for the NT server at {where}")

    def stop(self) -> None:
        """Close listeners (a live one aborts the process at exit), stop the client, close files."""
        if not self.started:
            return
        self.started = False
        sd_notify.notify("STOPPING=1")
        if self._connection_listener is not None:
            self._connection_listener.close()
            self._connection_listener = None
        if self.inputs is not None:
            self.inputs.close()
        if self.outputs is not None:
            self.outputs.close()
        if self.inst is not None:
            self.inst.stopClient()
            ntcore.NetworkTableInstance.destroy(self.inst)
            self.inst = None
        if self.recorder is not None:
            try:
                self.recorder.close()
            except OSError as error:
                self._recording_failed(error)
            self.recorder = None
        if self._fms is not None:
            self._fms.close()
            self._fms = None
        log.info("service_stopped", frames=self.frames_published, heartbeat=self.heartbeat)

    def run(self, stop_event: threading.Event | StopOnSignal) -> None:
        """The loop, in this thread, until ``stop_event`` is set."""
        self.loop_thread_id = threading.get_ident()
        while not stop_event.is_set():
            self.step()

    @contextlib.contextmanager
    def run_in_thread(self) -> Iterator[Service]:
        """Start, run the loop in a thread for the ``with`` body, then stop (re-raising a failure
        of the loop in strict mode)."""
        stop_event = threading.Event()
        self.start()

        def loop() -> None:
            try:
                self.run(stop_event)
            except BaseException as error:  # handed to the caller below
                self._thread_error = error

        thread = threading.Thread(target=loop, name="physics-core-loop", daemon=True)
        thread.start()
        try:
            yield self
        finally:
            stop_event.set()
            self.wake()
            thread.join(timeout=5.0)
            self.stop()
            if self._thread_error is not None:
                # The loop's own failure explains whatever the body saw; it goes first.
                raise self._thread_error

    def wait_connected(self, timeout_s: float) -> bool:
        """Wait (bounded) until connected and clock-synced to the server."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.inst is not None and self.inst.getServerTimeOffset() is not None:
                return True
            time.sleep(0.01)
        return False

    # --- the loop --------------------------------------------------------------------------

    def step(self, timeout_s: float | None = None) -> int:
        """One cycle: wait for input (at most a stale-refresh period), drain, assemble, run the
        core, publish. Returns the number of frames published."""
        wait = STALE_REFRESH_S if timeout_s is None else timeout_s
        cpu_start_s = time.thread_time()
        self.inputs.wait(wait)
        now_mono = time.monotonic()
        self._handle_connection_events()
        offset = self.inst.getServerTimeOffset()
        if offset is not None:
            self._offset_us = offset
        keep_raw = self.recorder is not None
        events, raw = self.inputs.drain(keep_raw)
        arrival_us = ntcore._now()
        self.assembler.push_all(events)
        # The first value of a loop wakes us while the rest of it may still be in ntcore's
        # hands: wait a moment (bounded) for the inputs the last loop had.
        deadline = time.monotonic() + LOOP_SETTLE_S
        waited = False
        while events and self.assembler.waiting_for():
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            if not waited:
                self.settle_waits += 1
                waited = True
            self.inputs.wait(remaining)
            more, more_raw = self.inputs.drain(keep_raw)
            self.assembler.push_all(more)
            raw.extend(more_raw)
        if raw and self.recorder is not None:
            try:
                self._record_inputs(raw)
            except OSError as error:
                self._recording_failed(error)
        assembly = self.assembler.assemble()
        if assembly.problems:
            self._log_problems(assembly.problems, now_mono)
        published = 0
        for frame in assembly.frames:
            try:
                self._process(frame, arrival_us)
                published += 1
            except Exception as error:
                self.failure_count += 1
                if self.strict:
                    raise
                count = self._failure_log.should_log(type(error).__name__, now_mono)
                if count is not None:
                    log.error("frame_failed", t_s=frame.sample.timestamp_s, count=count,
                              reason=f"{type(error).__name__}: {error}")
        if published:
            self._last_frame_mono = time.monotonic()
            per_frame_ms = (time.thread_time() - cpu_start_s) * 1000.0 / published
            self._cpu_ms.extend([per_frame_ms] * published)
        elif now_mono - self._last_publish_mono >= STALE_REFRESH_S:
            self._refresh_stale(now_mono)
        self._housekeeping(now_mono)
        return published

    def robot_now_s(self) -> float | None:
        """Now on the robot's clock (server time), from the last known offset."""
        if self._offset_us is None:
            return None
        return (ntcore._now() + self._offset_us) / 1e6

    def _local_us(self, robot_time_s: float) -> int:
        """A robot-clock time as a local NT timestamp, so the server sees exactly that time."""
        if self._offset_us is None:
            return 0
        return max(1, int(round(robot_time_s * 1e6)) - self._offset_us)

    def _process(self, frame, arrival_us: int) -> None:
        sample = frame.sample
        if frame.clock_reset:
            self.clock_resets += 1
            self.outputs.renew()
            log.warning("robot_clock_reset", t_s=sample.timestamp_s, previous_t_s=self._last_sample_s,
                        reason="the robot clock went back (robot restarted): estimate reset")
        result = self.frame_step.run(sample, frame.observations, frame.inputs)
        telemetry = result.telemetry
        extension_degraded = [*self.unavailable_parts, *result.extension_degraded]
        core = self.core
        now_s = self.robot_now_s()
        health = core.health(now_s if now_s is not None else sample.timestamp_s)
        merged = self._merge_degraded(health, frame.degraded, extension_degraded)
        self._last_sample_s = sample.timestamp_s
        latency_ms = (ntcore._now() - arrival_us) / 1000.0
        self._add_service_values(telemetry, sample.timestamp_s, health, merged, latency_ms)
        self._publish(telemetry, sample.timestamp_s)
        self._latencies_ms.append(latency_ms)
        self.frames_published += 1
        self._window["frames"] += 1

    def _merge_degraded(self, health: PhysicsHealth, assembler: Sequence[DegradedInput],
                        extension: Sequence[DegradedInput]) -> PhysicsHealth:
        """The core's health with the assembler's and the extensions' degraded inputs merged in
        (``merge_degraded``; every other field kept, ``profile_detail`` included); a change of the
        published list is logged with each entry's reason."""
        merged = merge_degraded(health.degraded, assembler, extension)
        merged_health = health if merged == health.degraded else replace(health, degraded=merged)
        texts = merged_health.degraded_inputs
        if texts != self._degraded:
            log.warning("degraded_inputs_changed", degraded=list(texts),
                        reasons={entry.text: entry.reason for entry in merged if entry.reason},
                        previous=list(self._degraded))
            self._degraded = texts
        return merged_health

    def _status(self, health: PhysicsHealth, stale_for_s: float | None) -> tuple[str, str]:
        """(kind, Health/Status line) of this health, or of no sample for ``stale_for_s``."""
        if stale_for_s is not None:
            text = f"stale - no drivetrain sample for {stale_for_s:.1f} s"
            return "stale", text if self.connected else text + " (not connected to the robot)"
        return health.kind, health.describe()

    def _add_service_values(self, out: list, sample_s: float, health: PhysicsHealth, merged: PhysicsHealth,
                            latency_ms: float) -> None:
        """Append SampleTimestamp, Heartbeat and Health/* of this frame to ``out``."""
        self.heartbeat += 1
        status = self._note_status(*self._status(merged, None))
        out += [
            TelemetryValue("SampleTimestamp", "double", sample_s, "s"),
            TelemetryValue("Heartbeat", "int", self.heartbeat),
            TelemetryValue("Health/Healthy", "boolean", merged.is_healthy),
            TelemetryValue("Health/Status", "string", status),
            TelemetryValue("Health/DegradedInputs", "string[]", merged.degraded_inputs),
            TelemetryValue("Health/Profile", "string", health.profile),
            TelemetryValue("Health/LatencyMs", "double", latency_ms, "ms"),
            TelemetryValue("Health/RejectedInputs", "int", self.problem_count),
        ]

    def _publish(self, values: list[TelemetryValue], sample_s: float | None) -> None:
        stamp = self._local_us(sample_s) if sample_s is not None else 0
        skipped = self.outputs.publish(values, stamp)
        self.outputs.flush()
        self._last_publish_mono = time.monotonic()
        if skipped:
            self.skipped_outputs += len(skipped)
            count = self._problem_log.should_log("outputs:" + ",".join(skipped), self._last_publish_mono)
            if count is not None:
                log.warning("output_skipped", topics=skipped, count=count,
                            reason="not a finite value of its type: never published as NaN")
        if self.recorder is not None:
            record_us = int(round(sample_s * 1e6)) if sample_s is not None else self._record_now_us()
            prefix = "NT:" + self.root
            try:
                for value in values:
                    if value.suffix not in skipped:
                        try:
                            self.recorder.append_telemetry(prefix, record_us, value)
                        except ValueError:
                            pass  # a type the recording cannot hold; the NT value went out anyway
            except OSError as error:
                self._recording_failed(error)

    def _refresh_stale(self, now_mono: float) -> None:
        stale_for = None if self._last_frame_mono is None else now_mono - self._last_frame_mono
        now_s = self.robot_now_s()
        health = self.core.health(now_s if now_s is not None else math.inf)
        if stale_for is None:
            status = "not running - no drivetrain sample received yet"
            if not self.connected:
                status += " (not connected to the robot)"
            self._note_status("not running", status)
        else:
            status = self._note_status(*self._status(health, stale_for))
        self.heartbeat += 1
        waiting = (*self.unavailable_parts, *self.assembler.degraded(None))
        degraded = list(self._degraded) or [entry.text for entry in waiting]
        values = [
            TelemetryValue("Heartbeat", "int", self.heartbeat),
            TelemetryValue("Health/Healthy", "boolean", False),
            TelemetryValue("Health/Status", "string", status),
            TelemetryValue("Health/DegradedInputs", "string[]", degraded),
            TelemetryValue("Health/Profile", "string", health.profile),
            TelemetryValue("Health/RejectedInputs", "int", self.problem_count),
        ]
        self._publish(values, None)
        self.stale_refreshes += 1
        self._window["refreshes"] += 1

    def _note_status(self, kind: str, status: str) -> str:
        """Keep ``status`` as the last line; a change of kind is logged and told to systemd."""
        if status != self._last_status:  # most frames repeat the last frame's line
            if kind != self._last_kind:
                log.info("health_changed", status=status, previous=self._last_status)
                sd_notify.notify(f"STATUS={status}")
            self._last_status, self._last_kind = status, kind
        return status

    # --- connection, problems, housekeeping -------------------------------------------------

    def _on_connection(self, event: ntcore.Event) -> None:
        # ntcore thread: hand the fact over; the loop logs it.
        info = event.data
        self._connection_events.append(
            (event.is_(ntcore.EventFlags.kConnected), getattr(info, "remote_ip", ""), getattr(info, "remote_port", 0))
        )
        self.wake()

    def wake(self) -> None:
        """Wake the loop's wait from any thread (a connection event, a stop request); nothing
        before start (there is no wait yet) or after stop (closed inputs ignore it)."""
        if self.inputs is not None:
            self.inputs.wake()

    def _handle_connection_events(self) -> None:
        while self._connection_events:
            connected, ip, port = self._connection_events.popleft()
            self.connected = connected
            if connected:
                log.info("nt_connected", server=ip, port=port)
                sd_notify.notify(f"STATUS=connected to {ip}:{port}")
            else:
                self._offset_us_at_loss = self._offset_us
                log.warning("nt_disconnected", server=ip, port=port,
                            reason="the robot is off, restarting or unplugged; retrying")
                sd_notify.notify("STATUS=disconnected; retrying")

    def _log_problems(self, problems, now_mono: float) -> None:
        self.problem_count += len(problems)
        self._window["problems"] += len(problems)
        for problem in problems:
            count = self._problem_log.should_log(problem.key + ":" + problem.reason.split(":")[0], now_mono)
            if count is not None:
                log.warning("input_dropped", input=problem.name, reason=problem.reason,
                            t_s=problem.timestamp_s if math.isfinite(problem.timestamp_s) else None, count=count)

    def _housekeeping(self, now_mono: float) -> None:
        if self._watchdog_s is not None and now_mono - self._last_watchdog_mono >= self._watchdog_s / 2:
            sd_notify.notify("WATCHDOG=1")
            self._last_watchdog_mono = now_mono
        if now_mono - self._last_heartbeat_file_mono >= HEARTBEAT_FILE_PERIOD_S:
            self._touch_heartbeat_file()
            self._last_heartbeat_file_mono = now_mono
        if self.recorder is not None:
            try:
                self.recorder.flush()
            except OSError as error:
                self._recording_failed(error)
            if now_mono - self._last_recording_check_mono >= RECORDING_CHECK_PERIOD_S:
                self._last_recording_check_mono = now_mono
                self._name_recording_for_match()
                self._prune_recordings()
        if now_mono - self._summary_mono >= self.config.service.summary_interval_s:
            self._log_summary(now_mono)

    def _touch_heartbeat_file(self) -> None:
        try:
            self.heartbeat_file.parent.mkdir(parents=True, exist_ok=True)
            self.heartbeat_file.touch()
            os.utime(self.heartbeat_file)
            if not self._heartbeat_file_ok:
                log.info("heartbeat_file_ok", path=str(self.heartbeat_file))
            self._heartbeat_file_ok = True
        except OSError as error:
            if self._heartbeat_file_ok:
                log.warning("heartbeat_file_unwritable", path=str(self.heartbeat_file),
                            reason=error.strerror or str(error))
            self._heartbeat_file_ok = False

    def latency_percentiles_ms(self) -> tuple[float, float] | None:
        """(median, p99) of the recent sample-arrival-to-publish latencies (ms)."""
        return _percentiles(self._latencies_ms)

    def cpu_percentiles_ms(self) -> tuple[float, float] | None:
        """(median, p99) of the loop thread's CPU time per frame, recent frames (ms)."""
        return _percentiles(self._cpu_ms)

    def _log_summary(self, now_mono: float) -> None:
        latency = self.latency_percentiles_ms()
        cpu = self.cpu_percentiles_ms()
        log.info(
            "summary",
            window_s=round(now_mono - self._summary_mono, 1),
            frames=self._window["frames"],
            stale_refreshes=self._window["refreshes"],
            inputs_dropped=self._window["problems"],
            connected=self.connected,
            status=self._last_status,
            degraded=list(self._degraded),
            latency_ms_median=round(latency[0], 3) if latency else None,
            latency_ms_p99=round(latency[1], 3) if latency else None,
            cpu_ms_per_frame_p99=round(cpu[1], 3) if cpu else None,
            clock_resets=self.clock_resets,
            frame_failures=self.failure_count,
        )
        self._summary_mono = now_mono
        self._window = {"frames": 0, "problems": 0, "refreshes": 0}

    # --- recording ---------------------------------------------------------------------------

    def _open_recording(self) -> None:
        """Start the recording, named and kept as DataLogManager does (adapters/recordings/
        retention.py): the oldest go first to make room; a directory or file that cannot be made
        costs the recording only."""
        from physics_core.adapters.nt.fms_info import FmsMatchWatcher
        from physics_core.adapters.recordings.errors import RecordingError
        from physics_core.adapters.recordings.retention import start_file_name, unused_path
        from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder

        path = self.record_dir / start_file_name(datetime.now(timezone.utc))
        try:
            self.record_dir.mkdir(parents=True, exist_ok=True)
            self._prune_recordings()
            path = unused_path(self.record_dir, path.name)
            self.recorder = WpilogRecorder(path, extra_header=f"physics-core {self.identity}")
        except (OSError, RecordingError) as error:
            log.error("recording_unavailable", path=str(path),
                      reason=getattr(error, "strerror", None) or str(error),
                      detail="the service runs without recording")
            return
        self.recording_path = path
        self._fms = FmsMatchWatcher(self.inst)

    def _prune_recordings(self) -> None:
        """Keep the recording directory within [recording] max_total_mb and min_free_mb."""
        from physics_core.adapters.recordings.retention import prune

        limits = self.config.recording
        for gone in prune(self.record_dir, writing=self.recording_path, max_total_bytes=int(limits.max_total_mb * 1e6),
                          min_free_bytes=int(limits.min_free_mb * 1e6)):
            log.info("recording_deleted", path=str(gone.path), size_mb=round(gone.size_bytes / 1e6, 1),
                     reason=gone.reason)

    def _name_recording_for_match(self) -> None:
        """Rename the recording once FMSInfo has named the same match on two checks in a row."""
        from physics_core.adapters.recordings.retention import match_file_name, unused_path

        if self._recording_named_for_match or self._fms is None or self.recording_path is None:
            return
        match = self._fms.match()
        confirmed = match is not None and match == self._fms_match_seen
        self._fms_match_seen = match
        if not confirmed:
            return
        name = match_file_name(datetime.now(timezone.utc), *match)
        target = unused_path(self.record_dir, name)
        try:
            os.rename(self.recording_path, target)  # the open file keeps writing under its new name
        except OSError as error:
            log.warning("recording_not_renamed", path=str(self.recording_path), to=str(target),
                        reason=error.strerror or str(error))
        else:
            log.info("recording_renamed", path=str(target), previous=str(self.recording_path))
            self.recording_path = target
            self.recorder.path = str(target)
        self._recording_named_for_match = True

    def _recording_failed(self, error: OSError) -> None:
        """A write to the recording failed (disk full, file too large, device gone): stop
        recording, say so once, and carry on publishing."""
        recorder, self.recorder = self.recorder, None
        log.error("recording_stopped", path=str(self.recording_path), reason=error.strerror or str(error),
                  detail="the service carries on without recording")
        if recorder is not None:
            try:
                recorder.close()
            except OSError:
                pass  # the same failure again: the file holds what the disk took

    def _record_now_us(self) -> int:
        now_s = self.robot_now_s()
        return int(round(now_s * 1e6)) if now_s is not None else 0

    def _record_inputs(self, raw: list[RawValue]) -> None:
        recorder = self.recorder
        newest = 0
        for value in raw:
            name = "NT:" + value.topic
            t_us = value.server_time_us
            newest = max(newest, t_us)
            payload: Any = value.payload
            try:
                kind = value.type_string
                if kind.startswith("struct:") and isinstance(payload, (bytes, bytearray)):
                    recorder.append_struct(name, t_us, kind, bytes(payload))
                elif kind in ("double", "float"):
                    recorder.append_double(name, t_us, payload)
                elif kind == "int":
                    recorder.append_int(name, t_us, payload)
                elif kind == "boolean":
                    recorder.append_boolean(name, t_us, payload)
                elif kind == "string":
                    recorder.append_string(name, t_us, payload)
                elif kind in ("double[]", "float[]"):
                    recorder.append_double_array(name, t_us, list(payload))
                elif kind == "string[]":
                    recorder.append_string_array(name, t_us, list(payload))
            except (ValueError, TypeError):
                continue  # a type the recording cannot hold, or one that changed mid-run
        # One marker per drain, so a replay can reproduce this batch exactly.
        recorder.append_int(BATCH_MARKER_ENTRY, newest, len(raw))


# --- the verb ----------------------------------------------------------------------------------


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", required=True, metavar="FILE", help="the robot's TOML config file")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--server", metavar="HOST", help="the NT server (the robot) by address or name")
    where.add_argument("--team", type=int, metavar="N", help="the team number: the roboRIO at 10.TE.AM.2")
    parser.add_argument("--port", type=int, metavar="N", help="the NT4 port (default: config, else 5810)")
    parser.add_argument("--record", metavar="DIR", help="write inputs and outputs to a .wpilog in DIR")


def run(args: argparse.Namespace) -> int:
    from physics_core.config import load_config
    from physics_core.tools import logging_setup

    try:
        config = load_config(args.config)
    except ConfigurationError as error:
        print(str(error), flush=True)
        return 2
    logging_setup.configure(config.service.log_level)
    risk = config_write_risk(args.config)
    if risk is not None:
        log.warning("config_writable", path=str(args.config), reason=risk,
                    advice="install it owned by root, mode 0644, and run the service as its own user")
    if args.team is not None:
        try:
            team_to_address(args.team)
        except ValueError as error:
            print(f"--team: {error}", flush=True)
            return 2
    try:
        service = Service(config, server=args.server, team=args.team, port=args.port, record_dir=args.record)
    except ConfigurationError as error:
        print(str(error), flush=True)
        return 2
    stop = StopOnSignal(wake=service.wake).install()
    try:
        service.start()
        service.run(stop)
    finally:
        stop.log_request(log)
        service.stop()
    return 0
