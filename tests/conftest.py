"""The suite's root: being here puts ``tests/`` on ``sys.path`` so every folder can import the
shared loopback helpers (``from loopback import free_port, start_server``)."""

import pytest
from loopback import free_port, start_server, stop_server


@pytest.fixture
def nt_server():
    """A real pyntcore server on 127.0.0.1 with a free port: (instance, port)."""
    port = free_port()
    inst = start_server(port)
    yield inst, port
    stop_server(inst)
