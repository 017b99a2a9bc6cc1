"""Soak: the full service path for a while with an event's faults on a schedule, and the figures.

This process is the robot (an emulated roboRIO: its own FPGA clock from robotpy's simulated HAL,
an NT4 server on a loopback port, a simulated Catalyst drive every 20 ms, a reader of every
output). The service is the real thing in its own process: ``physics-core run --server
127.0.0.1 --port N``, so its memory and CPU are its own. Faults, on a schedule:

* every ``--restart-every-s``: the robot goes away and comes back on the same port, alternately a
  robot-code restart (the clock carries on) and a reboot (the clock starts again);
* every 7 s a loop whose pose is NaN, every 9 s one whose pose struct is 10 bytes, every 13 s one
  stamped 30 ms before the last (all three: that loop gives no frame, and is counted);
* every 11 s a NaN accelerometer reading (the frame still comes out without it), every 17 s a
  loop published twice (a duplicate, not a sample), the camera dark 3 s in every 20 s.

Printed: samples in (loops published while the service was subscribed), the bad ones among them,
frames out, frames lost (samples in - bad - frames out), resets and reconnects the service logged,
non-finite values seen, peak and final resident memory and its growth after the first minute, CPU
per sample. Targets over 30 minutes: zero crashes, zero NaN, zero frames lost, RSS growth < 5 MB.

    python bench/soak.py --minutes 30            # the full soak (in the background: nohup ... &)
    python bench/soak.py --minutes 1 --json      # a quick look, machine-readable
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tests"))
sys.path.insert(0, str(REPO / "tests" / "faults"))

from faults_helpers import free_port  # noqa: E402
from faults_roborio import FAULT_CONFIG_DOC, EmulatedRobot, RobotClock, fault_config  # noqa: E402

PERIOD_S = 0.02
#: which loops (by loop index since the start, at 50 Hz) carry which fault
BAD_EVERY = {"nan_pose": 7 * 50, "short_pose": 9 * 50, "backwards": 13 * 50}
NAN_ACCEL_EVERY = 11 * 50
DUPLICATE_EVERY = 17 * 50
CAMERA_CYCLE = (20 * 50, 3 * 50)  # every 20 s, dark for 3 s


def _config_toml(tmp: Path) -> Path:
    """The same config as the robot's, as a file for ``physics-core run``."""
    path = tmp / "soak.toml"
    camera = FAULT_CONFIG_DOC["vision"][0]
    path.write_text(
        "[[vision]]\n"
        f'name = "{camera["name"]}"\n\n'
        "[launch]\n"
        f'flight_time_s = {FAULT_CONFIG_DOC["launch"]["flight_time_s"]}\n\n'
        "[service]\n"
        f'heartbeat_file = "{tmp / "heartbeat"}"\n'
        "summary_interval_s = 60.0\n"
    )
    return path


class ServiceProcess:
    """``physics-core run`` in its own process; its JSON log lines are counted by event."""

    def __init__(self, config_path: Path, port: int) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "physics_core.tools.cli", "run", "--config", str(config_path),
             "--server", "127.0.0.1", "--port", str(port)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )
        self.events: dict[str, int] = {}
        self.non_json: list[str] = []
        self.stderr_tail: list[str] = []
        self._threads = [
            threading.Thread(target=self._read_stdout, daemon=True),
            threading.Thread(target=self._read_stderr, daemon=True),
        ]
        for thread in self._threads:
            thread.start()
        self._clk = os.sysconf("SC_CLK_TCK")

    def _read_stdout(self) -> None:
        for line in self.proc.stdout:
            try:
                event = json.loads(line).get("event", "?")
            except ValueError:
                if len(self.non_json) < 50:
                    self.non_json.append(line.rstrip())
                continue
            self.events[event] = self.events.get(event, 0) + 1

    def _read_stderr(self) -> None:
        for line in self.proc.stderr:
            self.stderr_tail = (self.stderr_tail + [line.rstrip()])[-40:]

    def rss_kb(self) -> int:
        with open(f"/proc/{self.proc.pid}/status") as status:
            for line in status:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def cpu_s(self) -> float:
        with open(f"/proc/{self.proc.pid}/stat") as stat:
            fields = stat.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / self._clk

    def stop(self, timeout_s: float = 10.0) -> int | None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return None


