"""Helpers for the service tests: real pyntcore servers on 127.0.0.1 with free ports, and a
robot side that reads the outputs back."""

from __future__ import annotations

import socket
import threading
import time
from collections import defaultdict

import ntcore


def free_port() -> int:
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


def wait_for(condition, timeout_s: float, poll_s: float = 0.01) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(poll_s)
    return bool(condition())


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
