"""Real pyntcore servers for tests: loopback only, on a free port, and bounded waits.

Every NT test in the suite stands up its robot side with these, so each one meets the same rules:
127.0.0.1 only, NT3 off, no persistent file, never a team address.
"""

from __future__ import annotations

import socket
import time

import ntcore

__all__ = ["free_port", "start_server", "stop_server", "wait_for"]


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
