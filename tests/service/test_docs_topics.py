"""The README's topic tables and the AdvantageScope layout, against what the service really does.

One short drive through the real service on a loopback pyntcore server, with every source the
README's output table names switched on (a camera, a mechanism, an identifier, both power inputs,
constraints, a capability request, a flight time) and every event that makes a conditional topic
appear (a slip, a hit, a vision pose the outlier gate refuses). Then the set of topics it
published, with their NT types and ``unit`` properties, must equal the README's table, and every
topic the layout names must be one of them.
"""

from __future__ import annotations

import json
import math
import re
import time
from pathlib import Path

import pytest

from physics_core.adapters.wire import WIRE_TYPES
from physics_core.config import DEFAULT_INPUT_TOPICS, parse_config
from physics_core.core.types import Pose2
from physics_core.tools.daemon import Service
from physics_core.tools.sim_robot_publisher import DemoScenario, DemoScript, RobotPublisher, play, robot_clock_us

from service_nt_helpers import OutputRecorder, free_port, start_server, stop_server, wait_for

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
LAYOUT = REPO / "config" / "advantagescope-layout.json"
ROOT = "/Catalyst/Physics"
MECHANISM = "Elevator"
OUTLIER_AT_S = 0.9
REQUEST_AT_S = 1.5
PERIOD_S = 0.02  # the simulated robot loop
SCRIPT = DemoScript(
    slip_start_s=0.4, slip_end_s=0.8, hit_s=1.2, dark_start_s=1.8, dark_end_s=2.0, stop_s=10.0, length_s=2.4
)


def _section(text: str, heading: str) -> list[str]:
    """The table rows under a markdown heading, up to the next heading."""
    start = text.index(heading)
    rows = []
    for line in text[start + len(heading):].splitlines():
        if line.startswith("#"):
            break
        if line.startswith("|") and not line.startswith("|---"):
            rows.append(line)
    return rows[1:]  # without the header row


def _cells(row: str) -> list[str]:
    return [cell.strip() for cell in re.split(r"(?<!\\)\|", row.strip().strip("|"))]


def readme_outputs() -> dict[str, tuple[str, str | None]]:
    """README output table: topic suffix -> (NT type, unit property), <Name> expanded."""
    table: dict[str, tuple[str, str | None]] = {}
    for row in _section(README.read_text(), "### Outputs (under `/Catalyst/Physics/`)"):
        topics, nt_type, unit = _cells(row)[:3]
        nt_type = nt_type.strip("`")
        unit_value = unit.strip("`") or None
        for name in re.findall(r"`([^`]+)`", topics):
            if "<Name>" in name:
                expanded = [name.replace("<Name>", MECHANISM)]
            else:
                expanded = [name]
            for suffix in expanded:
                assert suffix not in table, f"README.md: {suffix} is listed twice"
                table[suffix] = (nt_type, unit_value)
    return table


def readme_inputs() -> dict[str, str]:
    """README input table: default topic -> its NT type cell."""
    rows = {}
    for row in _section(README.read_text(), "### Inputs (robot code publishes these)"):
        cells = _cells(row)
        for topic in re.findall(r"`(/[^`]+)`", cells[1]):
            rows[topic] = cells[2]
    return rows


def drive_config(tmp_path):
    return parse_config(
        {
            "vision": [{"name": "front"}],
            "launch": {"flight_time_s": 0.8},
            "service": {"heartbeat_file": str(tmp_path / "heartbeat")},
            "mechanism": [{"name": MECHANISM, "kind": "linear", "mass_kg": 8.0, "mount_m": [0.1, 0.0, 0.2]}],
            "identifier": [{"name": MECHANISM, "kind": "elevator"}],
        },
        source="docs-drive.toml",
    )


