"""Through NetworkTables: a mechanism driven through a voltage ramp on its topics gets a
recommendation published under Identify/<Name>/.

A real pyntcore server on 127.0.0.1 (a free port) plays the robot: each 20 ms loop it publishes a
simulated flywheel's voltage (a ramp from -8 V to +8 V and back every 2 s) and velocity, plus the drivetrain pose and speeds with the same timestamp, then flushes. The
service runs in-process against it; the test reads the outputs back on the server.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

ntcore = pytest.importorskip("ntcore")
daemon = pytest.importorskip("physics_core.tools.daemon")

from wpimath.geometry import Pose2d, Rotation2d  # noqa: E402
from wpimath.kinematics import ChassisSpeeds  # noqa: E402

from physics_core.config import parse_config  # noqa: E402
from loopback import free_port, start_server, wait_for  # noqa: E402

KS, KV, KA = 0.25, 1.0, 0.2

LOOP_S = 0.02
LOOPS = 160
def triangle_ramp(t: np.ndarray) -> np.ndarray:
    """A voltage ramp from -8 V to +8 V and back every 2 s: speed and acceleration both vary."""
    phase = (t % 2.0) / 2.0
    return np.where(phase < 0.5, -8.0 + 32.0 * phase, 24.0 - 32.0 * phase)


def flywheel_step(v: float, volts: float, dt_s: float) -> float:
    """Exact step of V = kS sgn(v) + kV v + kA a over dt at constant volts (static friction holds)."""
    if v == 0.0 and abs(volts) <= KS:
        return 0.0
    direction = np.sign(v) if v != 0.0 else np.sign(volts)
    target = (volts - KS * direction) / KV
    return float(target + (v - target) * np.exp(-KV * dt_s / KA))


def test_a_mechanism_driven_through_a_ramp_gets_a_recommendation_published(tmp_path):
    port = free_port()
    config = parse_config(
        {
            "robot": {"mass_kg": 50.0},
            "network": {"server": "127.0.0.1", "port": port},
            "inputs": {"module_states": "", "yaw_rate": "", "acceleration": "", "battery_voltage": "", "total_current": ""},
            "identifier": [{"name": "Flywheel"}],
            "constraints": {"enabled": False},
            "capability": {"enabled": False},
        },
        "nt-identify.toml",
    )
    server = start_server(port)
    pub_opts = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True)
    read_opts = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True, pollStorage=500)
    pose_pub = server.getStructTopic("/Catalyst/Swerve/Pose", Pose2d).publish(pub_opts)
    speeds_pub = server.getStructTopic("/Catalyst/Swerve/ChassisSpeeds", ChassisSpeeds).publish(pub_opts)
    volts_pub = server.getDoubleTopic("/Catalyst/Flywheel/Voltage").publish(pub_opts)
    velocity_pub = server.getDoubleTopic("/Catalyst/Flywheel/Velocity").publish(pub_opts)
    pinned_sub = server.getBooleanTopic("/Catalyst/Physics/Identify/Flywheel/PinnedDown").subscribe(False, read_opts)
    kv_sub = server.getDoubleTopic("/Catalyst/Physics/Identify/Flywheel/kV").subscribe(0.0, read_opts)
    describe_sub = server.getStringTopic("/Catalyst/Physics/Identify/Flywheel/Describe").subscribe("", read_opts)
    samples_sub = server.getIntegerTopic("/Catalyst/Physics/Identify/Flywheel/Samples").subscribe(0, read_opts)
    stamp_sub = server.getDoubleTopic("/Catalyst/Physics/SampleTimestamp").subscribe(-1.0, read_opts)
    handles = [pose_pub, speeds_pub, volts_pub, velocity_pub, pinned_sub, kv_sub, describe_sub, samples_sub, stamp_sub]
    service = daemon.Service(config, server="127.0.0.1", port=port, heartbeat_file=tmp_path / "heartbeat", strict=True)
    try:
        with service.run_in_thread():
            assert service.wait_connected(10.0), "the service never connected to the loopback server"
            assert wait_for(lambda: len(server.getConnections()) > 0, 5.0)
            time.sleep(0.2)
            last_us = 0
            t0_us = ntcore._now()
            velocity = volts = 0.0
            for _ in range(LOOPS):
                t_us = ntcore._now()
                # The robot side: the flywheel integrated over the real time since the last loop,
                # so its velocity belongs to the timestamp it is published with.
                if last_us:
                    velocity = flywheel_step(velocity, volts, (t_us - last_us) / 1e6)
                volts = float(triangle_ramp(np.array([(t_us - t0_us) / 1e6]))[0])
                volts_pub.set(volts, t_us)
                velocity_pub.set(velocity, t_us)
                speeds_pub.set(ChassisSpeeds(0.0, 0.0, 0.0), t_us)
                pose_pub.set(Pose2d(0.0, 0.0, Rotation2d()), t_us)
                server.flush()
                last_us = t_us
                time.sleep(LOOP_S)
            assert wait_for(lambda: abs(stamp_sub.get() - last_us / 1e6) < 1e-3, 5.0), "the last loop was never published"
            pinned = [e.value for e in pinned_sub.readQueue()]
            kv = kv_sub.get()
            describe = describe_sub.get()
            samples = samples_sub.get()
            pinned_type = server.getTopic("/Catalyst/Physics/Identify/Flywheel/PinnedDown").getTypeString()
    finally:
        for handle in handles:
            handle.close()
        ntcore.NetworkTableInstance.destroy(server)

    assert pinned_type == "boolean"
    assert pinned and not pinned[0], "a recommendation must not be there from the first frame"
    assert pinned[-1], f"no recommendation after {samples} samples: {describe}"
    assert describe.startswith("Flywheel measured gains after")
    assert kv == pytest.approx(KV, rel=0.1)
