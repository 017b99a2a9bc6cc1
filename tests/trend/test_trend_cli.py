"""``physics-core trend`` end to end on a small seeded event written with our DataLog writer: the
change found where it was made and named, the batteries told apart, a control event silent, files
it cannot use listed with the reason, and the order taken from the names and from FMSInfo."""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import replace

import pytest
from shared_data import TEAM302_WPILOG

from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder
from physics_core.tools.cli import main

from ._event import trend_event

RECORDINGS = 12
SECONDS = 30.0


def _plan(control: bool):
    plan = trend_event.plan_event(RECORDINGS, seed=5, control=control)
    if control:
        return plan
    # a step the test knows; the generator's own seeded points are the benchmark's business
    return replace(plan, friction_step_at=7, motor_swap_at=None, wheel_wear_fraction=0.0)


@pytest.fixture(scope="module")
def event(tmp_path_factory):
    root = tmp_path_factory.mktemp("event")
    plan = _plan(control=False)
    paths = trend_event.write_event(root / "main", plan, SECONDS, seed=5)
    control = _plan(control=True)
    trend_event.write_event(root / "control", control, SECONDS, seed=9, formats=("akit",))
    return root, plan, paths


def _run(args, capsys):
    code = main(["trend", *args])
    return code, capsys.readouterr()


@pytest.mark.parametrize("fmt", ["akit", "daemon"])
def test_the_friction_step_is_found_in_its_match_and_named(event, fmt, capsys, tmp_path):
    root, plan, paths = event
    code, out = _run([str(root / "main" / fmt), "--json", str(tmp_path / "t.json")], capsys)
    assert code == 0, out.err
    result = json.loads((tmp_path / "t.json").read_text())
    labels = [r["label"] for r in result["recordings"]]
    assert labels == [trend_event.label_of(plan, i, p) for i, p in enumerate(paths[fmt])]
    elevator = next(m for m in result["mechanisms"] if m["name"] == "Elevator")
    assert [(c["figure"], c["effect"], c["kind"]) for c in elevator["changes"]] == [("kS", "coulomb_friction", "step")]
    change = elevator["changes"][0]
    assert abs(change["index"] - plan.friction_step_at) <= 1
    assert 0.1 < change["parameters"]["size"] < 0.3  # 0.21 V made; the fit reads kS a little low
    assert change["description"].startswith("Elevator: coulomb_friction +") and " V from " in change["description"]
    # named again by the mismatch analysis, real against real, between the recordings either side
    (physics,) = elevator["mismatch"]
    assert change["physics"] == ["coulomb_friction"] and physics["recording"] == change["recording"]
    assert physics["findings"][0]["parameters"]["kS"] == pytest.approx(0.21, rel=0.3)
    assert len(elevator["series"]["kS"]) == RECORDINGS and all(p["std"] > 0 for p in elevator["series"]["kS"])
    battery = next(m for m in result["mechanisms"] if m["name"] == "Battery")
    found = sorted(b["resistance_ohm"] for b in battery["batteries"])
    assert found == pytest.approx(sorted(plan.batteries_ohm), rel=0.15)
    others = [(m["name"], c["figure"]) for m in result["mechanisms"] for c in m["changes"] if m["name"] != "Elevator"]
    assert others == []
    assert "Elevator: coulomb_friction +" in out.out and "nothing else changed" in out.out


def test_a_control_event_flags_nothing(event, capsys, tmp_path):
    root, _, _ = event
    code, out = _run([str(root / "control" / "akit"), "--json", "-"], capsys)
    assert code == 0, out.err
    result = json.loads(out.out)  # '-': the JSON alone on stdout
    assert len(result["recordings"]) == RECORDINGS
    assert [(m["name"], c["figure"]) for m in result["mechanisms"] for c in m["changes"]] == []
    assert {m["name"] for m in result["mechanisms"]} >= {"Elevator", "Flywheel", "Module0", "Module3", "Battery"}


def test_files_it_cannot_use_are_listed_and_the_rest_analysed(event, capsys, tmp_path):
    root, _, paths = event
    folder = tmp_path / "mixed"
    shutil.copytree(root / "control" / "akit", folder)
    good = sorted(folder.iterdir())[0]
    (folder / "damaged.wpilog").write_bytes(good.read_bytes()[:300])
    (folder / "notes.wpilog").write_text("not a log\n")
    with WpilogRecorder(folder / "FRC_20250320_070000.wpilog") as log:  # two seconds of a rest
        for k in range(100):
            log.append_double("NT:/Catalyst/Elevator/Voltage", k * 20000, 0.0)
            log.append_double("NT:/Catalyst/Elevator/Velocity", k * 20000, 0.0)
    code, out = _run([str(folder), str(tmp_path / "missing"), "--json", str(tmp_path / "m.json")], capsys)
    assert code == 0, out.err
    result = json.loads((tmp_path / "m.json").read_text())
    assert len(result["recordings"]) == RECORDINGS
    reasons = {u["file"].rsplit("/", 1)[-1]: u["reason"] for u in result["unusable"] if "mechanism" not in u}
    assert set(reasons) == {"damaged.wpilog", "notes.wpilog", "FRC_20250320_070000.wpilog", "missing"}
    assert "too short" in reasons["FRC_20250320_070000.wpilog"]
    assert "no such file" in reasons["missing"]
    assert all("\n" not in r for r in reasons.values())
    assert "not used: 4 file(s)" in out.out


def test_the_match_is_read_from_fmsinfo_when_the_name_does_not_say(tmp_path, capsys):
    plan = replace(trend_event.plan_event(4, seed=2, control=True), match_of=(1, 2, 3, 4))  # all match driving
    folder = tmp_path / "renamed"
    folder.mkdir()
    for index in range(4):
        sig = trend_event.record_signals(plan, index, 12.0, seed=2)
        # named in reverse order with no time in the name, and one modification time for all:
        # only FMSInfo's match number can put them right
        path = trend_event.write_daemon(folder / f"log{3 - index}.wpilog", sig, match=index + 1)
        os.utime(path, (1_700_000_000, 1_700_000_000))
    code, out = _run([str(folder), "--json", str(tmp_path / "f.json"), "--mechanism", "Flywheel", "--progress"], capsys)
    assert code == 0, out.err
    assert "100% done" in out.err  # the progress bar over the files, on stderr
    result = json.loads((tmp_path / "f.json").read_text())
    assert [r["label"] for r in result["recordings"]] == ["Q1", "Q2", "Q3", "Q4"]
    files = [r["file"].rsplit("/", 1)[-1] for r in result["recordings"]]
    assert files == ["log3.wpilog", "log2.wpilog", "log1.wpilog", "log0.wpilog"]
    assert [m["name"] for m in result["mechanisms"]] == ["Flywheel"]
    summary = "Flywheel: no step larger than the fits' uncertainties over 4 recordings (a drift needs at least 5)"
    assert summary in out.out


def test_a_real_log_with_nothing_to_trend_is_listed_and_the_exit_says_so(capsys):
    code, out = _run([str(TEAM302_WPILOG)], capsys)  # swerve states and poses, no voltages or currents
    assert code == 1
    assert f"{TEAM302_WPILOG}: holds no mechanism (a voltage and a velocity entry)" in out.out
    assert out.err.strip() == "error: no recording could be used (each is listed above with the reason)"
