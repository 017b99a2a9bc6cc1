"""``physics-core sim`` as a user runs it: a process serving the demo robot on a loopback port,
read by a plain NT client, through the script's first events, then SIGTERM."""

from __future__ import annotations

import json
import time

import ntcore
from loopback import free_port, nt_client, sim_process, wait_for
from wpimath.geometry import Pose2d


def test_sim_serves_the_robot_through_its_scripted_events_and_exits_0_on_sigterm():
    port = free_port()
    with sim_process(port) as sim, nt_client("sim-test", port) as client:
        pose = client.getStructTopic("/Catalyst/Swerve/Pose", Pose2d).subscribe(
            Pose2d(), ntcore.PubSubOptions(sendAll=True, keepDuplicates=True))
        assert wait_for(lambda: pose.getAtomic().time != 0, 10.0), "the sim never published a pose"
        # The script's first event (a module starts slipping) comes 3 s in; the bug it guards
        # against crashed the process at that moment. Run past it and check it still serves.
        time.sleep(4.0)
        assert sim.process.poll() is None, sim.process.stderr.read()[-2000:]
        before = pose.getAtomic().time
        assert wait_for(lambda: pose.getAtomic().time > before, 2.0), "the sim stopped publishing"
        pose.close()
    assert sim.returncode == 0, sim.stderr[-2000:]
    events = [json.loads(line) for line in sim.stdout.splitlines() if line.startswith("{")]
    names = [e.get("event") for e in events]
    assert "sim_started" in names and "sim_stopped" in names
    assert any(e.get("event") == "sim_event" and "slipping" in e.get("what", "") for e in events), names
