"""Windows come from the sustained residual, and the shared-condition sentence is true of them."""

from __future__ import annotations

import re

import numpy as np
import pytest

from physics_core.mismatch.analysis import analyse
from physics_core.mismatch.baseline import identify_baseline

from ._cases import cases


@pytest.fixture(scope="module")
def offset_results():
    names = ("arm_offset_sweeps", "arm_offset_closed_loop", "elevator_backlash")
    return {c.name: (c, analyse(c.real, identify_baseline(c.sim))) for c in cases.build_cases(names=names)}


def _rows(result, window) -> np.ndarray:
    return (result.time_s >= window.start_s) & (result.time_s <= window.end_s)


@pytest.mark.parametrize("name", ["arm_offset_sweeps", "arm_offset_closed_loop", "elevator_backlash"])
def test_the_shared_condition_is_true_of_the_windows_it_describes(offset_results, name):
    case, result = offset_results[name]
    assert result.windows, result.shared_condition
    words = [w.strip() for w in result.shared_condition.split(",")]
    for word in words:
        match = re.fullmatch(r"at position (\S+) to (\S+) \S+", word)
        if match:
            lo, hi = float(match.group(1)), float(match.group(2))
            for window in result.windows:
                p = case.real.position[_rows(result, window)]
                assert p.min() >= lo - 1e-3 * abs(lo) - 1e-9 and p.max() <= hi + 1e-3 * abs(hi) + 1e-9, (word, window)
        elif word not in ("no single shared condition",):
            # Each word the sentence shares is said of at least three quarters of the windows.
            said = sum(word in [c.strip() for c in w.condition.split(",")] for w in result.windows)
            assert said >= 0.75 * len(result.windows), (word, [w.condition for w in result.windows])


def test_a_steady_centre_of_mass_residual_gives_long_windows_not_step_edge_spikes(offset_results):
    _case, result = offset_results["arm_offset_sweeps"]
    lengths = [w.end_s - w.start_s for w in result.windows]
    # The offset pushes the same way for seconds at a time; a spike at a step edge lasts a few rows.
    assert max(lengths) >= 2.0 and np.median(lengths) >= 0.5, lengths
    t = result.time_s
    assert all(t[0] <= w.start_s <= w.end_s <= t[-1] for w in result.windows)
