"""Helpers for the service tests: real pyntcore servers on 127.0.0.1 with free ports, and a
robot side that reads the outputs back."""

from __future__ import annotations

import threading
from collections import defaultdict

import ntcore

from loopback import free_port, start_server, stop_server, wait_for  # noqa: F401 (re-exported for the service tests)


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
