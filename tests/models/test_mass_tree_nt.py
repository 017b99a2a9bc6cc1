"""Through NetworkTables: moving the elevator topic moves Mass/CenterOfMass and
Stability/TipMarginMeters in the next frame.

A real pyntcore server on 127.0.0.1 (a free port) plays the robot: each 20 ms loop it publishes
the elevator position, the IMU acceleration, the chassis speeds and the pose with one timestamp,
then flushes. The service runs in-process against it, and the test reads the outputs back on the
server, matched to each loop by the timestamp every output frame carries.
"""

from __future__ import annotations

import math
import time

import ntcore
import pytest
from wpimath.geometry import Pose2d, Rotation2d, Translation2d, Translation3d
from wpimath.kinematics import ChassisSpeeds

from physics_core.config import parse_config
from physics_core.core.types import GRAVITY_MPS2 as G
from physics_core.tools import daemon
from loopback import free_port, start_server, wait_for  # noqa: E402

ACCEL_MPS2 = 2.0
LOOP_S = 0.02
LOOPS_LOW, LOOPS_HIGH = 15, 10
RAISED_M = 1.2


def service_config(port: int):
    return parse_config(
        {
            "robot": {"mass_kg": 60.0, "footprint_m": [0.8, 0.8], "com_height_m": 0.2},
            "network": {"server": "127.0.0.1", "port": port},
            "inputs": {"module_states": "", "yaw_rate": "", "battery_voltage": "", "total_current": ""},
            "chassis": {"com_m": [0.0, 0.0, 0.2]},
            "mechanism": [
                {"name": "Elevator", "kind": "linear", "mass_kg": 10.0, "mount_m": [0.0, 0.0, 0.15]}
            ],
        },
        "nt-test.toml",
    )


def nearest(entries, t_us):
    """The (time_us, value) entry stamped closest to ``t_us``, within a millisecond."""
    best = min(entries, key=lambda e: abs(e[0] - t_us))
    assert abs(best[0] - t_us) <= 1000, f"no output stamped near {t_us} us"
    return best[1]


def test_moving_the_elevator_topic_moves_the_com_and_the_tip_margin_in_the_next_frame(tmp_path):
    port = free_port()
    server = start_server(port)
    publish_opts = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True)
    read_opts = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True, pollStorage=200)
    pose_pub = server.getStructTopic("/Catalyst/Swerve/Pose", Pose2d).publish(publish_opts)
    speeds_pub = server.getStructTopic("/Catalyst/Swerve/ChassisSpeeds", ChassisSpeeds).publish(publish_opts)
    accel_pub = server.getStructTopic("/Catalyst/IMU/Acceleration", Translation2d).publish(publish_opts)
    elevator_pub = server.getDoubleTopic("/Catalyst/Elevator/Position").publish(publish_opts)
    com_sub = server.getStructTopic("/Catalyst/Physics/Mass/CenterOfMass", Translation3d).subscribe(
        Translation3d(), read_opts
    )
    margin_sub = server.getDoubleTopic("/Catalyst/Physics/Stability/TipMarginMeters").subscribe(
        math.nan, read_opts
    )
    stamp_sub = server.getDoubleTopic("/Catalyst/Physics/SampleTimestamp").subscribe(-1.0, read_opts)
    handles = [pose_pub, speeds_pub, accel_pub, elevator_pub, com_sub, margin_sub, stamp_sub]
    service = daemon.Service(
        service_config(port), server="127.0.0.1", port=port,
        heartbeat_file=tmp_path / "heartbeat", strict=True,
    )
    loop_times_us: list[int] = []
    com: list[tuple[int, tuple[float, float, float]]] = []
    margin: list[tuple[int, float]] = []
    try:
        with service.run_in_thread():
            assert service.wait_connected(10.0), "the service never connected to the loopback server"
            # Let the client's subscriptions reach the server before the first loop.
            assert wait_for(lambda: len(server.getConnections()) > 0, 5.0)
            time.sleep(0.2)
            t0 = ntcore._now()
            for i in range(LOOPS_LOW + LOOPS_HIGH):
                t_us = ntcore._now()
                elapsed_s = (t_us - t0) / 1e6
                speed = ACCEL_MPS2 * elapsed_s
                height = 0.0 if i < LOOPS_LOW else RAISED_M
                elevator_pub.set(height, t_us)
                accel_pub.set(Translation2d(ACCEL_MPS2, 0.0), t_us)
                speeds_pub.set(ChassisSpeeds(speed, 0.0, 0.0), t_us)
                pose_pub.set(Pose2d(0.5 * ACCEL_MPS2 * elapsed_s**2, 0.0, Rotation2d()), t_us)
                server.flush()
                loop_times_us.append(t_us)
                time.sleep(LOOP_S)
            last_s = loop_times_us[-1] / 1e6
            assert wait_for(lambda: abs(stamp_sub.get() - last_s) < 1e-3, 5.0), "the last loop was never published"
            com = [(e.time, (e.value.X(), e.value.Y(), e.value.Z())) for e in com_sub.readQueue()]
            margin = [(e.time, e.value) for e in margin_sub.readQueue()]
            margin_unit = server.getTopic("/Catalyst/Physics/Stability/TipMarginMeters").getProperty("unit")
            com_type = server.getTopic("/Catalyst/Physics/Mass/CenterOfMass").getTypeString()
    finally:
        for handle in handles:
            handle.close()
        ntcore.NetworkTableInstance.destroy(server)

    assert com_type == "struct:Translation3d"
    assert margin_unit == "m"
    before_us, after_us = loop_times_us[LOOPS_LOW - 1], loop_times_us[LOOPS_LOW]
    com_before, com_after = nearest(com, before_us), nearest(com, after_us)
    # The guide's worked example: 10 kg raised 1.2 m on a 60 kg robot lifts the CoM 0.20 m,
    # in the very frame of the loop that moved it.
    assert com_before[2] == pytest.approx((50 * 0.2 + 10 * 0.15) / 60, abs=1e-9)
    assert com_after[2] - com_before[2] == pytest.approx(0.20, abs=1e-9)
    margin_before, margin_after = nearest(margin, before_us), nearest(margin, after_us)
    assert margin_after < margin_before - 0.02
    # Both margins come from the same forward acceleration, only the CoM height changed:
    # margin = 0.4 - cz * a / g, so backing a out of each gives the same number.
    a_before = (0.4 - margin_before) * G / com_before[2]
    a_after = (0.4 - margin_after) * G / com_after[2]
    assert a_before == pytest.approx(a_after, rel=0.05)
    assert 0.5 * ACCEL_MPS2 < a_after < 1.5 * ACCEL_MPS2
