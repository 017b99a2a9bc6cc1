"""docs/service.md's log-event table against the daemon's code, and the deployment docs' commands
against the CLI: a renamed event, verb or option fails here instead of misleading a person at an
event."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from physics_core.tools import cli

REPO = Path(__file__).resolve().parents[2]
DAEMON = REPO / "service" / "physics_core" / "tools" / "daemon.py"
#: the daemon's own code, the piece that logs stop_requested for it (after the loop stops) and
#: the wiring that builds its extensions
DAEMON_LOGGING = (DAEMON, *(REPO / "service" / "physics_core" / "tools" / name for name in ("stop_signals.py", "wiring.py")))
DOCS = {name: REPO / "docs" / name for name in ("service.md", "install-coprocessor.md", "docker.md")}
LOG_METHODS = {"debug", "info", "warning", "error"}


def daemon_events() -> set[str]:
    """The event names of every structlog call in the daemon's code (its first string argument)."""
    events = set()
    for node in (node for path in DAEMON_LOGGING for node in ast.walk(ast.parse(path.read_text()))):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr in LOG_METHODS and node.args
                and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
            events.add(node.args[0].value)
    return events


def documented_events() -> set[str]:
    text = DOCS["service.md"].read_text()
    start = text.index("| event | level | when | keys |")
    events = set()
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        events.update(re.findall(r"`([a-z_]+)`", line.split("|")[1]))
    return events


def test_every_daemon_log_event_is_in_docs_service_and_no_other():
    assert daemon_events(), "found no log calls in tools/daemon.py"
    assert sorted(daemon_events() - documented_events()) == [], "logged but not in docs/service.md"
    assert sorted(documented_events() - daemon_events()) == [], "in docs/service.md but never logged"


def doc_commands() -> list[tuple[str, str, list[str]]]:
    """(doc, text, argv) for every `physics-core VERB ...` command in the deployment docs (code
    blocks and inline code alike), and for every `docker run ... physics-core-image VERB ...` (the
    image's entry point is physics-core)."""
    found = []
    for name, path in DOCS.items():
        text = re.sub(r"\\\n\s*", " ", path.read_text())  # join shell line continuations
        for line in text.splitlines():
            for piece in line.split("`"):
                piece = piece.split("#")[0].strip()
                if "--help" in piece or "..." in piece or "[" in piece:
                    continue  # help, elisions and usage synopses are not commands to run
                for match in re.finditer(r"(?:^|[\s/])physics-core(?:-image)?\s+([a-z-]+)", piece):
                    arguments = piece[match.end(1):].split()
                    if match.group(1) in cli.VERBS and arguments:  # a bare `physics-core run` is prose
                        found.append((name, piece, [match.group(1), *arguments]))
                        break
    return found


def test_every_physics_core_command_in_the_deployment_docs_parses():
    commands = doc_commands()
    assert len(commands) >= 5, f"only {len(commands)} physics-core commands found in the deployment docs"
    for name, line, argv in commands:
        try:
            cli.build_parser(argv[0]).parse_args(argv)
        except SystemExit as error:
            raise AssertionError(f"{name}: {line!r} does not parse as physics-core {' '.join(argv)}") from error
