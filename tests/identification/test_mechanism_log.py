"""The mechanism recording reader on the real SysId file, a real .wpilog written here, and CSV."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from physics_core.adapters.recordings.mechanism_log import (
    RecordingError,
    load_mechanism_recording,
    load_mechanism_recordings,
    strip_entry_prefixes,
)
from shared_data import TEAM302_WPILOG, TEAM581_SYSID

REAL_SYSID = TEAM581_SYSID
REAL_SWERVE_LOG = TEAM302_WPILOG


def test_the_real_drivetrain_file_gives_two_sides_in_radians_with_four_segments():
    left, right = load_mechanism_recordings(REAL_SYSID)
    assert (left.side, right.side) == ("left", "right")
    assert left.units == "rad"
    assert [s[0] for s in left.segments] == ["fast-backward", "fast-forward", "slow-backward", "slow-forward"]
    assert len(left) == 427 + 467 + 2567 + 2531
    assert np.all(np.diff(left.time_s) >= 0.0)
    raw = json.loads(REAL_SYSID.read_text())
    row = raw["slow-forward"][100]
    sf = left.segment("slow-forward")
    assert sf.velocity[100] == pytest.approx(row[5] * 2.0 * math.pi)
    assert right.segment("slow-forward").voltage_v[100] == row[2]


def test_a_drivetrain_file_asks_for_a_side_in_one_line():
    with pytest.raises(RecordingError) as err:
        load_mechanism_recording(REAL_SYSID)
    assert "side='left'" in str(err.value) and "\n" not in str(err.value)
    assert load_mechanism_recording(REAL_SYSID, side="right").side == "right"


def test_prefixes_are_stripped():
    assert strip_entry_prefixes("NT:/AdvantageKit/RealOutputs/Elevator/Voltage") == "/Elevator/Voltage"
    assert strip_entry_prefixes("NT:/Catalyst/Power/BatteryVoltage") == "/Power/BatteryVoltage"
    assert strip_entry_prefixes("/RealOutputs/Arm/Position") == "/Arm/Position"


def _write_wpilog(path: Path, series: dict[str, list[tuple[float, float]]]) -> None:
    import wpiutil
    from wpiutil.log import DoubleLogEntry

    writer = wpiutil.DataLogWriter(str(path))
    entries = {name: DoubleLogEntry(writer, name) for name in series}
    merged = sorted((t, name, v) for name, pts in series.items() for t, v in pts)
    for t, name, v in merged:
        entries[name].append(v, int(round(t * 1e6)))
    writer.flush()
    writer.stop()


def test_a_wpilog_mechanism_is_aligned_on_the_velocity_timestamps(tmp_path):
    path = tmp_path / "elevator.wpilog"
    ts = [1.0 + 0.02 * i for i in range(50)]
    _write_wpilog(
        path,
        {
            "NT:/Catalyst/Elevator/Voltage": [(t - 0.001, 0.1 * i) for i, t in enumerate(ts)],
            "NT:/Catalyst/Elevator/Velocity": [(t, 0.2 * i) for i, t in enumerate(ts)],
            "NT:/Catalyst/Elevator/Position": [(t, 0.01 * i) for i, t in enumerate(ts)],
            "NT:/Catalyst/Power/BatteryVoltage": [(t, 12.0) for t in ts[::5]],
            "/RealOutputs/Other/Thing": [(t, 1.0) for t in ts],
        },
    )
    rec = load_mechanism_recording(path)
    assert rec.name == "Elevator" and rec.current_a is None
    assert len(rec) == 50
    assert rec.voltage_v[10] == pytest.approx(1.0)
    assert rec.velocity[10] == pytest.approx(2.0)
    assert rec.battery_v is not None and np.all(rec.battery_v == 12.0)
    assert rec.time_s[0] == pytest.approx(1.0)


def test_a_wpilog_drops_non_finite_values_and_counts_them(tmp_path):
    path = tmp_path / "nan.wpilog"
    ts = [0.02 * i for i in range(20)]
    volts = [(t, math.nan if i == 5 else 1.0) for i, t in enumerate(ts)]
    _write_wpilog(
        path,
        {
            "/Arm/Voltage": volts,
            "/Arm/Velocity": [(t, 1.0) for t in ts],
            "/Arm/Position": [(t, 1.0) for t in ts],
        },
    )
    rec = load_mechanism_recording(path, mechanism="Arm")
    assert rec.dropped_rows == 1
    assert np.all(np.isfinite(rec.voltage_v))


def test_a_wpilog_with_no_mechanism_names_what_is_missing():
    with pytest.raises(RecordingError) as err:
        load_mechanism_recording(REAL_SWERVE_LOG)
    assert "no mechanism" in str(err.value) and str(REAL_SWERVE_LOG) in str(err.value)
    with pytest.raises(RecordingError) as err:
        load_mechanism_recording(REAL_SWERVE_LOG, mechanism="Elevator")
    assert "/Elevator/Voltage" in str(err.value)


def test_a_wpilog_with_two_mechanisms_asks_which(tmp_path):
    path = tmp_path / "two.wpilog"
    pts = [(0.02 * i, 1.0) for i in range(5)]
    _write_wpilog(path, {f"/{m}/{s}": pts for m in ("Arm", "Elevator") for s in ("Voltage", "Velocity", "Position")})
    with pytest.raises(RecordingError, match="Arm, Elevator"):
        load_mechanism_recording(path)
    assert load_mechanism_recording(path, mechanism="Arm").name == "Arm"


def test_csv_with_header_in_any_order_and_bad_rows_dropped(tmp_path):
    path = tmp_path / "flywheel.csv"
    path.write_text("velocity,time,voltage,position,current\n1,0.00,2,0,10\n2,0.02,3,0.1,11\nx,0.04,3,0.2,1\n3,0.06,4,0.3,12\n")
    rec = load_mechanism_recording(path, mechanism="Flywheel")
    assert rec.name == "Flywheel" and len(rec) == 3 and rec.dropped_rows == 1
    assert list(rec.velocity) == [1.0, 2.0, 3.0]
    assert rec.current_a is not None and list(rec.current_a) == [10.0, 11.0, 12.0]


@pytest.mark.parametrize(
    "content, expected",
    [
        ("time,voltage,position\n0,1,2\n", "lacks velocity"),
        ("", "is empty"),
        ("time,voltage,position,velocity\n0,1,2,3\n", "usable data rows"),
    ],
)
def test_bad_csv_files_give_one_line_errors(tmp_path, content, expected):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(RecordingError) as err:
        load_mechanism_recording(path)
    assert expected in str(err.value) and "\n" not in str(err.value)


def test_bad_json_files_give_one_line_errors(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{"fast-forward": [[0, 1, 2]]}')
    with pytest.raises(RecordingError, match="row 0 has 3 columns, expected 4"):
        load_mechanism_recording(path)
    path.write_text('{"something": 1}')
    with pytest.raises(RecordingError, match="not a SysId recording"):
        load_mechanism_recording(path)
    path.write_text("{not json")
    with pytest.raises(RecordingError, match="not valid JSON"):
        load_mechanism_recording(path)
    with pytest.raises(RecordingError, match="no such file"):
        load_mechanism_recording(tmp_path / "missing.wpilog")


def test_a_mechanism_sysid_file_scales_by_units_per_rotation(tmp_path):
    path = tmp_path / "elevator.json"
    doc = {
        "test": "Elevator",
        "units": "Meters",
        "unitsPerRotation": 0.1,
        "slow-forward": [[0.0, 1.0, 2.0, 3.0], [0.005, 1.1, 2.1, "NaN"], [0.01, 1.2, 2.2, 3.2]],
    }
    path.write_text(json.dumps(doc).replace('"NaN"', "NaN"))
    rec = load_mechanism_recording(path)
    assert rec.units == "m" and rec.side is None and rec.dropped_rows == 1
    assert rec.position[0] == pytest.approx(0.2) and rec.velocity[1] == pytest.approx(0.32)
