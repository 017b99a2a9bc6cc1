"""The service against a real pyntcore server on 127.0.0.1: one scripted drive (a slip, a hit, a
camera blackout) read back from the robot side, then the outputs checked against the core."""

from __future__ import annotations

import math
import time

import pytest
from wpiutil.log import DataLogReader

from physics_core.adapters.recordings.wpilog_writer import BATCH_MARKER_ENTRY
from physics_core.adapters.wire import decode_wire
from physics_core.adapters.nt.inputs import input_specs
from physics_core.adapters.client import PhysicsClient
from physics_core.config import parse_config
from physics_core.core.types import PoseObservation
from physics_core.tools.daemon import Service, build_assembler, build_core
from physics_core.tools.sim_robot_publisher import (
    DemoScenario,
    DemoScript,
    RobotPublisher,
    play,
    robot_clock_us,
)

from service_nt_helpers import OutputRecorder, free_port, start_server, stop_server, wait_for

SCRIPT = DemoScript(
    slip_start_s=1.0, slip_end_s=1.6, hit_s=2.2, dark_start_s=2.6, dark_end_s=3.6, stop_s=10.0, length_s=4.0
)

CORE_TOPICS = {  # CONTRACT 4.1
    "Pose": "struct:Pose2d", "PoseArray": "double[]", "Velocity/X": "double", "Velocity/Y": "double",
    "Speed": "double", "Acceleration": "double", "Quality/Confidence": "double", "Quality/Level": "string",
    "Quality/TranslationStdDev": "double", "Quality/Reason": "string", "Slip/Factor": "double",
    "Slip/Peak": "double", "Slip/WorstModule": "int", "Slip/ModuleScores": "double[]",
    "TractionUsage": "double", "TippingUsage": "double", "Disturbance/MpsSq": "double",
    "Disturbance/Fraction": "double", "Disturbance/Degrees": "double", "SensorDisagreement": "double",
    "Status": "string", "Collision/Timestamp": "double", "Collision/MpsSq": "double",
    "Collision/Newtons": "double",
}
SERVICE_TOPICS = {  # CONTRACT 4.2
    "SampleTimestamp": "double", "Heartbeat": "int", "Health/Healthy": "boolean", "Health/Status": "string",
    "Health/DegradedInputs": "string[]", "Health/Profile": "string", "Health/LatencyMs": "double",
    "Launch/Pose": "struct:Pose2d", "Launch/Velocity": "struct:Translation2d",
    "Launch/DelaySeconds": "double", "Launch/Confidence": "double", "Launch/MissRadiusMeters": "double",
}


def config_for(tmp_path, **extra):
    doc = {
        "vision": [{"name": "front"}],
        "launch": {"flight_time_s": 0.8},
        "service": {"heartbeat_file": str(tmp_path / "heartbeat")},
        "mechanism": [{"name": "Elevator", "kind": "linear", "mass_kg": 8.0, "mount_m": [0.1, 0.0, 0.2]}],
    }
    doc.update(extra)
    return parse_config(doc, source="test.toml")


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """One scripted drive through the service; everything the robot side saw, kept for the tests."""
    tmp_path = tmp_path_factory.mktemp("drive")
    config = config_for(tmp_path)
    port = free_port()
    server = start_server(port)
    recorder = OutputRecorder(server)
    robot = RobotPublisher(server, config)
    client = PhysicsClient(server)
    steps = []
    service = Service(config, server="127.0.0.1", port=port, record_dir=tmp_path / "rec", strict=True)
    result = {"config": config, "steps": steps, "service": service, "tmp": tmp_path, "recorder": recorder}
    try:
        with service.run_in_thread():
            assert service.wait_connected(5.0), "the service never connected to the test server"
            time.sleep(0.3)  # let the subscriptions reach the server: robot code runs before the service
            base_us = robot_clock_us()
            play(DemoScenario(config, script=SCRIPT), robot, base_us=base_us,
                 on_step=lambda step, t_us: steps.append((step, t_us)))
            assert wait_for(lambda: recorder.last("SampleTimestamp") == steps[-1][1] / 1e6, 2.0)
            result["client_state"] = client.state()
            result["client_analysis"] = client.analysis()
            result["client_health"] = client.health()
            result["client_launch"] = client.launch_state()
            result["client_lost_while_running"] = client.is_lost()
            # nothing arrives now: Health/* and Heartbeat keep coming at 10 Hz, saying stale
            beats = len(recorder.series("Heartbeat"))
            time.sleep(0.75)
            result["stale_beats"] = len(recorder.series("Heartbeat")) - beats
            result["stale_status"] = recorder.last("Health/Status")
            result["stale_healthy"] = recorder.last("Health/Healthy")
            result["properties"] = {name: server.getTopic(name).getProperties() for name in recorder.types}
            result["all_topics"] = {info.name: info.type_str for info in server.getTopicInfo()}
        time.sleep(0.7)
        result["client_lost_after_stop"] = client.lost_reason()
        result["recording"] = service.recording_path
        yield result
    finally:
        client.close()
        robot.close()
        recorder.close()  # a live listener at exit would abort pytest
        stop_server(server)


