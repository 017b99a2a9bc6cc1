"""``physics-core sim`` as a user runs it: a process serving the demo robot on a loopback port,
read by a plain NT client, through the script's first events, then SIGTERM."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import ntcore
from wpimath.geometry import Pose2d

from loopback import free_port, wait_for


def test_sim_serves_the_robot_through_its_scripted_events_and_exits_0_on_sigterm():
    port = free_port()
    sim = subprocess.Popen(
        [sys.executable, "-m", "physics_core.tools.cli", "sim", "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    client = ntcore.NetworkTableInstance.create()
    try:
        client.startClient4("sim-test")
        client.setServer("127.0.0.1", port)
        pose = client.getStructTopic("/Catalyst/Swerve/Pose", Pose2d).subscribe(
            Pose2d(), ntcore.PubSubOptions(sendAll=True, keepDuplicates=True))
        assert wait_for(lambda: pose.getAtomic().time != 0, 10.0), "the sim never published a pose"
        # The script's first event (a module starts slipping) comes 3 s in; the bug it guards
        # against crashed the process at that moment. Run past it and check it still serves.
        time.sleep(4.0)
        assert sim.poll() is None, sim.stderr.read()[-2000:]
        before = pose.getAtomic().time
        assert wait_for(lambda: pose.getAtomic().time > before, 2.0), "the sim stopped publishing"
        pose.close()
    finally:
        client.stopClient()
        ntcore.NetworkTableInstance.destroy(client)
        sim.send_signal(signal.SIGTERM)
        out, err = sim.communicate(timeout=10)
    assert sim.returncode == 0, err[-2000:]
    events = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    names = [e.get("event") for e in events]
    assert "sim_started" in names and "sim_stopped" in names
    assert any(e.get("event") == "sim_event" and "slipping" in e.get("what", "") for e in events), names
