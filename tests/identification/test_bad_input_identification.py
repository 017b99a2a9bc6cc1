"""Bad input never crashes, never poisons state, never becomes NaN: fuzzed with hypothesis."""

from __future__ import annotations

import json
import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from physics_core.adapters.recordings.mechanism_log import RecordingError, load_mechanism_recording
from physics_core.identification.battery import BatteryResistanceIdentifier
from physics_core.identification.feedforward import FeedforwardIdentifier
from physics_core.identification.rls import RecursiveLeastSquares

anything = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e6, max_value=1e6),
)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(anything, anything, anything), min_size=1, max_size=60))
def test_rls_parameters_stay_finite_whatever_it_is_fed(rows):
    rls = RecursiveLeastSquares(2, 0.99, 100.0, 0.01)
    for a, b, y in rows:
        rls.add((a, b), y)
        assert all(math.isfinite(v) for v in rls.parameters())
        assert math.isfinite(rls.covariance_trace())


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(anything, anything, anything, anything), min_size=1, max_size=60))
def test_identifiers_never_raise_and_stay_finite(rows):
    ff = FeedforwardIdentifier.arm("Arm")
    battery = BatteryResistanceIdentifier()
    for volts, v, a, angle in rows:
        ff.add_sample(volts, v, a, angle)
        battery.add_sample(volts, a)
    assert all(math.isfinite(g) for g in (ff.kS(), ff.kV(), ff.kA(), ff.kG()))
    assert math.isfinite(battery.resistance_ohm()) and math.isfinite(battery.open_circuit_v())
    assert "nan" not in ff.describe().lower() and "nan" not in battery.describe().lower()


json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.floats(allow_nan=False), st.integers(), st.text(max_size=5)),
    lambda children: st.one_of(st.lists(children, max_size=6), st.dictionaries(st.text(max_size=12), children, max_size=4)),
    max_leaves=30,
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.dictionaries(st.sampled_from(["fast-forward", "slow-forward", "test", "units", "unitsPerRotation", "other"]), json_values, max_size=4))
def test_any_json_is_either_a_recording_or_a_one_line_recording_error(tmp_path, doc):
    path = tmp_path / "fuzz.json"
    path.write_text(json.dumps(doc))
    try:
        rec = load_mechanism_recording(path, side="left")
    except RecordingError as err:
        assert "\n" not in str(err) and str(path) in str(err)
    else:
        assert all(math.isfinite(v) for v in rec.velocity) and all(math.isfinite(v) for v in rec.position)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=200))
def test_any_bytes_are_either_a_recording_or_a_one_line_recording_error(tmp_path, blob):
    for name in ("fuzz.wpilog", "fuzz.csv"):
        path = tmp_path / name
        path.write_bytes(blob)
        try:
            load_mechanism_recording(path)
        except RecordingError as err:
            assert "\n" not in str(err)
