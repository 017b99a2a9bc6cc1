"""The pieces: spec-sheet motors, baselines, the effect library, the simulator, look-alikes, purity."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from physics_core.mismatch.analysis import analyse
from physics_core.mismatch.baseline import (
    MOTORS,
    BaselineFit,
    identify_baseline,
    parse_baseline_terms,
    spec_sheet_baseline,
)
from physics_core.mismatch.effects import default_library
from physics_core.adapters.reports.mismatch_report import to_json
from physics_core.mismatch.simulate import MechanismData, MechanismModel, simulate_velocity

from ._cases import cases

VOCABULARY = {
    "coulomb_friction": "kS", "viscous_friction": "kV_extra", "quadratic_drag": "kD", "gravity": "kG",
    "gravity_offset": "offset_deg", "latency": "delay_s", "current_limit": "limit_V",
    "battery_sag": "resistance_ohm", "backlash": "width", "inertia": "kA_scale", "gain": "scale",
    "traction_limit": "accel_limit",
}


@pytest.mark.parametrize(
    "name, factory", [("falcon500", "falcon500"), ("krakenx60", "krakenX60"), ("neo", "NEO"),
                      ("neovortex", "neoVortex"), ("cim", "CIM")]
)
def test_motor_figures_match_wpimath(name, factory):
    from wpimath.system.plant import DCMotor

    ref = getattr(DCMotor, factory)(1)
    spec = MOTORS[name]
    assert spec.resistance_ohm == pytest.approx(ref.R, rel=1e-9)
    assert spec.kt_nm_per_a == pytest.approx(ref.Kt, rel=1e-9)
    assert spec.kv_rad_per_s_per_v == pytest.approx(ref.Kv, rel=1e-6)


def test_falcon_spec_sheet_kv_through_12_75_is_0_2277():
    model = spec_sheet_baseline("falcon500", 12.75, "drivetrain", motors=2, wheel_radius_m=0.0508, mass_kg=31.0)
    assert model.kV == pytest.approx(12.75 / 56.0029, rel=1e-4)
    assert model.kS == 0.0
    # kA = J R / (n G Kt) with J = m r^2.
    assert model.kA == pytest.approx(31.0 * 0.0508**2 * (12 / 257) / (2 * 12.75 * 4.69 / 257), rel=1e-9)


def test_spec_sheet_refuses_what_it_cannot_build():
    with pytest.raises(ValueError, match="unknown motor 'falcon9000'"):
        spec_sheet_baseline("falcon9000", 10.0, "flywheel", moment_of_inertia_kg_m2=0.01)
    with pytest.raises(ValueError, match="gives kV but not kA"):
        spec_sheet_baseline("neo", 3.0, "flywheel")


def test_parse_baseline_terms():
    model = parse_baseline_terms("kS=0.1, kV=2.4, kA=0.06, kG=0.4", "elevator")
    assert (model.kS, model.kV, model.kA, model.kG) == (0.1, 2.4, 0.06, 0.4)
    with pytest.raises(ValueError, match="kV must be positive, got -1"):
        parse_baseline_terms("kV=-1,kA=0.1", "simple")
    with pytest.raises(ValueError, match="must be finite"):
        parse_baseline_terms("kV=nan,kA=0.1", "simple")


def test_identify_baseline_recovers_the_simulation_gains():
    elevator = cases._replace(cases.ELEVATOR, kG=0.5, kS=0.2)
    rec = cases.run_plant(elevator, 12.0, 0.01, cases.sine_voltage(4.0, 2.0, 0.5), np.random.default_rng(3), 0.002, 0.0, 0.5)
    fit = identify_baseline(cases._data("sim", "elevator", "m", rec, False))
    assert fit.model.kV == pytest.approx(5.0, rel=0.02)
    assert fit.model.kA == pytest.approx(0.1, rel=0.1)
    assert fit.model.kG == pytest.approx(0.5, rel=0.05)
    assert fit.model.kS == pytest.approx(0.2, rel=0.15)


def test_library_is_the_contract_vocabulary_sorted_by_name():
    """Every finding's name is the contract's; the one nuisance (a logger's sample skew) is never a finding."""
    library = default_library()
    findable = [e for e in library if not getattr(e, "nuisance", False)]
    assert [e.name for e in findable] == sorted(VOCABULARY)
    assert {e.name: e.key for e in findable} == VOCABULARY
    assert [e.name for e in library if getattr(e, "nuisance", False)] == ["sample_alignment"]


def test_simulator_steady_state_and_delay():
    t = np.arange(0, 2.0, 0.005)
    volts = np.where(t >= 0.5, 6.0, 0.0)
    data = MechanismData("m", "simple", "rad", t, volts, np.zeros_like(t), np.zeros_like(t))
    model = MechanismModel(kind="simple", kS=0.5, kV=2.0, kA=0.05)
    v = simulate_velocity(model, data, 0, t.size, 0.0)
    assert v[-1] == pytest.approx((6.0 - 0.5) / 2.0, rel=1e-3)
    assert np.all(v[t < 0.505] == 0.0)  # friction holds it until the voltage arrives
    late = simulate_velocity(MechanismModel(kind="simple", kS=0.5, kV=2.0, kA=0.05, delay_s=0.04), data, 0, t.size, 0.0)
    assert np.all(late[t < 0.545] == 0.0) and late[t > 0.56][0] > 0.0


def test_a_current_limit_releases_within_a_row_when_the_back_emf_catches_up():
    """An elevator's kA/kV (3.9 ms) is a fifth of a 20 ms row: capped for the whole row it overshot."""
    kV, kA, kG, limit_v = 9.1, 0.035, 0.345, 0.49
    t = np.arange(15) * 0.02
    volts = np.where(t >= 0.1, 3.0, kG)
    data = MechanismData("m", "elevator", "m", t, volts, np.zeros_like(t), np.zeros_like(t))
    model = MechanismModel(kind="elevator", kV=kV, kA=kA, kG=kG, limit_v=limit_v)
    v = simulate_velocity(model, data, 0, t.size, 0.0)
    fine_dt, v_ref, reference = 1e-5, 0.0, [0.0]
    for u in volts[:-1]:
        for _ in range(2000):
            v_ref += fine_dt * (min(max(u - kV * v_ref, -limit_v), limit_v) - kG) / kA
        reference.append(v_ref)
    assert np.max(np.abs(v - np.asarray(reference))) < 0.01 * max(reference)


def test_mechanism_data_refuses_nan_with_the_row():
    t = np.arange(5) * 0.01
    with pytest.raises(ValueError, match="MechanismData.velocity: row 2 is nan"):
        MechanismData("m", "simple", "m", t, t, t, np.array([0, 1, np.nan, 1, 0.0]))


def test_two_effects_the_data_cannot_tell_apart_are_not_chosen_between():
    """Always moving one way, a friction and a constant load look the same: refuse, and say what to run."""
    plant = cases.Plant("simple", kS=0.0, kV=2.0, kA=0.1)
    command = cases.sine_voltage(2.5, 2.0, bias_v=5.5)
    sim = cases.run_plant(plant, 12.0, 0.01, command, np.random.default_rng(1), 0.005)
    real = cases.run_plant(cases._replace(plant, kS=0.4), 12.0, 0.01, command, np.random.default_rng(2), 0.005)
    result = analyse(cases._data("real", "simple", "m", real, False),
                     identify_baseline(cases._data("sim", "simple", "m", sim, False)))
    assert result.findings == ()
    assert len(result.indistinguishable) == 1
    pair = result.indistinguishable[0]
    assert set(pair.effects) == {"coulomb_friction", "gravity"}
    assert "both ways" in pair.experiment
    assert "cannot be told apart" in result.verdict and "both ways" in result.verdict
    doc = to_json(result)
    assert doc["findings"] == [] and doc["indistinguishable"][0]["experiment"] == pair.experiment
    assert result.improvement > 0.5  # the stand-in still corrects the simulation


def test_a_baseline_given_directly_is_compared_not_refitted():
    model = MechanismModel(kind="simple", kS=0.0, kV=2.0, kA=0.1)
    plant = cases.Plant("simple", kS=0.0, kV=2.0, kA=0.1)
    real = cases.run_plant(plant, 10.0, 0.01, cases.sysid_like(6.0, 6.0, 1.0, 2.5), np.random.default_rng(4), 0.005)
    result = analyse(cases._data("real", "simple", "m", real, False), BaselineFit(model, "given"))
    assert result.findings == () and result.baseline is model
    assert math.isfinite(result.baseline_heldout_rmse)


def test_the_finder_imports_no_networktables_logging_or_adapter():
    code = (
        "import sys; import physics_core.mismatch.analysis, physics_core.mismatch.signature, "
        "physics_core.mismatch.selector, physics_core.mismatch.baseline; "
        "bad = [m for m in sys.modules if m == 'ntcore' or m == 'structlog' or m.startswith('physics_core.adapters') "
        "or m.startswith('physics_core.tools')]; print(','.join(bad)); sys.exit(1 if bad else 0)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def _stepped_recording(delay_s: float, inertia_scale: float, seed: int) -> MechanismData:
    """Seeded flywheel launches (steps from rest, 5 ms rows) through a model with ``delay_s``."""
    dt = 0.005
    rows = 400
    segments, times, volts = [], [], []
    for i, level in enumerate((6.0, -5.0, 7.0, -6.5, 5.5, -7.0)):
        v = np.zeros(rows)
        v[20:] = level
        segments.append((f"launch {i}", i * rows, (i + 1) * rows))
        times.append(i * 10.0 + np.arange(rows) * dt)
        volts.append(v)
    t, u = np.concatenate(times), np.concatenate(volts)
    shell = MechanismData("Flywheel", "flywheel", "rad", t, u, np.zeros_like(t), np.zeros_like(t), segments=tuple(segments))
    plant = MechanismModel(kind="flywheel", kS=0.1, kV=0.2, kA=0.01, delay_s=delay_s, inertia_scale=inertia_scale)
    vel = np.concatenate([simulate_velocity(plant, shell, s, e, 0.0) for _, s, e in segments])
    vel = vel + np.random.default_rng(seed).normal(0.0, 0.02, vel.shape)
    return MechanismData("Flywheel", "flywheel", "rad", t, u, np.cumsum(vel) * dt, vel, segments=tuple(segments))


def test_a_delay_moves_the_onset_of_step_responses_and_inertia_does_not():
    from physics_core.mismatch.effects import Latency, onset_lags, step_events
    from physics_core.mismatch.simulate import prepare

    model = MechanismModel(kind="flywheel", kS=0.1, kV=0.2, kA=0.01)
    for scale in (1.0, 2.5):
        prep = prepare(_stepped_recording(0.03, scale, seed=3))
        steps = step_events(prep)
        assert steps.size == 6
        assert float(np.median(onset_lags(prep, model, steps))) == pytest.approx(0.03, abs=0.004)
        delayed = Latency().apply(model, {"delay_s": 0.03})
        assert abs(float(np.median(onset_lags(prep, delayed, steps)))) < 0.004
        assert Latency().fit(prep, model)["delay_s"] == pytest.approx(0.03, abs=0.004)
        assert Latency().evidence(prep, model, delayed) > 4.0
    # Without a delay, the onsets are on time whatever the inertia: no timing evidence to name one.
    prep = prepare(_stepped_recording(0.0, 2.5, seed=4))
    assert abs(float(np.median(onset_lags(prep, model, step_events(prep))))) < 0.004


def test_inertia_alone_is_not_named_latency_on_step_responses():
    prep_data = _stepped_recording(0.0, 2.0, seed=5)
    base = BaselineFit(MechanismModel(kind="flywheel", kS=0.1, kV=0.2, kA=0.01), "given")
    result = analyse(prep_data, base)
    assert [f.effect for f in result.findings] == ["inertia"], result.verdict
