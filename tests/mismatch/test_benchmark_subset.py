"""A fast subset of the concealed-effect benchmark: one case per concealment and kind, plus controls.

The full benchmark and its figures are ``python bench/mismatch_score.py``.
"""

from __future__ import annotations

import pytest

from physics_core.mismatch.analysis import analyse
from physics_core.mismatch.baseline import identify_baseline

from ._cases import cases

SUBSET = (
    "drive_coulomb_closed_loop",  # hidden by closed-loop control
    "flywheel_current_limit_spinup",  # a small fraction of the run
    "elevator_friction_noise",  # buried in noise
    "arm_latency_and_friction",  # mixed with a second effect
    "elevator_backlash",  # only at reversals, fitted on the re-simulated velocity
    "control_drive_closed_loop",
    "control_elevator",
)


@pytest.fixture(scope="module")
def generated():
    return {case.name: case for case in cases.build_cases(names=SUBSET)}


@pytest.mark.parametrize("name", [n for n in SUBSET if not n.startswith("control")])
def test_names_exactly_the_missing_effects_and_fits_them(generated, name):
    case = generated[name]
    result = analyse(case.real, identify_baseline(case.sim))
    assert {f.effect for f in result.findings} == set(case.truth), result.verdict
    assert not result.indistinguishable
    for finding in result.findings:
        for key, true_value in case.truth[finding.effect].items():
            assert finding.parameters[key] == pytest.approx(true_value, rel=0.15), (finding.effect, key)
    assert result.improvement >= 0.5
    assert result.corrected_heldout_rmse < result.baseline_heldout_rmse


@pytest.mark.parametrize("name", [n for n in SUBSET if n.startswith("control")])
def test_controls_have_nothing_missing(generated, name):
    case = generated[name]
    result = analyse(case.real, identify_baseline(case.sim))
    assert result.findings == ()
    assert result.indistinguishable == ()
    assert result.verdict.startswith("nothing material")
