"""Real pyntcore servers for tests: loopback only, on a free port, and bounded waits.

Every NT test in the suite stands up its robot side with these, so each one meets the same rules:
127.0.0.1 only, NT3 off, no persistent file, never a team address.
"""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import threading
import time
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import ntcore

__all__ = ["OutputRecorder", "SimRun", "free_port", "nt_client", "sim_process", "start_server", "stop_server", "wait_for"]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def start_server(port: int) -> ntcore.NetworkTableInstance:
    """A robot-side NT4 server on loopback only, NT3 off, no persistent file."""
    inst = ntcore.NetworkTableInstance.create()
    inst.startServer("", "127.0.0.1", 0, port)
    return inst


def stop_server(inst: ntcore.NetworkTableInstance) -> None:
    inst.stopServer()
    ntcore.NetworkTableInstance.destroy(inst)


def wait_for(condition, timeout_s: float, poll_s: float = 0.005) -> bool:
    """Poll ``condition`` until it holds or ``timeout_s`` passes; its last answer."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(poll_s)
    return bool(condition())


@contextmanager
def nt_client(identity: str, port: int) -> Iterator[ntcore.NetworkTableInstance]:
    """A robot-code-side NT4 client of the server on 127.0.0.1:``port``, stopped and destroyed after."""
    client = ntcore.NetworkTableInstance.create()
    try:
        client.startClient4(identity)
        client.setServer("127.0.0.1", port)
        yield client
    finally:
        client.stopClient()
        ntcore.NetworkTableInstance.destroy(client)


@dataclass
class SimRun:
    """A ``physics-core sim`` process; ``returncode``, ``stdout`` and ``stderr`` are set once it ended."""

    process: subprocess.Popen
    returncode: int | None = None
    stdout: str = ""
    stderr: str = ""


@contextmanager
def sim_process(port: int, *args: str) -> Iterator[SimRun]:
    """``physics-core sim --port PORT ARGS...`` as a user runs it, ended with SIGTERM (as systemd and
    ``docker stop`` do) when the block ends; its output is kept for the test to read after."""
    process = subprocess.Popen(
        [sys.executable, "-m", "physics_core.tools.cli", "sim", "--port", str(port), *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    run = SimRun(process)
    try:
        yield run
    finally:
        process.send_signal(signal.SIGTERM)
        run.stdout, run.stderr = process.communicate(timeout=10)
        run.returncode = process.returncode


class OutputRecorder:
    """Robot-side: every value published under a prefix, with its server time, via a listener
    (closed in ``close``; a live listener at exit aborts the process)."""

    def __init__(self, inst: ntcore.NetworkTableInstance, prefix: str = "/Catalyst/Physics/") -> None:
        self.inst = inst
        self.prefix = prefix
        self.values: dict[str, list[tuple[int, object]]] = defaultdict(list)
        self.types: dict[str, str] = {}
        self.lock = threading.Lock()
        self._sub = ntcore.MultiSubscriber(
            inst, [prefix], ntcore.PubSubOptions(sendAll=True, keepDuplicates=True, pollStorage=1000)
        )
        self._listener = ntcore.NetworkTableListener.createListener(
            self._sub, ntcore.EventFlags.kValueAll, self._on_value
        )

    def _on_value(self, event: ntcore.Event) -> None:
        data = event.data
        value = data.value
        name = data.topic.getName()
        with self.lock:
            self.values[name].append((value.server_time(), value.value()))
            self.types[name] = data.topic.getTypeString()

    def series(self, suffix: str) -> list[tuple[int, object]]:
        with self.lock:
            return list(self.values.get(self.prefix + suffix, []))

    def last(self, suffix: str):
        series = self.series(suffix)
        return series[-1][1] if series else None

    def close(self) -> None:
        self._listener.close()
        del self._sub
