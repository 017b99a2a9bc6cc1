"""Hypothesis streams of malformed values through the real NT adapter: a loopback pyntcore server
plays robot code gone wrong (NaN, infinities, huge numbers, empty and oversized arrays, struct
bytes of the wrong length, a topic re-published under another NT type mid-run) and the service
is stepped by hand, strict, so any exception escapes into the test. After each stream one good
loop must come out as a frame; no non-finite value is ever published, and the service counts
every bad value in Health/RejectedInputs."""

from __future__ import annotations

import math
import struct

import ntcore
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from faults_helpers import Outputs, free_port, start_server, stop_server
from physics_core.adapters.events import Invalid
from physics_core.adapters.wire import decode_wire
from physics_core.config import parse_config
from physics_core.tools.daemon import Service

TOPICS = {
    "pose": "/Catalyst/Swerve/Pose",
    "chassis_speeds": "/Catalyst/Swerve/ChassisSpeeds",
    "module_states": "/Catalyst/Swerve/ModuleStates",
    "acceleration": "/Catalyst/IMU/Acceleration",
    "yaw_rate": "/Catalyst/IMU/YawRate",
    "battery_voltage": "/Catalyst/Power/BatteryVoltage",
    "vision:front": "/Catalyst/Vision/front/Pose",
}
OPTIONS = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True)

nasty = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 1e19, -0.0]),
)
packed = st.builds(lambda xs: struct.pack(f"<{len(xs)}d", *xs), st.lists(nasty, min_size=0, max_size=10))
fault = st.one_of(
    st.tuples(st.sampled_from(sorted(TOPICS)), st.just("double"), nasty),
    st.tuples(st.sampled_from(sorted(TOPICS)), st.just("float"), st.floats(allow_nan=True, width=32)),
    st.tuples(st.sampled_from(sorted(TOPICS)), st.just("int"), st.integers(-(2**63), 2**63 - 1)),
    st.tuples(st.sampled_from(sorted(TOPICS)), st.just("string"), st.text(max_size=12)),
    st.tuples(st.sampled_from(sorted(TOPICS)), st.just("boolean"), st.booleans()),
    st.tuples(st.sampled_from(sorted(TOPICS)), st.just("double[]"), st.lists(nasty, max_size=64)),
    st.tuples(st.sampled_from(["pose", "chassis_speeds", "vision:front"]),
              st.sampled_from(["struct:Pose2d", "struct:ChassisSpeeds"]), st.one_of(packed, st.binary(max_size=60))),
    st.tuples(st.just("acceleration"), st.just("struct:Translation2d"), st.one_of(packed, st.binary(max_size=40))),
    st.tuples(st.just("module_states"), st.just("struct:SwerveModuleState[]"), st.one_of(packed, st.binary(max_size=100))),
)
GOOD_TYPES = {"pose": "struct:Pose2d", "chassis_speeds": "struct:ChassisSpeeds"}


class FuzzRobot:
    """One generic publisher per topic, replaced when a value of another NT type is sent."""

    def __init__(self, inst: ntcore.NetworkTableInstance) -> None:
        self.inst = inst
        self.publishers: dict[str, tuple[str, ntcore.GenericPublisher]] = {}
        self.t_us = ntcore._now()
        self.x_m = 0.0

    def send(self, key: str, nt_type: str, payload, t_us: int) -> None:
        topic = TOPICS[key]
        current = self.publishers.get(topic)
        if current is None or current[0] != nt_type:
            if current is not None:
                del self.publishers[topic]
                current = None  # the last reference: the publisher goes, and the topic with it
            self.publishers[topic] = (nt_type, self.inst.getTopic(topic).genericPublish(nt_type, OPTIONS))
        publisher = self.publishers[topic][1]
        setter = {
            "double": publisher.setDouble, "float": publisher.setFloat, "int": publisher.setInteger,
            "string": publisher.setString, "boolean": publisher.setBoolean,
            "double[]": publisher.setDoubleArray,
        }.get(nt_type, publisher.setRaw)
        setter(payload, t_us)

    def next_t(self) -> int:
        self.t_us = max(ntcore._now(), self.t_us + 1000)
        return self.t_us

    def good_loop(self) -> int:
        t_us = self.next_t()
        self.x_m += 0.02
        self.send("pose", "struct:Pose2d", struct.pack("<3d", self.x_m, 0.5, 0.1), t_us)
        self.send("chassis_speeds", "struct:ChassisSpeeds", struct.pack("<3d", 1.0, 0.0, 0.1), t_us)
        self.inst.flush()
        return t_us


