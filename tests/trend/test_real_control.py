"""A real control: the same mechanism recorded twice reports no material change.

No team published two SysId runs of one mechanism from different days, so each real SysId file is
split in two: its forward tests (slow-forward, fast-forward) as one recording and its backward tests
as the other, each with a quasistatic ramp and a dynamic step, as SysId would record them. The two
are the same robot on the same day; a change flagged between them would be the fits' uncertainty
too small. A second check plants a real change, 0.3 V more on every voltage of the later half's
motion (a friction the mechanism did not have), and it must be found: the control can fail.
"""

from __future__ import annotations

import json

import pytest
from shared_data import REAL_DATA

from physics_core.tools.cli import main

TESTS = ("slow-forward", "slow-backward", "fast-forward", "fast-backward")
FILES = ("stma7028-2022-shooter-sysid.json", "team581-2022-compbot-drivetrain-sysid.json")


def _halves(name, folder, extra_friction_v=0.0):
    src = json.loads((REAL_DATA / name).read_text())
    meta = {k: v for k, v in src.items() if k not in TESTS}
    folder.mkdir()
    for index, direction in enumerate(("forward", "backward")):
        part = {t: src[t] for t in TESTS if t.endswith(direction)}
        if index == 1 and extra_friction_v:
            volts_columns = (1, 2) if src["test"] == "Drivetrain" else (1,)
            for rows in part.values():
                for row in rows:
                    moving = any(abs(row[c]) > 0.0 for c in volts_columns)
                    for c in volts_columns:
                        if moving:
                            row[c] += extra_friction_v if row[c] > 0 else -extra_friction_v
        (folder / f"{index}_{direction}.json").write_text(json.dumps({**meta, **part}))
    return folder


@pytest.mark.parametrize("name", FILES)
def test_two_halves_of_one_real_sysid_recording_report_no_change(name, tmp_path, capsys):
    folder = _halves(name, tmp_path / "halves")
    assert main(["trend", str(folder), "--json", str(tmp_path / "t.json")]) == 0
    result = json.loads((tmp_path / "t.json").read_text())
    assert len(result["recordings"]) == 2
    mechanisms = result["mechanisms"]
    assert len(mechanisms) == (2 if "drivetrain" in name else 1)  # a drivetrain's sides are two mechanisms
    for mechanism in mechanisms:
        assert set(mechanism["series"]) >= {"kS", "kV", "kA"}
        assert all(len(points) == 2 for points in mechanism["series"].values())
        assert mechanism["changes"] == [], mechanism["summary"]
    assert "no step larger than the fits' uncertainties over 2 recordings" in capsys.readouterr().out


def test_a_friction_planted_in_the_later_half_is_found(tmp_path):
    folder = _halves(FILES[0], tmp_path / "halves", extra_friction_v=0.3)
    assert main(["trend", str(folder), "--json", str(tmp_path / "t.json")]) == 0
    (mechanism,) = json.loads((tmp_path / "t.json").read_text())["mechanisms"]
    changes = {c["figure"]: c for c in mechanism["changes"]}
    assert "kS" in changes and changes["kS"]["effect"] == "coulomb_friction"
    assert changes["kS"]["parameters"]["size"] == pytest.approx(0.3, abs=0.1)
