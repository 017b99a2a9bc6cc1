"""structlog, configured once: JSON lines on stdout for journald, readable lines on a terminal.

Call :func:`configure` at the start of a long-running verb (run, sim, demo). Modules log through
``structlog.get_logger()`` and bind a ``component``. Event names are snake_case facts
(``nt_connected``, ``input_dropped``, ``robot_clock_reset``).
"""

from __future__ import annotations

import logging
import sys

import structlog

__all__ = ["configure"]

_LEVELS = {"debug": logging.DEBUG, "info": logging.INFO, "warning": logging.WARNING, "error": logging.ERROR}
_configured = False


def configure(level: str = "info", *, json: bool | None = None, stream=None) -> None:
    """Set up the one logging pipeline; ``json`` defaults to "stdout is not a terminal"."""
    global _configured
    out = stream if stream is not None else sys.stdout
    if json is None:
        json = not (hasattr(out, "isatty") and out.isatty())
    renderer = structlog.processors.JSONRenderer() if json else structlog.dev.ConsoleRenderer(colors=False)
    structlog.configure(
        processors=[
            structlog.contextvars.merge_contextvars,
            structlog.processors.add_log_level,
            structlog.processors.TimeStamper(fmt="iso", utc=True),
            structlog.processors.format_exc_info,
            renderer,
        ],
        wrapper_class=structlog.make_filtering_bound_logger(_LEVELS.get(level, logging.INFO)),
        logger_factory=structlog.PrintLoggerFactory(file=out),
        cache_logger_on_first_use=False,
    )
    _configured = True
