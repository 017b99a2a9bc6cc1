"""Through NetworkTables: a capability request published by robot code is answered in the frame of
the loop that asked, and the constraints are published every frame.

A real pyntcore server on 127.0.0.1 (a free port) plays the robot; the service runs in-process.
"""

from __future__ import annotations

import time

import pytest

ntcore = pytest.importorskip("ntcore")
daemon = pytest.importorskip("physics_core.tools.daemon")

from wpimath.geometry import Pose2d, Rotation2d  # noqa: E402
from wpimath.kinematics import ChassisSpeeds  # noqa: E402

from physics_core.config import parse_config  # noqa: E402
from loopback import free_port, start_server, wait_for  # noqa: E402

LOOP_S = 0.02
LOOPS = 20
ASK_AT = 10
REQUEST = [3.0, 0.0, 0.0, 1.0, 40.0]
def nearest(entries, t_us):
    best = min(entries, key=lambda e: abs(e[0] - t_us))
    assert abs(best[0] - t_us) <= 1000, f"no output stamped near {t_us} us"
    return best[1]


def test_a_capability_request_gets_its_answer_in_the_next_frame(tmp_path):
    port = free_port()
    config = parse_config(
        {
            "robot": {"mass_kg": 60.0, "footprint_m": [0.8, 0.8], "com_height_m": 0.25, "friction_coefficient": 1.0},
            "network": {"server": "127.0.0.1", "port": port},
            "inputs": {"module_states": "", "yaw_rate": "", "acceleration": ""},
            "capability": {"max_speed_mps": 4.0},
        },
        "nt-capability.toml",
    )
    server = start_server(port)
    pub_opts = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True)
    read_opts = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True, pollStorage=200)
    pose_pub = server.getStructTopic("/Catalyst/Swerve/Pose", Pose2d).publish(pub_opts)
    speeds_pub = server.getStructTopic("/Catalyst/Swerve/ChassisSpeeds", ChassisSpeeds).publish(pub_opts)
    volts_pub = server.getDoubleTopic("/Catalyst/Power/BatteryVoltage").publish(pub_opts)
    amps_pub = server.getDoubleTopic("/Catalyst/Power/TotalCurrent").publish(pub_opts)
    request_pub = server.getDoubleArrayTopic("/Catalyst/Physics/Capability/Request").publish(pub_opts)
    feasible_sub = server.getBooleanTopic("/Catalyst/Physics/Capability/Feasible").subscribe(False, read_opts)
    seconds_sub = server.getDoubleTopic("/Catalyst/Physics/Capability/Seconds").subscribe(0.0, read_opts)
    describe_sub = server.getStringTopic("/Catalyst/Physics/Capability/Describe").subscribe("", read_opts)
    answered_sub = server.getDoubleArrayTopic("/Catalyst/Physics/Capability/Answered").subscribe([], read_opts)
    scale_sub = server.getDoubleTopic("/Catalyst/Physics/Constraints/SpeedScale").subscribe(-1.0, read_opts)
    explain_sub = server.getStringTopic("/Catalyst/Physics/Constraints/Explain").subscribe("", read_opts)
    stamp_sub = server.getDoubleTopic("/Catalyst/Physics/SampleTimestamp").subscribe(-1.0, read_opts)
    degraded_sub = server.getStringArrayTopic("/Catalyst/Physics/Health/DegradedInputs").subscribe([], read_opts)
    handles = [degraded_sub, pose_pub, speeds_pub, volts_pub, amps_pub, request_pub, feasible_sub, seconds_sub,
               describe_sub, answered_sub, scale_sub, explain_sub, stamp_sub]
    service = daemon.Service(config, server="127.0.0.1", port=port, heartbeat_file=tmp_path / "heartbeat", strict=True)
    loop_us: list[int] = []
    try:
        with service.run_in_thread():
            assert service.wait_connected(10.0), "the service never connected to the loopback server"
            assert wait_for(lambda: len(server.getConnections()) > 0, 5.0)
            time.sleep(0.2)
            for i in range(LOOPS):
                t_us = ntcore._now()
                if i == ASK_AT:
                    request_pub.set(REQUEST, t_us)
                volts_pub.set(12.0, t_us)
                amps_pub.set(30.0, t_us)
                speeds_pub.set(ChassisSpeeds(0.0, 0.0, 0.0), t_us)
                pose_pub.set(Pose2d(0.0, 0.0, Rotation2d()), t_us)
                server.flush()
                loop_us.append(t_us)
                time.sleep(LOOP_S)
            assert wait_for(lambda: abs(stamp_sub.get() - loop_us[-1] / 1e6) < 1e-3, 5.0)
            feasible = [(e.time, e.value) for e in feasible_sub.readQueue()]
            seconds = [(e.time, e.value) for e in seconds_sub.readQueue()]
            describe = [(e.time, e.value) for e in describe_sub.readQueue()]
            answered = [(e.time, list(e.value)) for e in answered_sub.readQueue()]
            scales = [e.value for e in scale_sub.readQueue()]
            explain = explain_sub.get()
            degraded = [list(e.value) for e in degraded_sub.readQueue()]
            seconds_unit = server.getTopic("/Catalyst/Physics/Capability/Seconds").getProperty("unit")
    finally:
        for handle in handles:
            handle.close()
        ntcore.NetworkTableInstance.destroy(server)

    asked_us = loop_us[ASK_AT]
    assert feasible and min(t for t, _ in feasible) >= asked_us - 1000, "an answer before the question"
    assert nearest(feasible, asked_us) is True
    assert nearest(answered, asked_us) == REQUEST
    assert nearest(seconds, asked_us) == pytest.approx(1.26, abs=0.01)
    assert seconds_unit == "s"
    text = nearest(describe, asked_us)
    assert text.startswith("Feasible: yes\nPredicted completion: 1.26 s\nPredicted minimum voltage: 11.2 V")
    assert len(scales) >= LOOPS - 2 and all(0.0 < s <= 1.0 for s in scales)
    assert "confidence" in explain
    # A question robot code has not asked yet is not a missing input.
    assert degraded and not any("capability" in name for entry in degraded for name in entry)
