"""Real data: Team 581's 2022 drivetrain SysId recording against a spec-sheet simulation.

The simulation is the spec sheet alone: two Falcon 500s per side through 12.75:1, no friction,
each side moving half of an assumed 62 kg robot on 4 in (0.0508 m) wheels. Units are wheel radians
(PROVENANCE.md). SysId-style fits of the same data give kS 0 to 0.06 V, kV about 0.225 V/(rad/s),
kA about 0.015 V/(rad/s^2), and no input delay beyond one 5 ms row.
"""

from __future__ import annotations

import json

import pytest

from physics_core.adapters.recordings.mechanism_log import load_mechanism_recordings
from physics_core.identification.offline import fit_drivetrain
from physics_core.tools.cli import main

from ._cases import REAL_581

SPEC = ["--motor", "falcon500", "--gearing", "12.75", "--motors", "2", "--wheel-radius-m", "0.0508", "--mass-kg", "31"]

pytestmark = pytest.mark.skipif(not REAL_581.is_file(), reason="the shared real recordings are not on this machine")


def _run(tmp_path, real, *baseline) -> dict:
    out = tmp_path / "mismatch.json"
    assert main(["mismatch", "--real", str(real), *baseline, "--json", str(out)]) == 0
    return json.loads(out.read_text())


def _delayed_copy(tmp_path, rows: int):
    """The recording with its voltage columns moved ``rows`` earlier: the motor now answers late."""
    doc = json.loads(REAL_581.read_text())
    for key in ("slow-forward", "slow-backward", "fast-forward", "fast-backward"):
        table = doc[key]
        volts = [(r[1], r[2]) for r in table]
        for i, row in enumerate(table):
            row[1], row[2] = volts[min(len(table) - 1, i + rows)]
    path = tmp_path / "team581-delayed.json"
    path.write_text(json.dumps(doc))
    return path


def _late_response_copy(tmp_path, rows: int):
    """The recording with its position and velocity columns moved ``rows`` later (the first row held).

    The same delay as ``_delayed_copy`` without losing the launches' first rows: moving the voltage
    12 rows earlier would put each launch's step before its test starts.
    """
    doc = json.loads(REAL_581.read_text())
    for key in ("slow-forward", "slow-backward", "fast-forward", "fast-backward"):
        table = doc[key]
        response = [r[3:7] for r in table]
        for i, row in enumerate(table):
            row[3:7] = response[max(0, i - rows)]
    path = tmp_path / "team581-late.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.fixture(scope="module")
def untouched(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("u"), REAL_581, *SPEC)


def test_the_spec_sheet_left_out_friction_close_to_what_identify_finds(untouched):
    findings = {f["effect"]: f["parameters"] for f in untouched["findings"]}
    assert "coulomb_friction" in findings, untouched["verdict"]
    ks = findings["coulomb_friction"]["kS"]
    assert 0.0 < ks < 0.1
    identified = fit_drivetrain(load_mechanism_recordings(REAL_581))
    assert abs(ks - identified.gains["kS"]) <= 3.0 * identified.sigmas["kS"]


def test_the_corrected_model_has_sysid_like_gains_and_improves_on_held_out_rows(untouched):
    findings = {f["effect"]: f["parameters"] for f in untouched["findings"]}
    terms = untouched["baseline"]["terms"]
    kv = terms["kV"] + findings.get("viscous_friction", {}).get("kV_extra", 0.0)
    ka = terms["kA"] * findings.get("inertia", {}).get("kA_scale", 1.0)
    assert kv == pytest.approx(0.225, rel=0.03)
    assert ka == pytest.approx(0.015, rel=0.25)
    assert untouched["corrected"]["heldout_rmse"] < untouched["baseline"]["heldout_rmse"]
    assert untouched["corrected"]["improvement"] > 0.05


def test_the_untouched_recording_shows_no_latency(untouched):
    assert "latency" not in {f["effect"] for f in untouched["findings"]}
    assert all("latency" not in p["effects"] for p in untouched["indistinguishable"])


def _latency_found(doc: dict) -> float:
    findings = {f["effect"]: f["parameters"] for f in doc["findings"]}
    assert "latency" in findings, doc["verdict"]
    assert doc["corrected"]["heldout_rmse"] < doc["baseline"]["heldout_rmse"]
    return findings["latency"]["delay_s"]


def test_a_40_ms_delay_injected_into_the_voltage_is_found_against_the_spec_sheet(tmp_path):
    doc = _run(tmp_path, _delayed_copy(tmp_path, 8), *SPEC)
    assert _latency_found(doc) == pytest.approx(0.040, abs=0.008)
    findings = {f["effect"]: f["parameters"] for f in doc["findings"]}
    # With the delay named, the inertia is the untouched recording's (about 1.7x), not the 3.1x
    # that stood in for the delay before response timing judged it.
    assert findings.get("inertia", {}).get("kA_scale", 1.0) < 2.2
    assert "coulomb_friction" in findings


@pytest.mark.parametrize(("rows", "delay_s"), [(4, 0.020), (12, 0.060)])
def test_other_injected_delays_are_estimated_near_their_own_value(tmp_path, rows, delay_s):
    late = _delayed_copy(tmp_path, rows) if rows < 11 else _late_response_copy(tmp_path, rows)
    doc = _run(tmp_path, late, *SPEC)
    assert _latency_found(doc) == pytest.approx(delay_s, abs=0.008)
