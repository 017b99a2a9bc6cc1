"""SIGTERM and SIGINT as a stop request for a loop in the main thread (``run``, ``sim``).

A Python signal handler runs in the main thread between two bytecodes of whatever that thread
was doing. One that logs, or sets a ``threading.Event``, can then wait forever on a lock the
same thread already holds: a SIGTERM that arrived while the daemon was writing a log line
waited on structlog's print lock, and the daemon never stopped. So the handler here only notes
the signal and calls ``wake`` (a C-level event, no Python lock); the loop asks ``is_set()`` and
logs ``stop_requested`` itself once it has left (``log_request``).
"""

from __future__ import annotations

import signal
from typing import Any, Callable

__all__ = ["StopOnSignal"]


class StopOnSignal:
    """A stop request made by SIGTERM or SIGINT; ``is_set()`` as a ``threading.Event``'s."""

    def __init__(self, wake: Callable[[], None] | None = None) -> None:
        #: the signal that asked for the stop, None until one came
        self.signum: int | None = None
        self._wake = wake

    def install(self) -> StopOnSignal:
        """Handle SIGTERM (systemd, ``docker stop``) and SIGINT (Ctrl-C) from now on."""
        signal.signal(signal.SIGTERM, self._note)
        signal.signal(signal.SIGINT, self._note)
        return self

    def _note(self, signum: int, _frame: Any) -> None:
        self.signum = signum  # (an attribute store: nothing here may take a lock)
        if self._wake is not None:
            self._wake()

    def is_set(self) -> bool:
        return self.signum is not None

    def log_request(self, log: Any) -> None:
        """``stop_requested`` with the signal's name, when a signal asked for the stop."""
        if self.signum is not None:
            log.info("stop_requested", signal=signal.Signals(self.signum).name)
