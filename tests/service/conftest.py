"""Fixtures for the service tests: a real pyntcore server on 127.0.0.1 with a free port."""

import pytest
from service_nt_helpers import free_port, start_server, stop_server


@pytest.fixture
def nt_server():
    port = free_port()
    inst = start_server(port)
    yield inst, port
    stop_server(inst)
