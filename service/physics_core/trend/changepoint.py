"""Did a figure change across an event's recordings? A step or a drift larger than its uncertainty explains.

Each recording gives the figure ``y_i`` with its 1-sigma uncertainty ``s_i`` (weights ``1/s_i^2``).
Three weighted least-squares models of the sequence are compared by their chi-square:

* **none**: one value throughout (the weighted mean);
* **step** at position ``k``: one value before recording ``k``, another from it on, for every ``k``
  leaving at least ``MINIMUM_SIDE`` recordings each side;
* **drift**: a straight line in the recording's position in the sequence.

Each model also has one level per kind of recording (``groups``: match driving, a pit test routine):
the figures a fit reads depend on how the robot was driven, so a test routine among matches is not
a change, and only a change shared by both kinds is tested.

The statistic is the chi-square the better alternative removes, ``chi2_none - chi2_alt``, which is
chi-square with one degree of freedom when nothing changed. When the recordings scatter about the
alternative more than their uncertainties say (``chi2_alt`` above its degrees of freedom: the
per-recording sigmas are too small, or the driving differs from match to match), every sigma is
scaled up by that ratio first (the Birge ratio), never down, so a sequence noisier than its error
bars is not a change. The step's p-value is multiplied by the number of positions tried
(Bonferroni), so searching for where the step is does not make a step out of noise; the step and the
drift each get half of ``alpha``.

With fewer than ``MINIMUM_RECORDINGS`` (two SysId files, a week apart) there is too little to measure
the scatter or a slope: only a step is tested, at every position with one recording on a side, with
the sigmas as they are (not scaled), so the verdict rests on the fits' own uncertainties.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = ["ALPHA", "MINIMUM_RECORDINGS", "MINIMUM_SIDE", "Change", "find_change"]

#: Family-wise false-alarm rate of one figure's test (the step and the drift share it).
ALPHA = 0.001
#: From this many recordings on, the drift is tested too and the sigmas are scaled by the scatter.
MINIMUM_RECORDINGS = 5
#: A step leaves at least this many recordings on each side.
MINIMUM_SIDE = 2


@dataclass(frozen=True)
class Change:
    """A change found in one figure's sequence.

    ``kind`` is ``"step"`` or ``"drift"``. For a step, ``index`` is the first recording after it,
    ``before``/``after`` the weighted means either side and ``size = after - before``. For a drift,
    ``index`` is 0, ``before``/``after`` the fitted line at the first and last recording and ``size``
    the change from first to last. ``size_sigma`` is the uncertainty of ``size`` (scaled as the test
    was); ``p_value`` is the corrected false-alarm probability (the confidence is ``1 - p_value``).
    """

    kind: str
    index: int
    before: float
    after: float
    size: float
    size_sigma: float
    p_value: float
    scale: float

    @property
    def confidence(self) -> float:
        return 1.0 - self.p_value


def _chi2_sf_1(x: float) -> float:
    """P(chi-square with one degree of freedom > x)."""
    return math.erfc(math.sqrt(max(0.0, x) / 2.0))


def _wls(design: np.ndarray, y: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(coefficients, their covariance for unit-scaled sigmas, chi-square) of a weighted fit."""
    root = np.sqrt(w)
    a = design * root[:, None]
    normal = a.T @ a
    cov = np.linalg.pinv(normal)
    theta = cov @ (a.T @ (y * root))
    r = (y - design @ theta) * root
    return theta, cov, float(r @ r)


def _group_columns(groups: np.ndarray) -> np.ndarray:
    """One indicator column per kind of recording (a constant when there is one kind)."""
    kinds = sorted(set(groups.tolist()))
    return np.column_stack([(groups == g).astype(float) for g in kinds])


def find_change(
    values: Sequence[float], sigmas: Sequence[float], alpha: float = ALPHA, groups: Sequence[int] | None = None
) -> Change | None:
    """The step or drift in ``values`` (one per recording, in order) that their ``sigmas`` cannot
    explain at false-alarm rate ``alpha``, or ``None``. Non-finite values or sigmas are an error:
    the caller leaves out the recordings with no figure.

    ``groups`` marks the kind of each recording (a match, a pit test routine): a figure may differ
    by a constant between kinds (the driving differs), so every model has one level per kind and
    only a change common to them is tested. ``before``/``after`` are then the most frequent kind's.
    """
    y = np.asarray(values, dtype=float)
    s = np.asarray(sigmas, dtype=float)
    if y.shape != s.shape or y.ndim != 1:
        raise ValueError(f"find_change: values and sigmas must be 1-D and alike, got {y.shape} and {s.shape}")
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(s)) and np.all(s > 0.0)):
        raise ValueError("find_change: every value must be finite and every sigma finite and positive")
    n = y.size
    if n < 2:
        return None
    g = np.zeros(n, dtype=int) if groups is None else np.asarray(groups, dtype=int)
    if g.shape != y.shape:
        raise ValueError(f"find_change: groups must have one entry per value, got {g.shape} for {y.shape}")
    short = n < MINIMUM_RECORDINGS
    side = 1 if short else MINIMUM_SIDE
    base = _group_columns(g)
    main = int(np.argmax(base.sum(axis=0)))
    levels = base.shape[1]
    w = 1.0 / (s * s)
    _, _, chi2_none = _wls(base, y, w)
    position = np.arange(n, dtype=float)
    best_step = None
    for k in range(side, n - side + 1):
        fit = _wls(np.column_stack([base, (position >= k).astype(float)]), y, w)
        if best_step is None or fit[2] < best_step[1][2]:
            best_step = (k, fit)
    k, (step_theta, step_cov, chi2_step) = best_step
    drift_theta, drift_cov, chi2_drift = _wls(np.column_stack([base, position]), y, w)
    positions = n - 2 * side + 1
    candidates = []
    # the step: the levels, its size and its position; the drift: the levels and a slope
    models = [("step", chi2_step, n - levels - 2, positions)]
    if not short:
        models.append(("drift", chi2_drift, n - levels - 1, 1))
    for kind, chi2_alt, dof, trials in models:
        # too few recordings to measure their scatter: the sigmas are taken as they are
        scale2 = 1.0 if short else max(1.0, chi2_alt / max(1, dof))
        stat = (chi2_none - chi2_alt) / scale2
        p = min(1.0, trials * _chi2_sf_1(stat))
        candidates.append((p, kind, scale2))
    p, kind, scale2 = min(candidates)
    if p > alpha / 2.0:
        return None
    scale = math.sqrt(scale2)
    if kind == "step":
        before = float(step_theta[main])
        size = float(step_theta[-1])
        return Change("step", k, before, before + size, size, scale * math.sqrt(float(step_cov[-1, -1])), p, scale)
    first = float(drift_theta[main])
    size = float(drift_theta[-1]) * (n - 1)
    sigma = scale * math.sqrt(float(drift_cov[-1, -1])) * (n - 1)
    return Change("drift", 0, first, first + size, size, sigma, p, scale)
