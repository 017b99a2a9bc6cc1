"""The config loader: the example file loads, every problem is one line with its key path, exit 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from physics_core.config import (
    DEFAULT_INPUT_TOPICS,
    ConfigError,
    default_config,
    load_config,
    parse_config,
)
from physics_core.tools.cli import main

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "config" / "example.toml"


def test_example_config_describes_the_guides_robot():
    config = load_config(EXAMPLE)
    robot = config.robot_model()
    assert robot.describe() == (
        "RobotModel[54.4 kg, 0.74x0.74 m, wheel r=0.051 m, CoM h=0.20 m, mu=0.90, I=4.96 kg*m^2]"
    )
    assert config.core.profile == "BALANCED"
    assert config.drivetrain.module_positions_m[1] == (0.37, -0.37)
    assert [cam.topic for cam in config.vision] == ["/Catalyst/Vision/front/Pose"]
    assert config.launch.flight_time_s == 0.8


def test_every_config_file_in_the_repo_loads():
    for path in sorted((REPO / "config").glob("*.toml")):
        load_config(path)


def test_contract_example_problem_line():
    with pytest.raises(ConfigError) as err:
        parse_config({"robot": {"mass_kg": -3}}, "robot.toml")
    assert err.value.problems == ["robot.toml: robot.mass_kg: must be a positive number, got -3"]


def test_every_problem_is_reported_not_just_the_first():
    doc = {
        "robot": {"mass_kg": "heavy", "footprint_m": [0.7]},
        "core": {"profile": "FAST"},
        "network": {"port": 70000},
        "bogus": {},
        "inputs": {"pose": "no-slash", "chassis_speeds": ""},
        "mechanism": [{"name": "Arm", "kind": "rotational", "mass_kg": 5, "parent": "Elevator"}],
    }
    with pytest.raises(ConfigError) as err:
        parse_config(doc, "f.toml")
    problems = "\n".join(err.value.problems)
    for expected in (
        "f.toml: robot.mass_kg: must be a positive number, got 'heavy'",
        "f.toml: robot.footprint_m: must be a list of 2 finite numbers",
        "f.toml: core.profile: must be one of MINIMAL, BALANCED, ADVANCED, SYSTEMCORE, got 'FAST'",
        "f.toml: network.port: must be a whole number from 1 to 65535, got 70000",
        "f.toml: (top level).bogus: unknown key",
        "f.toml: inputs.pose: must be a topic starting with '/'",
        "f.toml: inputs.chassis_speeds: is required and cannot be switched off",
        "f.toml: mechanism[0].parent: names 'Elevator', which is not a mechanism here",
    ):
        assert expected in problems
    assert all("\n" not in line for line in err.value.problems)


def test_optional_input_switched_off_is_not_configured():
    config = parse_config({"inputs": {"acceleration": ""}})
    assert config.input_topic("acceleration") is None
    assert config.input_topic("pose") == DEFAULT_INPUT_TOPICS["pose"]


def test_footprint_without_module_positions_derives_a_square_swerve():
    config = parse_config({"robot": {"footprint_m": [0.6, 0.8]}})
    assert config.drivetrain.module_positions_m == ((0.4, 0.3), (0.4, -0.3), (-0.4, 0.3), (-0.4, -0.3))


def test_mechanisms_heavier_than_the_robot_are_refused():
    doc = {"robot": {"mass_kg": 20}, "mechanism": [{"name": "Lift", "mass_kg": 25}]}
    with pytest.raises(ConfigError, match="leaves nothing for the chassis"):
        parse_config(doc)


def test_default_config_is_the_guides_example_robot():
    assert default_config().robot_model().mass_kg == 54.4


def test_check_config_prints_the_description_and_exits_0(capsys):
    assert main(["check-config", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    assert "robot: 54.4 kg" in out and "profile: BALANCED" in out


def test_check_config_bad_file_exits_2_one_line_per_problem(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot]\nmass_kg = -3\nwheels = 4\n")
    assert main(["check-config", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"{bad}: robot.wheels: unknown key (expected one of: com_height_m, footprint_m, "
        "friction_coefficient, mass_kg, moment_of_inertia_kg_m2, release_delay_s, wheel_radius_m)",
        f"{bad}: robot.mass_kg: must be a positive number, got -3",
    ]


@pytest.mark.parametrize(
    "content, fragment",
    [
        (b"[robot\nmass_kg = 1", "not valid TOML"),
        (b"\xff\xfe\x00garbage", "not UTF-8 text"),
    ],
)
def test_unparseable_files_get_one_line(tmp_path, capsys, content, fragment):
    bad = tmp_path / "bad.toml"
    bad.write_bytes(content)
    assert main(["check-config", str(bad)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0]


def test_missing_file_gets_one_line(tmp_path, capsys):
    assert main(["check-config", str(tmp_path / "nope.toml")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "cannot read the file" in lines[0]


_toml_scalars = st.one_of(
    st.integers(min_value=-(10**20), max_value=10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=12),
)
_toml_values = st.recursive(
    _toml_scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=5),
        st.dictionaries(st.text(min_size=1, max_size=12), children, max_size=4),
    ),
    max_leaves=12,
)
_section_keys = st.sampled_from(
    ["robot", "drivetrain", "core", "network", "inputs", "vision", "launch", "chassis",
     "mechanism", "identifier", "power", "constraints", "capability", "service", "junk"]
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(_section_keys, _toml_values, max_size=6))
def test_any_malformed_document_gives_config_error_lines_never_a_traceback(doc):
    try:
        config = parse_config(doc, "fuzz.toml")
    except ConfigError as exc:
        assert exc.problems
        assert all(line.startswith("fuzz.toml: ") and "\n" not in line for line in exc.problems)
    else:
        config.robot_model()
        config.describe()


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=200))
def test_any_bytes_as_a_file_give_exit_0_or_2(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "f.toml"
    path.write_bytes(data)
    try:
        load_config(path)
    except ConfigError as exc:
        assert all("\n" not in line for line in exc.problems)


def test_check_config_as_a_program_exits_2_without_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot]\nmass_kg = nan\n")
    proc = subprocess.run(
        [sys.executable, "-m", "physics_core.tools.cli", "check-config", str(bad)],
        capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip() == f"{bad}: robot.mass_kg: must be a positive number, got nan"
