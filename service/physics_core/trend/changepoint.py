"""Did a figure change across an event's recordings? A step or a drift larger than its uncertainty explains.

Each recording gives the figure ``y_i`` with its 1-sigma uncertainty ``s_i`` (weights ``1/s_i^2``).
Three weighted least-squares models of the sequence are compared by their chi-square:

* **none**: one value throughout (the weighted mean);
* **step** at position ``k``: one value before recording ``k``, another from it on, for every ``k``
  leaving at least ``MINIMUM_SIDE`` recordings each side;
* **drift**: a straight line in the recording's position in the sequence.

The statistic is the chi-square the better alternative removes, ``chi2_none - chi2_alt``, which is
chi-square with one degree of freedom when nothing changed. When the recordings scatter about the
alternative more than their uncertainties say (``chi2_alt`` above its degrees of freedom: the
per-recording sigmas are too small, or the driving differs from match to match), every sigma is
scaled up by that ratio first (the Birge ratio), never down, so a sequence noisier than its error
bars is not a change. The step's p-value is multiplied by the number of positions tried
(Bonferroni), so searching for where the step is does not make a step out of noise; the step and the
drift each get half of ``alpha``. A pair of recordings is never compared on its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = ["ALPHA", "MINIMUM_RECORDINGS", "MINIMUM_SIDE", "Change", "find_change"]

#: Family-wise false-alarm rate of one figure's test (the step and the drift share it).
ALPHA = 0.001
#: Fewer recordings than this are never tested.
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


def _weighted_mean(y: np.ndarray, w: np.ndarray) -> tuple[float, float, float]:
    """(mean, chi-square about it, total weight)."""
    total = float(w.sum())
    mean = float(w @ y) / total
    r = y - mean
    return mean, float(w @ (r * r)), total


def _best_step(y: np.ndarray, w: np.ndarray) -> tuple[int, float]:
    """(first index after the step, chi-square) of the best single step, by cumulative sums."""
    n = y.size
    cw, cwy, cwyy = np.cumsum(w), np.cumsum(w * y), np.cumsum(w * y * y)
    ks = np.arange(MINIMUM_SIDE, n - MINIMUM_SIDE + 1)
    left_w, left_wy, left_wyy = cw[ks - 1], cwy[ks - 1], cwyy[ks - 1]
    right_w, right_wy, right_wyy = cw[-1] - left_w, cwy[-1] - left_wy, cwyy[-1] - left_wyy
    chi2 = (left_wyy - left_wy**2 / left_w) + (right_wyy - right_wy**2 / right_w)
    best = int(np.argmin(chi2))
    return int(ks[best]), float(max(0.0, chi2[best]))


def _drift(y: np.ndarray, w: np.ndarray) -> tuple[float, float, float, float]:
    """(intercept, slope per recording, chi-square, slope's variance) of the weighted line."""
    x = np.arange(y.size, dtype=float)
    design = np.column_stack([np.ones_like(x), x])
    normal = design.T @ (design * w[:, None])
    cov = np.linalg.inv(normal)
    theta = cov @ (design.T @ (w * y))
    r = y - design @ theta
    return float(theta[0]), float(theta[1]), float(w @ (r * r)), float(cov[1, 1])


def find_change(values: Sequence[float], sigmas: Sequence[float], alpha: float = ALPHA) -> Change | None:
    """The step or drift in ``values`` (one per recording, in order) that their ``sigmas`` cannot
    explain at false-alarm rate ``alpha``, or ``None``. Non-finite values or sigmas are an error:
    the caller leaves out the recordings with no figure."""
    y = np.asarray(values, dtype=float)
    s = np.asarray(sigmas, dtype=float)
    if y.shape != s.shape or y.ndim != 1:
        raise ValueError(f"find_change: values and sigmas must be 1-D and alike, got {y.shape} and {s.shape}")
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(s)) and np.all(s > 0.0)):
        raise ValueError("find_change: every value must be finite and every sigma finite and positive")
    n = y.size
    if n < MINIMUM_RECORDINGS:
        return None
    w = 1.0 / (s * s)
    _, chi2_none, _ = _weighted_mean(y, w)
    k, chi2_step = _best_step(y, w)
    intercept, slope, chi2_drift, slope_var = _drift(y, w)
    positions = n - 2 * MINIMUM_SIDE + 1
    candidates = []
    # the step: two means and a position; the drift: two coefficients
    for kind, chi2_alt, dof, trials in (("step", chi2_step, n - 3, positions), ("drift", chi2_drift, n - 2, 1)):
        scale2 = max(1.0, chi2_alt / max(1, dof))
        stat = (chi2_none - chi2_alt) / scale2
        p = min(1.0, trials * _chi2_sf_1(stat))
        candidates.append((p, kind, scale2))
    p, kind, scale2 = min(candidates)
    if p > alpha / 2.0:
        return None
    scale = math.sqrt(scale2)
    if kind == "step":
        before, _, w_before = _weighted_mean(y[:k], w[:k])
        after, _, w_after = _weighted_mean(y[k:], w[k:])
        sigma = scale * math.sqrt(1.0 / w_before + 1.0 / w_after)
        return Change("step", k, before, after, after - before, sigma, p, scale)
    first, last = intercept, intercept + slope * (n - 1)
    return Change("drift", 0, first, last, last - first, scale * math.sqrt(slope_var) * (n - 1), p, scale)