class Witness:
    """A second NT client subscribed like the service: what the network actually delivered (ntcore
    drops a value whose publisher went away before it was sent, as a type change makes it)."""

    def __init__(self, port: int) -> None:
        from physics_core.adapters.nt.inputs import INPUT_OPTIONS

        self.inst = ntcore.NetworkTableInstance.create()
        self.inst.startClient4("witness")
        self.inst.setServer("127.0.0.1", port)
        self.subs = {key: self.inst.getTopic(topic).genericSubscribe(INPUT_OPTIONS) for key, topic in TOPICS.items()}
        import time

        deadline = time.monotonic() + 5.0
        while self.inst.getServerTimeOffset() is None and time.monotonic() < deadline:
            time.sleep(0.01)

    def drain_bad(self) -> int:
        """Bad values delivered since the last call, judged as the service judges them."""
        bad = 0
        for key, sub in self.subs.items():
            type_string = sub.getTopic().getTypeString()
            for value in sub.readQueue():
                if value.type() == ntcore.NetworkTableType.kUnassigned:
                    continue
                event = decode_wire(key, value.server_time() / 1e6, type_string, value.value())
                if event is not None and isinstance(event.value, Invalid):
                    bad += 1
        return bad

    def close(self) -> None:
        self.subs.clear()
        self.inst.stopClient()
        ntcore.NetworkTableInstance.destroy(self.inst)


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fuzz-nt")
    config = parse_config({"vision": [{"name": "front"}], "service": {"heartbeat_file": str(tmp / "hb")}},
                          source="fuzz.toml")
    port = free_port()
    server = start_server(port)
    outputs = Outputs(server)
    robot = FuzzRobot(server)
    service = Service(config, server="127.0.0.1", port=port, strict=True)
    service.start()
    assert service.wait_connected(5.0)
    witness = Witness(port)
    yield service, robot, outputs, witness
    witness.close()
    service.stop()
    outputs.close()
    robot.publishers.clear()
    stop_server(server)


def step_until_frame(service: Service, outputs: Outputs, t_us: int, timeout_s: float = 3.0) -> bool:
    """Step the service (strict: an exception escapes) until the frame at ``t_us`` is back."""
    import time

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        service.step(0.02)
        if t_us / 1e6 in outputs.series("SampleTimestamp"):
            return True
    return False


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(faults=st.lists(fault, min_size=1, max_size=8))
def test_malformed_values_over_nt_never_escape_never_publish_nan_and_are_counted(rig, faults):
    service, robot, outputs, witness = rig
    assert step_until_frame(service, outputs, robot.good_loop()), "the service stopped producing frames"
    witness.drain_bad()
    counted_before = service.problem_count
    for key, nt_type, payload in faults:
        robot.send(key, nt_type, payload, robot.next_t())
        robot.inst.flush()
    for key, nt_type in GOOD_TYPES.items():  # robot code fixed again: the drivetrain types back
        current = robot.publishers.get(TOPICS[key])
        if current is not None and current[0] != nt_type:
            del robot.publishers[TOPICS[key]]
        current = None  # the last reference: a wrongly typed publisher left alive keeps its type
    assert step_until_frame(service, outputs, robot.good_loop()), "no frame after the malformed values"
    assert outputs.non_finite() == []
    assert service.problem_count - counted_before >= witness.drain_bad()
    assert published_count_catches_up(service, outputs)


def published_count_catches_up(service: Service, outputs: Outputs, timeout_s: float = 3.0) -> bool:
    """Health/RejectedInputs as the server holds it equals the service's own count. The value
    crosses loopback asynchronously (and a late bad value may still be counted in the next step),
    so step and look again until they agree, bounded."""
    import time

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        service.step(0.02)
        time.sleep(0.01)
        if outputs.last("Health/RejectedInputs") == service.problem_count:
            return True
    return False


def test_the_published_count_matches_after_the_fuzz(rig):
    service, robot, outputs, _ = rig
    assert step_until_frame(service, outputs, robot.good_loop())
    assert published_count_catches_up(service, outputs)
    assert service.failure_count == 0
