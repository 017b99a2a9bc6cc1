"""``physics-core mismatch`` end to end: CSV recordings in, the contract's JSON and a report out."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from wpiutil.log import DataLogReader

from physics_core.tools.cli import main

from ._cases import cases

CONTRACT_KEYS = {"mechanism", "signal", "baseline", "windows", "findings", "corrected", "verdict"}
VOCABULARY = {
    "coulomb_friction": "kS", "viscous_friction": "kV_extra", "quadratic_drag": "kD", "gravity": "kG",
    "gravity_offset": "offset_deg", "latency": "delay_s", "current_limit": "limit_V",
    "battery_sag": "resistance_ohm", "backlash": "width", "inertia": "kA_scale", "gain": "scale",
    "traction_limit": "accel_limit",
}


def _write_csv(path, data) -> None:
    rows = np.column_stack([data.time_s, data.voltage_v, data.position, data.velocity])
    lines = ["time,voltage,position,velocity"] + [",".join(f"{x:.9g}" for x in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def gravity_case(tmp_path_factory):
    case = cases.build_cases(names=("elevator_gravity_closed_loop",))[0]
    folder = tmp_path_factory.mktemp("elevator")
    _write_csv(folder / "sim.csv", case.sim)
    _write_csv(folder / "real.csv", case.real)
    return folder


def test_json_and_report_from_a_simulation_recording(gravity_case, capsys):
    out = gravity_case / "result.json"
    report = gravity_case / "report"
    code = main([
        "mismatch", "--sim", str(gravity_case / "sim.csv"), "--real", str(gravity_case / "real.csv"),
        "--kind", "elevator", "--mechanism", "Elevator", "--json", str(out), "--report", str(report),
    ])
    assert code == 0
    assert "one effect found: gravity" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert CONTRACT_KEYS <= set(doc)
    assert doc["mechanism"] == "Elevator" and doc["signal"] == "velocity"
    assert {"kS", "kV", "kA", "kG"} <= set(doc["baseline"]["terms"])
    assert doc["baseline"]["heldout_rmse"] > doc["corrected"]["heldout_rmse"]
    for window in doc["windows"]:
        assert set(window) == {"start_s", "end_s", "peak", "condition"} and window["end_s"] >= window["start_s"]
    assert [f["effect"] for f in doc["findings"]] == ["gravity"]
    finding = doc["findings"][0]
    assert set(finding) == {
        "effect", "parameters", "explains", "heldout_rmse_before", "heldout_rmse_after", "description",
        "explained_excess", "signature",
    }
    assert 0.5 < finding["explained_excess"] <= 1.0 and 0.5 < doc["explained_excess"] <= 1.0
    # Which unit a CSV column is in is the reader's (i15-read); the result carries it as the contract says.
    assert set(doc["units"]) == {"position", "velocity"} and doc["units"]["velocity"] == doc["units"]["position"] + "/s"
    # The signature: a missing weight pulls the residual one way at every height, and the
    # correction takes it away in every bin.
    signature = finding["signature"]
    assert signature["variable"] == "position" and signature["variable_unit"] == doc["units"]["position"]
    bins = signature["bins"]
    assert len(bins) >= 4 and sum(b["rows"] for b in bins) > 100
    assert all(abs(b["after_mean"]) < abs(b["before_mean"]) for b in bins)
    assert finding["parameters"]["kG"] == pytest.approx(0.6, rel=0.15)
    assert "kG = 0.6" in finding["description"]
    assert set(doc["corrected"]) == {"rmse", "heldout_rmse", "improvement"}
    assert doc["corrected"]["improvement"] >= 0.5
    assert doc["verdict"].startswith("one effect found: gravity. It explains")
    # Nothing in the JSON is NaN or infinite (json would write NaN, which is not JSON).
    assert "NaN" not in out.read_text() and "Infinity" not in out.read_text()

    assert {p.name for p in report.iterdir()} == {
        "report.html", "velocity.png", "residual.png", "signature_1_gravity.png", "corrected.wpilog",
    }
    page = (report / "report.html").read_text()
    assert "gravity" in page and "velocity.png" in page and "residual.png" in page
    for png in ("velocity.png", "residual.png"):
        assert (report / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    reader = DataLogReader(str(report / "corrected.wpilog"))
    assert reader.isValid()
    names, counts, last = {}, {}, {}
    for record in reader:
        if record.isStart():
            start = record.getStartData()
            names[start.entry] = (start.name, start.type)
            continue
        if record.isControl():
            continue
        name, kind = names[record.getEntry()]
        assert kind == "double"
        value = record.getDouble()
        assert math.isfinite(value)
        counts[name] = counts.get(name, 0) + 1
        assert record.getTimestamp() >= last.get(name, -1)
        last[name] = record.getTimestamp()
    rows = sum(1 for _ in (gravity_case / "real.csv").open()) - 1
    for entry in ("Real/Velocity", "Sim/Velocity", "Corrected/Velocity", "Residual/Before", "Residual/After",
                  "Voltage", "HeldOut"):
        assert counts[f"/Mismatch/Elevator/{entry}"] == rows


def test_json_to_stdout_with_a_baseline_on_the_command_line(gravity_case, capsys):
    code = main([
        "mismatch", "--baseline", "kS=0,kV=5.0,kA=0.1,kG=0", "--real", str(gravity_case / "real.csv"),
        "--kind", "elevator", "--json", "-",
    ])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["baseline"]["terms"] == {"kS": 0.0, "kV": 5.0, "kA": 0.1, "kG": 0.0}
    assert doc["baseline"]["source"] == "given on the command line"
    assert [f["effect"] for f in doc["findings"]] == ["gravity"]
    assert all(VOCABULARY[f["effect"]] in f["parameters"] for f in doc["findings"])


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--real", "REAL"], "give exactly one baseline"),
        (["--real", "REAL", "--baseline", "kV=2", "--motor", "neo", "--gearing", "5"], "give exactly one baseline"),
        (["--real", "REAL", "--baseline", "kV=2,kA=zero"], "--baseline: kA must be a number, got 'zero'"),
        (["--real", "REAL", "--baseline", "kV=2"], "--baseline: kA is required"),
        (["--real", "REAL", "--baseline", "kV=2,kA=0.1,kX=1"], "is not KEY=VALUE"),
        (["--real", "REAL", "--motor", "neo"], "--motor needs --gearing"),
        (["--real", "MISSING", "--baseline", "kV=2,kA=0.1"], "no such file"),
    ],
)
def test_bad_usage_is_one_line_and_exit_2(gravity_case, capsys, argv, message):
    argv = [str(gravity_case / "real.csv") if a == "REAL" else str(gravity_case / "nope.csv") if a == "MISSING" else a
            for a in argv]
    assert main(["mismatch", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err
    assert "\n" not in err and "Traceback" not in err


def test_a_recording_without_motion_is_a_failed_analysis_exit_1(tmp_path, capsys):
    still = tmp_path / "still.csv"
    still.write_text("time,voltage,position,velocity\n" + "".join(f"{0.01 * i},0,0,0\n" for i in range(200)))
    assert main(["mismatch", "--baseline", "kV=2,kA=0.1", "--real", str(still)]) == 1
    assert "moving rows" in capsys.readouterr().err
