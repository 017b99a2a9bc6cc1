"""``physics-core mismatch`` without ``--kind``: the kind its help promises is the kind it uses."""

from __future__ import annotations

import argparse

import pytest

from physics_core.adapters.recordings.mechanism_log import load_mechanism_recordings
from physics_core.tools import mismatch
from physics_core.tools.recording_data import mechanism_data


def _kind_help() -> str:
    parser = argparse.ArgumentParser()
    mismatch.add_arguments(parser)
    text = " ".join(parser.format_help().split())
    start = text.index("mechanism kind (default:")
    return text[start:text.index("--side {", start)]


def _csv(path) -> str:
    rows = [f"{0.02 * i:.2f},{0.5 * i:.1f},{0.01 * i * i:.4f},{0.02 * i:.2f}" for i in range(5)]
    path.write_text("time,voltage,position,velocity\n" + "\n".join(rows) + "\n")
    return str(path)


@pytest.mark.parametrize(
    "file_name, mechanism, kind",
    [
        ("left_drive.csv", None, "drivetrain"),
        ("Arm_sweep.csv", None, "arm"),
        ("elevator.csv", None, "elevator"),
        ("flywheel.csv", None, "flywheel"),
        ("shooter_top.csv", None, "flywheel"),
        ("wrist.csv", None, "simple"),
        ("run3.csv", "Elevator", "elevator"),  # --mechanism wins over the file's name
    ],
)
def test_the_default_kind_is_guessed_from_the_name(tmp_path, file_name, mechanism, kind):
    path = _csv(tmp_path / file_name)
    data = mechanism_data(load_mechanism_recordings(path, mechanism), "both", None, None, mechanism)
    assert data.kind == kind


def test_the_kind_help_says_the_name_decides_and_which_words():
    text = _kind_help()
    assert "drivetrain SysId file" in text and "name" in text and "--mechanism" in text, text
    for word in ("drive", "arm", "elevator", "flywheel", "shooter", "simple"):
        assert word in text, f"the --kind help does not say that {word!r} in a name decides the kind: {text}"


def test_an_explicit_kind_overrides_the_name(tmp_path):
    path = _csv(tmp_path / "elevator.csv")
    assert mechanism_data(load_mechanism_recordings(path), "both", "arm", None, None).kind == "arm"
