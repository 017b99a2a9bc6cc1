"""Least privilege and what the service does with what it receives: every topic it publishes is
under its output root (read from the server's own record of the client's publishers), nothing it
receives is executed or evaluated, it warns when it could rewrite its own config, and the systemd
unit carries its hardening."""

from __future__ import annotations

import ast
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import ntcore
import pytest

from faults_helpers import HandRobot, ServiceProcess, free_port, start_server, stop_server, wait_for
from physics_core.config import parse_config
from physics_core.tools.daemon import Service, config_write_risk

REPO = Path(__file__).resolve().parents[2]
PACKAGE = REPO / "service" / "physics_core"
ROOT = "/Team1234/Physics"


def _msgpack(data: bytes):
    """The little of MessagePack NT4's $clientpub$ meta topic uses: arrays, maps, strings, ints."""
    def read(i):
        b = data[i]
        if b <= 0x7F:
            return b, i + 1
        if 0x80 <= b <= 0x8F or b in (0xDE, 0xDF):
            n, i = (b & 0x0F, i + 1) if b <= 0x8F else (int.from_bytes(data[i + 1:i + 3 if b == 0xDE else i + 5], "big"),
                                                          i + (3 if b == 0xDE else 5))
            out = {}
            for _ in range(n):
                k, i = read(i)
                out[k], i = read(i)
            return out, i
        if 0x90 <= b <= 0x9F or b in (0xDC, 0xDD):
            n, i = (b & 0x0F, i + 1) if b <= 0x9F else (int.from_bytes(data[i + 1:i + 3 if b == 0xDC else i + 5], "big"),
                                                          i + (3 if b == 0xDC else 5))
            out = []
            for _ in range(n):
                v, i = read(i)
                out.append(v)
            return out, i
        if 0xA0 <= b <= 0xBF or b in (0xD9, 0xDA, 0xDB):
            width = {0xD9: 1, 0xDA: 2, 0xDB: 4}.get(b, 0)
            n = b & 0x1F if not width else int.from_bytes(data[i + 1:i + 1 + width], "big")
            start = i + 1 + width
            return data[start:start + n].decode(), start + n
        if b in (0xCC, 0xCD, 0xCE, 0xCF):
            width = {0xCC: 1, 0xCD: 2, 0xCE: 4, 0xCF: 8}[b]
            return int.from_bytes(data[i + 1:i + 1 + width], "big"), i + 1 + width
        raise ValueError(f"msgpack byte 0x{b:02x} not expected in $clientpub$")

    return read(0)[0]


@pytest.fixture(scope="module")
def published(tmp_path_factory):
    """The topics the service's client announced, from the server's $clientpub$ meta topic."""
    tmp = tmp_path_factory.mktemp("security")
    config = parse_config({
        "vision": [{"name": "front"}], "launch": {"flight_time_s": 0.8},
        "network": {"output_root": ROOT, "identity": "physics-core-sec"},
        "service": {"heartbeat_file": str(tmp / "hb")},
    }, source="security.toml")
    port = free_port()
    server = start_server(port)
    robot = HandRobot(server)
    service = Service(config, server="127.0.0.1", port=port, strict=True)
    with service.run_in_thread():
        assert service.wait_connected(5.0)
        for i in range(60):
            robot.loop(ntcore._now(), camera=i % 5 == 0)
            time.sleep(0.02)
        assert wait_for(lambda: service.frames_published >= 40, 3.0)
        clients = [c.remote_id for c in server.getConnections() if c.remote_id.startswith("physics-core-sec")]
        assert len(clients) == 1
        meta = server.getTopic(f"$clientpub${clients[0]}").genericSubscribe()
        assert wait_for(lambda: meta.get().type() == ntcore.NetworkTableType.kRaw, 2.0)
        announced = sorted(entry["topic"] for entry in _msgpack(meta.get().value()))
        own = sorted(service.outputs.topics)
    robot.close()
    stop_server(server)
    return announced, own


def test_every_topic_the_service_publishes_is_under_its_output_root(published):
    announced, own = published
    assert len(announced) >= 30  # the whole frame, not an empty list that proves nothing
    outside = [t for t in announced if not t.startswith(ROOT + "/") and not t.startswith("/.schema/struct:")]
    assert outside == []
    assert not any(t.startswith("/Catalyst/") for t in announced)  # the configured root, not the default
    assert set(own) <= set(announced)


def _source_files():
    return sorted(PACKAGE.rglob("*.py"))


def test_nothing_received_is_executed_or_evaluated():
    """No eval/exec/compile, pickle, marshal, yaml, shell or subprocess anywhere in the package;
    the only dynamic import is of the constant list of parts (extensions.PARTS); the only ctypes
    use is the platform check's dlopen of its constant list of sonames."""
    banned_calls = {"eval", "exec", "compile", "__import__", "input"}
    banned_modules = {"pickle", "marshal", "shelve", "yaml", "subprocess", "dill", "cloudpickle", "ctypes"}
    offences = []
    dynamic_imports = []
    for path in _source_files():
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call):
                func = node.func
                name = func.id if isinstance(func, ast.Name) else func.attr if isinstance(func, ast.Attribute) else None
                if isinstance(func, ast.Name) and name in banned_calls:
                    offences.append(f"{path.name}:{node.lineno} {name}()")
                if isinstance(func, ast.Attribute) and name in ("system", "popen", "spawnv", "execv", "execvp") \
                        and isinstance(func.value, ast.Name) and func.value.id == "os":
                    offences.append(f"{path.name}:{node.lineno} os.{name}()")
                if name == "import_module":
                    dynamic_imports.append((path, node))
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                for module in names:
                    if module.split(".")[0] in banned_modules and not (
                            module == "ctypes" and path.name == "platform_check.py"):
                        offences.append(f"{path.name}:{node.lineno} import {module}")
    assert offences == []
    for path, node in dynamic_imports:  # every dynamic import names a module from a constant tuple
        assert path.name in ("wiring.py", "cli.py"), f"{path}:{node.lineno}"
    wiring = (PACKAGE / "tools" / "wiring.py").read_text()
    assert re.search(r"importlib\.import_module\(part\.module\)", wiring)
    assert re.search(r"def load_parts\(config: PhysicsConfig, logger=None, parts=PARTS\)", wiring)
    checker = (PACKAGE / "tools" / "platform_check.py").read_text()
    assert re.findall(r"ctypes\.\w+\([^)]*\)", checker) == ["ctypes.CDLL(library.soname)"]
    assert re.search(r"for library in SYSTEM_LIBRARIES:", checker)


