"""``check-config`` shows the module-state topics the daemon subscribes to: the per-module topics
when ``[inputs] module_state_topics`` is set (the array topic is then never read), else the array."""

from __future__ import annotations

from pathlib import Path

from physics_core.adapters.nt.inputs import input_specs
from physics_core.config import DEFAULT_INPUT_TOPICS, load_config, parse_config
from physics_core.tools.cli import main

REPO = Path(__file__).resolve().parents[2]
TEAM_302 = REPO / "config" / "team302-2024.toml"
TEAM_302_MODULES = [
    ("front-left module", "/Chassis/ActualFrontLeftModuleState"),
    ("front-right module", "/Chassis/ActualFrontRightModuleState"),
    ("back-left module", "/Chassis/ActualBackLeftModuleState"),
    ("back-right module", "/Chassis/ActualBackRightModuleState"),
]


def test_check_config_names_team_302s_per_module_topics_in_kinematics_order_not_the_array(capsys):
    assert main(["check-config", str(TEAM_302)]) == 0
    lines = capsys.readouterr().out.splitlines()
    start = lines.index("    module_states: one topic per module (kinematics order)")
    assert lines[start + 1:start + 5] == [f"      {name}: {topic}" for name, topic in TEAM_302_MODULES]
    assert lines[start + 5] == "    acceleration: (off)"  # the inputs' order is otherwise kept
    assert not any(DEFAULT_INPUT_TOPICS["module_states"] in line for line in lines)


def test_the_described_module_topics_are_the_ones_the_daemon_subscribes_to():
    config = load_config(TEAM_302)
    subscribed = [spec.topic for spec in input_specs(config) if spec.key == "module_states"]
    described = [line.split(": ", 1)[1] for line in config.describe().splitlines()
                 if line.startswith("      ") and "module: " in line]
    assert described == subscribed == [topic for _, topic in TEAM_302_MODULES]


def test_without_per_module_topics_the_array_topic_is_shown():
    lines = parse_config({}).describe().splitlines()
    assert f"    module_states: {DEFAULT_INPUT_TOPICS['module_states']}" in lines
    assert not any("one topic per module" in line for line in lines)
    renamed = parse_config({"inputs": {"module_states": "/Robot/Modules"}}).describe().splitlines()
    assert "    module_states: /Robot/Modules" in renamed
    off = parse_config({"inputs": {"module_states": ""}}).describe().splitlines()
    assert "    module_states: (off)" in off


def test_a_robot_with_other_than_four_modules_numbers_its_module_topics():
    doc = {
        "drivetrain": {"module_positions_m": [[0.3, 0.3], [0.3, -0.3], [-0.3, 0.0]]},
        "inputs": {"module_state_topics": ["/M/A", "/M/B", "/M/C"]},
    }
    lines = parse_config(doc).describe().splitlines()
    start = lines.index("    module_states: one topic per module (kinematics order)")
    assert lines[start + 1:start + 4] == ["      module 0: /M/A", "      module 1: /M/B", "      module 2: /M/C"]