@pytest.fixture(scope="module")
def published(tmp_path_factory):
    """Drive the service once; the topics under the root as the server saw them, with properties."""
    tmp_path = tmp_path_factory.mktemp("docs")
    config = drive_config(tmp_path)
    port = free_port()
    server = start_server(port)
    recorder = OutputRecorder(server, ROOT + "/")  # robot code reading every output back
    robot = RobotPublisher(server, config)
    volts = server.getDoubleTopic(f"/Catalyst/{MECHANISM}/Voltage").publish()
    velocity = server.getDoubleTopic(f"/Catalyst/{MECHANISM}/Velocity").publish()
    request = server.getDoubleArrayTopic(f"{ROOT}/Capability/Request").publish()
    sent = {"outlier": False, "request": False}

    def extras(step, t_us: int) -> None:
        # Stamped for the next robot loop and sent ahead of its drivetrain values, as robot code
        # that publishes these early in robotPeriodic() does.
        t = step.timestamp_s + PERIOD_S
        next_us = t_us + int(PERIOD_S * 1e6)
        volts.set(4.0 + 3.0 * math.sin(3.0 * t), next_us)  # a mechanism that moves, for the identifier
        velocity.set(0.5 + 0.4 * math.sin(3.0 * t - 0.3), next_us)
        if not sent["outlier"] and t >= OUTLIER_AT_S:
            pose = step.sample.pose  # 4 m off: past the 1 m outlier gate
            robot.publish_vision("front", Pose2(pose.x_m + 4.0, pose.y_m, pose.heading_rad), next_us - 10_000)
            sent["outlier"] = True
        if not sent["request"] and t >= REQUEST_AT_S:
            request.set([3.0, 2.0, 0.0, 0.8], next_us)
            sent["request"] = True
        server.flush()

    service = Service(config, server="127.0.0.1", port=port, strict=True)
    try:
        with service.run_in_thread():
            assert service.wait_connected(5.0), "the service never connected to the test server"
            time.sleep(0.3)  # let the subscriptions reach the server first
            play(DemoScenario(config, script=SCRIPT), robot, base_us=robot_clock_us(), on_step=extras)
            assert wait_for(lambda: recorder.last("Capability/Answered") is not None, 2.0)
            time.sleep(0.3)
            with recorder.lock:
                types = dict(recorder.types)
            topics = {
                name: (nt_type, server.getTopic(name).getProperties())
                for name, nt_type in types.items()
                if name != f"{ROOT}/Capability/Request"  # robot code's, not the service's
            }
        return topics
    finally:
        for publisher in (volts, velocity, request):
            publisher.close()
        robot.close()
        recorder.close()  # a live listener at exit would abort pytest
        stop_server(server)


def test_the_readme_output_table_is_exactly_what_the_service_publishes(published):
    seen = {name[len(ROOT) + 1:]: (nt_type, props.get("unit")) for name, (nt_type, props) in published.items()}
    documented = readme_outputs()
    assert sorted(set(seen) - set(documented)) == [], "published but not in the README's output table"
    assert sorted(set(documented) - set(seen)) == [], "in the README's output table but never published"
    wrong = {k: (documented[k], seen[k]) for k in documented if documented[k] != seen[k]}
    assert wrong == {}, "README (type, unit) differs from what the service published"


def test_the_readme_input_table_names_every_default_input_with_its_wire_types():
    rows = readme_inputs()
    for key, topic in DEFAULT_INPUT_TOPICS.items():
        assert topic in rows, f"README.md: input {key} ({topic}) is missing from the input table"
        for nt_type in WIRE_TYPES[key]:
            if nt_type != "float":  # accepted, but no robot code publishes a float topic
                assert f"`{nt_type}`" in rows[topic], f"README.md: {topic} does not say it takes {nt_type}"


def layout_keys(node) -> list[str]:
    """Every string in the layout that names a topic under the output root."""
    if isinstance(node, dict):
        return [k for value in node.values() for k in layout_keys(value)]
    if isinstance(node, list):
        return [k for value in node for k in layout_keys(value)]
    return [node] if isinstance(node, str) and node.startswith(ROOT + "/") else []


def test_every_topic_the_advantagescope_layout_names_is_published(published):
    layout = json.loads(LAYOUT.read_text())
    keys = layout_keys(layout)
    assert len(keys) >= 20, "the layout names too few topics to be the one the README describes"
    assert sorted(set(keys) - set(published)) == [], "the layout names topics the service never published"


def test_the_layout_has_the_shape_advantagescope_exports():
    layout = json.loads(LAYOUT.read_text())
    assert set(layout) == {"hubs", "satellites", "version"}
    tabs = layout["hubs"][0]["state"]["tabs"]["tabs"]
    assert tabs[0]["type"] == 0  # the documentation tab comes first, as AdvantageScope saves it
    for tab in tabs:
        assert {"type", "title", "controller", "controllerUUID", "renderer", "controlsHeight"} <= set(tab)
        if tab["type"] == 1:  # line graph
            for side in ("leftSources", "rightSources", "discreteSources"):
                for source in tab["controller"][side]:
                    assert set(source) == {"type", "logKey", "logType", "visible", "options"}
