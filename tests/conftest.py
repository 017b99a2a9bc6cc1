"""The suite's root: being here puts ``tests/`` on ``sys.path`` so every folder can import the
shared loopback helpers (``from loopback import free_port, start_server``)."""