def test_config_write_risk_names_an_own_or_world_writable_config(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text("")
    if os.geteuid() == 0:
        assert config_write_risk(config) == "the service runs as root"
    else:
        assert config_write_risk(config) == "the config file belongs to the service's own user"


def _run_briefly(config: Path, preexec_fn=None) -> list[dict]:
    service = ServiceProcess(config, free_port(), preexec_fn=preexec_fn)
    assert wait_for(lambda: any('"service_started"' in line for line in service.lines), 20.0), service.stderr[-10:]
    assert service.stop(signal.SIGTERM) == 0, service.stderr[-10:]
    return service.events()


def _world_readable_dir() -> Path:
    place = Path(tempfile.mkdtemp(prefix="physics-core-sec-"))
    place.chmod(0o755)
    (place / "state").mkdir()
    (place / "state").chmod(0o777)
    return place


def _config_in(place: Path) -> Path:
    config = place / "physics-core.toml"
    config.write_text(f'[service]\nheartbeat_file = "{place / "state" / "heartbeat"}"\n')
    config.chmod(0o644)
    return config


def test_the_daemon_warns_once_at_start_when_it_could_rewrite_its_config():
    place = _world_readable_dir()
    try:
        events = _run_briefly(_config_in(place))
        warned = [e for e in events if e["event"] == "config_writable"]
        assert len(warned) == 1 and warned[0]["reason"] and "0644" in warned[0]["advice"]
    finally:
        shutil.rmtree(place, ignore_errors=True)


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to look at the config as another user")
def test_the_install_in_docs_security_is_what_passes_for_a_service_user():
    """Root-owned 0644 config in a root-owned 0755 directory, read by uid 65534: no risk; the
    same file owned by that user, or world-writable, is named."""
    place = _world_readable_dir()
    config = _config_in(place)

    def as_service_user():
        os.setegid(65534)
        os.seteuid(65534)
        try:
            return config_write_risk(config)
        finally:
            os.seteuid(0)
            os.setegid(0)

    try:
        assert as_service_user() is None
        config.chmod(0o666)
        assert as_service_user() == "the config file is writable by every user"
        config.chmod(0o644)
        os.chown(config, 65534, 65534)
        assert as_service_user() == "the config file belongs to the service's own user"
        os.chown(config, 0, 0)
        place.chmod(0o777)
        assert as_service_user() == "its directory is writable by every user"
    finally:
        shutil.rmtree(place, ignore_errors=True)


UNIT = REPO / "systemd" / "physics-core.service"
HARDENING = {
    "NoNewPrivileges": "yes", "ProtectSystem": "strict", "PrivateTmp": "yes", "ProtectHome": "yes",
    "Type": "notify",
}


def _unit_settings() -> dict[str, str]:
    settings = {}
    for line in UNIT.read_text().splitlines():
        line = line.strip()
        if line and not line.startswith(("#", ";", "[")) and "=" in line:
            key, value = line.split("=", 1)
            settings[key.strip()] = value.strip()
    return settings


@pytest.mark.skipif(not UNIT.exists(), reason="systemd/physics-core.service is not in the tree (issue 3's part)")
def test_the_systemd_unit_runs_as_a_non_root_user_with_its_hardening():
    settings = _unit_settings()
    assert settings.get("User") not in (None, "", "root", "0")
    for key, expected in HARDENING.items():
        assert settings.get(key) == expected, key
    assert "WatchdogSec" in settings


@pytest.mark.skipif(not UNIT.exists() or shutil.which("systemd-analyze") is None,
                    reason="needs systemd/physics-core.service and systemd-analyze")
def test_systemd_analyze_security_scores_the_unit(tmp_path):
    """``systemd-analyze security --offline`` reads the unit file alone; its exposure score is
    recorded in docs/reliability.md. Fails only if the tool rates the unit UNSAFE."""
    copy = tmp_path / "physics-core.service"
    copy.write_text(re.sub(r"(?m)^ExecStart=.*$", "ExecStart=/bin/true", UNIT.read_text()))
    done = subprocess.run(["systemd-analyze", "security", "--offline=yes", str(copy)],
                          capture_output=True, text=True, timeout=30)
    if done.returncode != 0 and "Unknown option" in done.stderr:
        pytest.skip("this systemd-analyze has no --offline")
    overall = re.search(r"Overall exposure level for .*: ([0-9.]+) (\w+)", done.stdout)
    assert overall, done.stdout[-500:] + done.stderr[-500:]
    assert overall.group(2) != "UNSAFE", overall.group(0)
