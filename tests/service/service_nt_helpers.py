"""Helpers for the service tests (kept in tests/loopback.py, shared with tests/adapters/)."""

from loopback import OutputRecorder, free_port, start_server, stop_server, wait_for  # noqa: F401 (re-exported)