EXTENSION_TOPICS = {  # CONTRACT 4.2, from the mass tree, planning and identification extensions
    "Mass/CenterOfMass": "struct:Translation3d", "Stability/TipMarginMeters": "double",
    "Stability/WheelLoadsNewtons": "double[]", "Mass/Links/Elevator/FieldPose": "struct:Pose3d",
    "Constraints/SpeedScale": "double", "Constraints/AccelCapMpsSq": "double", "Constraints/Explain": "string",
}


def test_every_topic_appears_with_its_type_and_units(drive):
    types = drive["recorder"].types
    assert [e.name for e in drive["service"].extensions]  # the real extensions ran
    for suffix, nt_type in {**CORE_TOPICS, **SERVICE_TOPICS, **EXTENSION_TOPICS}.items():
        assert types.get("/Catalyst/Physics/" + suffix) == nt_type, suffix
    props = drive["properties"]
    assert props["/Catalyst/Physics/Speed"]["unit"] == "mps"
    assert props["/Catalyst/Physics/Health/LatencyMs"]["unit"] == "ms"
    assert props["/Catalyst/Physics/SampleTimestamp"]["unit"] == "s"
    assert props["/Catalyst/Physics/Launch/MissRadiusMeters"]["unit"] == "m"


def test_the_service_publishes_nothing_outside_its_root(drive):
    config = drive["config"]
    assert all(name.startswith("/Catalyst/Physics/") for name in drive["service"].outputs.topics)
    inputs = {spec.topic for spec in input_specs(config, drive["service"]._ext_topics)}
    foreign = [
        name for name in drive["all_topics"]
        if name not in inputs and not name.startswith("/.schema/") and not name.startswith("/Catalyst/Physics/")
    ]
    assert foreign == []


def test_each_frame_is_stamped_with_its_sample_time_and_one_per_robot_loop(drive):
    stamps = drive["recorder"].series("SampleTimestamp")
    loops = [t_us for _, t_us in drive["steps"]]
    assert [value for _, value in stamps] == [t / 1e6 for t in loops]
    assert all(server_us == round(value * 1e6) for server_us, value in stamps)
    beats = [v for _, v in drive["recorder"].series("Heartbeat")]
    assert beats == sorted(beats) and len(set(beats)) == len(beats)