def soak(minutes: float, restart_every_s: float, seed: int) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="physics-core-soak-"))
    config = fault_config()
    port = free_port()
    clock = RobotClock()
    robot = EmulatedRobot(config, port, clock=clock, seed=seed)
    service = ServiceProcess(_config_toml(tmp), port)
    counts = {"samples_in": 0, "bad_in": 0, "unsubscribed": 0, "frames_out": 0, "duplicates": 0,
              "restarts": 0, "reboots": 0, "crashed": False}
    pending: dict[int, int] = {}  # counted sample time (us) -> loop index, until its frame arrives
    since_restart: dict[int, int] = {}  # loop index -> loops since the last restart, while pending
    lost_late: list[int] = []  # loops since the last restart, of each sample that never gave a frame
    restart_loop = 0
    rss = {"first_minute_kb": None, "peak_kb": 0, "final_kb": 0}
    end = time.monotonic() + minutes * 60.0
    start = time.monotonic()
    robot.boot()
    heartbeat_floor = -1  # a heartbeat above this one was sent to this boot's server
    next_loop = start
    next_restart = start + restart_every_s
    loop = 0
    last_rss_check = 0.0
    last_t_us = None
    while time.monotonic() < end:
        now = time.monotonic()
        if service.proc.poll() is not None:
            counts["crashed"] = True
            break
        if now >= next_restart:
            heartbeat_floor = robot.watch.last_heartbeat or heartbeat_floor
            robot.shutdown()
            time.sleep(0.2)
            reboot = counts["restarts"] % 2 == 1
            if reboot:
                clock.reboot(5_000_000)
                counts["reboots"] += 1
                last_t_us = None
            counts["restarts"] += 1
            restart_loop = loop
            robot.boot()
            next_restart = time.monotonic() + restart_every_s
            next_loop = time.monotonic()
            continue
        if now < next_loop:
            time.sleep(min(0.002, next_loop - now))
            continue
        next_loop += PERIOD_S
        loop += 1
        with robot.watch.lock:
            beat = robot.watch.last_heartbeat
        subscribed = beat is not None and beat > heartbeat_floor
        robot.camera_on = (loop % CAMERA_CYCLE[0]) >= CAMERA_CYCLE[1]
        bad = next((kind for kind, every in BAD_EVERY.items() if loop % every == 0), None)
        if bad is None and loop % NAN_ACCEL_EVERY == 0:
            bad = "nan_accel"
        if bad == "backwards" and last_t_us is not None:
            t_us = robot.loop(t_us=last_t_us - 30_000)
        elif bad == "backwards":
            t_us = robot.loop()
            bad = None
        else:
            t_us = robot.loop(bad=bad)
            last_t_us = t_us
        if subscribed:
            counts["samples_in"] += 1
            if bad in BAD_EVERY:
                counts["bad_in"] += 1
            else:
                pending[t_us] = loop
                since_restart[loop] = loop - restart_loop
        else:
            counts["unsubscribed"] += 1
        if loop % DUPLICATE_EVERY == 0 and bad is None:
            robot.repeat_last()
            counts["duplicates"] += 1
        with robot.watch.lock:
            arrived = list(robot.watch.sample_times)
            robot.watch.sample_times.clear()
        for value in arrived:
            at_loop = pending.pop(round(value * 1e6), None)
            if at_loop is not None:
                counts["frames_out"] += 1
                since_restart.pop(at_loop, None)
        for t_pending, at_loop in list(pending.items()):
            if loop - at_loop > 100:  # 2 s and no frame: lost
                lost_late.append(since_restart.pop(at_loop, -1))
                del pending[t_pending]
        if now - last_rss_check >= 5.0:
            last_rss_check = now
            kb = service.rss_kb()
            rss["peak_kb"] = max(rss["peak_kb"], kb)
            if rss["first_minute_kb"] is None and now - start >= 60.0:
                rss["first_minute_kb"] = kb
    time.sleep(0.5)  # the last frames in flight
    with robot.watch.lock:
        arrived = list(robot.watch.sample_times)
        nonfinite = list(robot.watch.nonfinite)
        statuses = sorted(robot.watch.statuses_seen)
        outside = sorted(t for t in robot.watch.topics if not t.startswith("/Catalyst/Physics/"))
    for value in arrived:
        if pending.pop(round(value * 1e6), None) is not None:
            counts["frames_out"] += 1
    rss["final_kb"] = service.rss_kb() if service.proc.poll() is None else 0
    rss["peak_kb"] = max(rss["peak_kb"], rss["final_kb"])
    cpu_s = service.cpu_s() if service.proc.poll() is None else float("nan")
    exit_code = service.stop()
    robot.shutdown()
    clock.close()
    elapsed_s = time.monotonic() - start
    first = rss["first_minute_kb"]
    return {
        "minutes": round(elapsed_s / 60.0, 2),
        **counts,
        "frames_lost": counts["samples_in"] - counts["bad_in"] - counts["frames_out"],
        "lost_loops_after_restart": sorted(lost_late + [since_restart.get(v, -1) for v in pending.values()])[:40],
        "clock_resets_logged": service.events.get("robot_clock_reset", 0),
        "reconnects_logged": service.events.get("nt_connected", 0),
        "inputs_dropped_logged": service.events.get("input_dropped", 0),
        "frame_failures_logged": service.events.get("frame_failed", 0),
        "nonfinite_values": len(nonfinite),
        "statuses_seen": statuses,
        "topics_outside_root": outside,
        "rss_first_minute_mb": round(first / 1024, 2) if first else None,
        "rss_peak_mb": round(rss["peak_kb"] / 1024, 2),
        "rss_final_mb": round(rss["final_kb"] / 1024, 2),
        "rss_growth_after_first_minute_mb": round((rss["final_kb"] - first) / 1024, 2) if first else None,
        "cpu_s": round(cpu_s, 2),
        "cpu_ms_per_sample": round(1000.0 * cpu_s / max(1, counts["samples_in"]), 3),
        "service_exit_code": exit_code,
        "non_json_stdout": service.non_json[:5],
        "stderr_tail": service.stderr_tail[-10:],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=30.0, help="how long to run (default 30)")
    parser.add_argument("--restart-every-s", type=float, default=60.0,
                        help="the robot goes away and comes back this often (default 60 s)")
    parser.add_argument("--seed", type=int, default=7, help="the simulated drive's seed")
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    args = parser.parse_args(argv)
    figures = soak(args.minutes, args.restart_every_s, args.seed)
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        for key, value in figures.items():
            print(f"{key:34s} {value}")
    ok = (not figures["crashed"] and figures["nonfinite_values"] == 0 and figures["frames_lost"] == 0
          and figures["service_exit_code"] == 0)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
