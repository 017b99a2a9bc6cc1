"""The deployment files: the systemd unit (linted by systemd-analyze where it exists), the
Dockerfile (read here; deploy/check.sh builds and runs it, outside the test suite) and its
heartbeat HEALTHCHECK."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from physics_core.config import load_config
from physics_core.tools import healthcheck

REPO = Path(__file__).resolve().parents[2]
UNIT = REPO / "systemd" / "physics-core.service"
DOCKERFILE = REPO / "Dockerfile"


def unit_settings() -> dict[str, str]:
    settings = {}
    for line in UNIT.read_text().splitlines():
        line = line.strip()
        if line and not line.startswith(("#", "[")) and "=" in line:
            key, value = line.split("=", 1)
            settings[key] = value
    return settings


@pytest.mark.skipif(shutil.which("systemd-analyze") is None, reason="systemd-analyze is not installed here")
def test_systemd_analyze_verify_accepts_the_unit(tmp_path):
    # verify checks that ExecStart exists; lint a copy that points at a program that does.
    copy = tmp_path / "physics-core.service"
    copy.write_text(re.sub(r"(?m)^ExecStart=.*$", "ExecStart=/bin/true", UNIT.read_text()))
    done = subprocess.run(["systemd-analyze", "verify", str(copy)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "Unknown key" not in done.stderr and "Unknown section" not in done.stderr, done.stderr


def test_the_unit_is_notify_watchdog_restart_and_non_root():
    s = unit_settings()
    assert s["Type"] == "notify" and s["NotifyAccess"] == "main"
    assert float(s["WatchdogSec"]) > 0 and s["Restart"] == "always"
    assert s["User"] not in ("", "root", "0")
    for key in ("NoNewPrivileges", "ProtectHome", "PrivateTmp", "PrivateDevices"):
        assert s[key] == "yes", key
    assert s["ProtectSystem"] == "strict"
    assert "/run/physics-core" in s["ReadWritePaths"] and "/var/lib/physics-core" in s["ReadWritePaths"]
    assert s["ExecStart"].split()[1:4] == ["run", "--config", "/etc/physics-core/robot.toml"]
    assert "--record /var/lib/physics-core/recordings" in s["ExecStart"]


def test_the_dockerfile_is_slim_debian_non_root_with_a_heartbeat_healthcheck():
    text = DOCKERFILE.read_text()
    assert re.search(r"(?m)^FROM python:3\.11-slim-bookworm$", text)
    users = re.findall(r"(?m)^USER (\S+)$", text)
    assert users and users[-1] not in ("root", "0")
    assert "HEALTHCHECK" in text and "physics_core.tools.healthcheck" in text
    assert "alpine" not in text.lower().replace("never alpine", "")
    copied = re.search(r"(?m)^COPY (config/\S+) /etc/physics-core/robot.toml$", text).group(1)
    config = load_config(REPO / copied)
    assert config.service.heartbeat_file == "/run/physics-core/heartbeat"


def test_healthcheck_reads_the_heartbeat_age(tmp_path):
    beat = tmp_path / "heartbeat"
    assert healthcheck.check(beat, 5.0)[0] is False
    beat.touch()
    ok, line = healthcheck.check(beat, 5.0)
    assert ok and line.endswith("s old")
    old = time.time() - 30
    os.utime(beat, (old, old))
    ok, line = healthcheck.check(beat, 5.0)
    assert not ok and "the loop is stuck or stopped" in line
    done = subprocess.run([sys.executable, "-m", "physics_core.tools.healthcheck", str(beat)],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 1 and "heartbeat" in done.stdout