def test_the_slip_the_hit_and_the_blackout_come_out_as_the_core_says(drive):
    config = drive["config"]
    reference = build_core(config)
    expected = {}
    for step, t_us in drive["steps"]:
        t_s = t_us / 1e6
        sample = step.sample
        reference.update(type(sample)(t_s, sample.pose, sample.robot_speeds, sample.module_states,
                                      sample.robot_acceleration_mps2, sample.yaw_rate_rad_per_s))
        if step.vision is not None:
            capture = t_us - int(SCRIPT.vision_latency_s * 1e6)
            reference.observe(PoseObservation(capture / 1e6, step.vision, 0.05, "vision front"))
        expected[t_s] = {v.suffix: v.value for v in reference.telemetry()}
    rec = drive["recorder"]
    stamps = [v for _, v in rec.series("SampleTimestamp")]
    # Live, a loop that arrives split across drains (a loaded machine) or bunched with the next
    # one can differ slightly from the offline order; the replay test shows the exact account.
    confidence = [v for _, v in rec.series("Quality/Confidence")]
    assert len(confidence) == len(stamps)
    close = sum(abs(v - expected[t]["Quality/Confidence"]) <= 0.05 for t, v in zip(stamps, confidence))
    assert close >= 0.95 * len(stamps), (close, len(stamps))
    t_first = stamps[0] - 0.02
    in_slip = [t for t in stamps if SCRIPT.slip_start_s + 0.2 <= t - t_first <= SCRIPT.slip_end_s]
    published_status = dict(zip(stamps, (v for _, v in rec.series("Status"))))
    assert in_slip and all(published_status[t].startswith("module 1 slipping") for t in in_slip)
    assert all(expected[t]["Status"].startswith("module 1 slipping") for t in in_slip)
    assert rec.last("Collision/Timestamp") == pytest.approx(expected[stamps[-1]]["Collision/Timestamp"], abs=0.021)
    status = dict(zip(stamps, (v for _, v in rec.series("Status"))))
    t0 = stamps[0] - 0.02
    slipping = [t - t0 for t, s in status.items() if s.startswith("module 1 slipping")]
    assert slipping and SCRIPT.slip_start_s <= min(slipping) <= SCRIPT.slip_start_s + 0.2
    hit_t = rec.last("Collision/Timestamp") - t0
    assert SCRIPT.hit_s <= hit_t <= SCRIPT.hit_s + 0.2
    confidence = dict(zip(stamps, (v for _, v in rec.series("Quality/Confidence"))))
    before_dark = confidence[min(confidence, key=lambda t: abs(t - t0 - SCRIPT.dark_start_s))]
    end_dark = confidence[min(confidence, key=lambda t: abs(t - t0 - SCRIPT.dark_end_s + 0.02))]
    assert end_dark < before_dark - 0.08  # a second without a fix costs ~0.13
    assert confidence[stamps[-1]] > end_dark + 0.05  # and comes back with the camera


def test_the_recording_replays_to_exactly_what_was_published(drive):
    """Inputs in recorded order, assembled at each batch marker, give the published frames."""
    config = drive["config"]
    specs = {spec.topic: spec for spec in input_specs(config)}
    assembler = build_assembler(config)
    core = build_core(config)
    types: dict[int, tuple[str, str]] = {}
    replayed = []
    for record in DataLogReader(str(drive["recording"])):
        if record.isStart():
            data = record.getStartData()
            types[data.entry] = (data.name, data.type)
            continue
        if record.isControl():
            continue
        name, type_string = types[record.getEntry()]
        if name == BATCH_MARKER_ENTRY:
            for frame in assembler.assemble().frames:
                core.update(frame.sample)
                for obs in frame.observations:
                    core.observe(obs)
                replayed.append((frame.sample.timestamp_s, core.state().quality.confidence))
            continue
        topic = name.removeprefix("NT:")
        if topic not in specs:
            continue
        spec = specs[topic]
        payload = {"double": record.getDouble, "double[]": record.getDoubleArray}.get(type_string, record.getRaw)()
        event = decode_wire(spec.key, record.getTimestamp() / 1e6, type_string, payload, camera_kind=spec.camera_kind)
        if event is not None:
            assembler.push(event)
    published = list(zip((v for _, v in drive["recorder"].series("SampleTimestamp")),
                         (v for _, v in drive["recorder"].series("Quality/Confidence"))))
    assert replayed == published


def test_stale_when_nothing_arrives_refreshed_at_10_hz(drive):
    assert 5 <= drive["stale_beats"] <= 9
    assert drive["stale_status"].startswith("stale - no drivetrain sample for ")
    assert drive["stale_healthy"] is False


def test_the_client_reads_state_analysis_health_and_launch_then_reports_lost(drive):
    assert drive["client_lost_while_running"] is False
    state = drive["client_state"]
    assert state is not None and 1.5 < state.speed_mps < 2.5
    assert drive["client_analysis"].last_collision is not None
    health = drive["client_health"]
    assert health.running and health.profile == "BALANCED"
    launch = drive["client_launch"]
    assert launch.release_delay_s == pytest.approx(0.12)
    assert drive["client_lost_after_stop"].startswith("lost - ")


def test_no_nan_ever_reaches_the_wire(drive):
    for name, series in drive["recorder"].values.items():
        for _, value in series:
            values = value if isinstance(value, (list, tuple)) else [value]
            assert not any(isinstance(v, float) and not math.isfinite(v) for v in values), name
