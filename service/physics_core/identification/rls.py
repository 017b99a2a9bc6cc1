"""Recursive least squares: the batch fit of ``y = theta . x``, one sample at a time.

Each ``add`` costs O(n^2) for n parameters and the state is theta plus an n x n covariance, no
matter how many samples have gone in: constant time and constant memory. With forgetting factor
1 the result after N samples is exactly the batch least-squares solution of

    minimise  sum_i (y_i - theta . x_i)^2  +  (theta - theta_0)^T P0^-1 (theta - theta_0)

so with a wide prior (large ``initial_covariance``) it equals plain ordinary least squares over the
same rows (``tests/identification/test_rls.py`` checks both to 1e-9 and, on a real SysId recording,
1e-6). With a forgetting factor below 1, sample i carries weight lambda^(N-i) and the fit follows a
parameter that drifts. Pure Python floats: n is 2 to 5 here, and a numpy call per sample would cost
more than the arithmetic.
"""

from __future__ import annotations

import math
from operator import mul
from typing import Sequence

__all__ = ["RecursiveLeastSquares", "MINIMUM_SAMPLES_FOR_CONVERGENCE"]

#: The reference's hard-coded floor on the sample count before a fit may call itself converged.
MINIMUM_SAMPLES_FOR_CONVERGENCE = 50
_DENOMINATOR_FLOOR = 1e-12


class RecursiveLeastSquares:
    """Online least squares for ``y = theta . x`` with an optional forgetting factor.

    ``forgetting_factor`` in (0, 1] (1 = never forget); ``initial_covariance`` > 0 is the prior
    variance of each parameter (P0 = that times I); ``convergence_threshold`` is compared with the
    mean per-parameter variance (trace(P) / n).
    """

    __slots__ = (
        "_n",
        "_lambda",
        "_p0",
        "_threshold",
        "_theta",
        "_p",
        "_count",
        "_last_residual",
    )

    def __init__(
        self,
        parameter_count: int,
        forgetting_factor: float = 1.0,
        initial_covariance: float = 1000.0,
        convergence_threshold: float = 0.01,
    ) -> None:
        if not isinstance(parameter_count, int) or parameter_count < 1:
            raise ValueError(f"RecursiveLeastSquares.parameter_count: must be at least 1, got {parameter_count!r}")
        if not (0.0 < forgetting_factor <= 1.0):
            raise ValueError(
                f"RecursiveLeastSquares.forgetting_factor: must be in (0, 1], got {forgetting_factor!r}"
            )
        if not (initial_covariance > 0.0) or math.isinf(initial_covariance):
            raise ValueError(
                "RecursiveLeastSquares.initial_covariance: must be a positive, finite variance, "
                f"got {initial_covariance!r}"
            )
        self._n = parameter_count
        self._lambda = float(forgetting_factor)
        self._p0 = float(initial_covariance)
        self._threshold = float(convergence_threshold)
        self._theta = [0.0] * parameter_count
        self._p = self._identity_times(self._p0)
        self._count = 0
        self._last_residual = 0.0

    @classmethod
    def for_constant(cls, parameter_count: int) -> RecursiveLeastSquares:
        """Parameters that do not change: never forget (lambda 1, P0 1000, threshold 0.01)."""
        return cls(parameter_count, 1.0, 1000.0, 0.01)

    @classmethod
    def for_drifting(cls, parameter_count: int) -> RecursiveLeastSquares:
        """Parameters that drift: a memory of about 1000 samples (lambda 0.999, P0 1000, 0.05)."""
        return cls(parameter_count, 0.999, 1000.0, 0.05)

    def _identity_times(self, value: float) -> list[list[float]]:
        return [[value if i == j else 0.0 for j in range(self._n)] for i in range(self._n)]

    def _check_length(self, values: Sequence[float], what: str) -> None:
        if values is None or len(values) != self._n:
            got = "None" if values is None else f"{len(values)} values"
            raise ValueError(f"RecursiveLeastSquares.{what}: expected {self._n} values, got {got}")

    def add(self, regressors: Sequence[float], measurement: float) -> float:
        """Fold in one sample; returns the a-priori residual ``y - theta . x``.

        A sample with a non-finite regressor or measurement, or one that carries no information
        (``lambda + x'Px`` not above 1e-12), is skipped: nothing changes and the previous residual
        is returned. (The reference lets a NaN measurement poison theta; this port does not.)
        """
        n = self._n
        if regressors is None or len(regressors) != n:
            self._check_length(regressors, "add")
        if n == 2:
            return self._add_pair(float(regressors[0]), float(regressors[1]), float(measurement))
        x = list(map(float, regressors))
        y = float(measurement)
        # One sum catches any NaN or infinity (inf - inf is NaN too).
        if not math.isfinite(y + sum(x)):
            return self._last_residual
        p = self._p
        px = [sum(map(mul, row, x)) for row in p]
        denominator = self._lambda + sum(map(mul, x, px))
        if not (denominator > _DENOMINATOR_FLOOR) or math.isinf(denominator):
            return self._last_residual
        residual = y - sum(map(mul, self._theta, x))
        scale = residual / denominator
        new_theta = [t + v * scale for t, v in zip(self._theta, px)]
        inv_denominator = 1.0 / denominator
        # px_i * px_j is px_j * px_i exactly, so P stays exactly symmetric. Dividing by a lambda
        # of 1 changes nothing, so that pass is skipped.
        new_p = [
            [pij - pxi * pxj * inv_denominator for pij, pxj in zip(row, px)]
            for row, pxi in zip(p, px)
        ]
        if self._lambda != 1.0:
            inv_lambda = 1.0 / self._lambda
            new_p = [[pij * inv_lambda for pij in row] for row in new_p]
        if not math.isfinite(sum(new_theta) + sum(map(sum, new_p))):
            return self._last_residual
        self._theta = new_theta
        self._p = new_p
        self._last_residual = residual
        self._count += 1
        return residual

    def _add_pair(self, x0: float, x1: float, y: float) -> float:
        """``add`` for two parameters (the battery's fit, every frame) written out on plain
        floats: the same operations in the same order as the general case, so the same floats,
        at a quarter of the cost of its list comprehensions."""
        if not math.isfinite(y + (x0 + x1)):
            return self._last_residual
        (p00, p01), (_, p11) = self._p  # P is exactly symmetric
        px0 = p00 * x0 + p01 * x1
        px1 = p01 * x0 + p11 * x1
        denominator = self._lambda + (x0 * px0 + x1 * px1)
        if not (denominator > _DENOMINATOR_FLOOR) or math.isinf(denominator):
            return self._last_residual
        t0, t1 = self._theta
        residual = y - (t0 * x0 + t1 * x1)
        scale = residual / denominator
        inv_denominator = 1.0 / denominator
        n00 = p00 - px0 * px0 * inv_denominator
        n01 = p01 - px0 * px1 * inv_denominator
        n11 = p11 - px1 * px1 * inv_denominator
        if self._lambda != 1.0:
            inv_lambda = 1.0 / self._lambda
            n00, n01, n11 = n00 * inv_lambda, n01 * inv_lambda, n11 * inv_lambda
        t0 += px0 * scale
        t1 += px1 * scale
        if not math.isfinite(t0 + t1 + (n00 + n01 + n01 + n11)):
            return self._last_residual
        self._theta = [t0, t1]
        self._p = [[n00, n01], [n01, n11]]
        self._last_residual = residual
        self._count += 1
        return residual

    def predict(self, regressors: Sequence[float]) -> float:
        if regressors is None or len(regressors) != self._n:
            self._check_length(regressors, "predict")
        return sum(map(mul, self._theta, map(float, regressors)))

    def parameters(self) -> tuple[float, ...]:
        return tuple(self._theta)

    def parameter(self, index: int) -> float:
        return self._theta[index]

    def covariance(self) -> tuple[tuple[float, ...], ...]:
        return tuple(tuple(row) for row in self._p)

    def quadratic_form(self, vector: Sequence[float]) -> float:
        """``v' P v`` (the variance of ``v . theta`` up to the noise scale). Zero entries of ``v``
        are skipped: the other terms are summed in the same order as the full double sum, so
        it is the same float at a fraction of the n^2 products (a gain's gradient has two or
        three non-zero entries)."""
        self._check_length(vector, "quadratic_form")
        p = self._p
        nonzero = [(i, float(v)) for i, v in enumerate(vector) if v != 0.0]
        return sum(vi * p[i][j] * vj for i, vi in nonzero for j, vj in nonzero)

    def uncertainty(self, index: int) -> float:
        """sqrt(P_ii): a relative scale (it is not calibrated to the noise level)."""
        return math.sqrt(max(0.0, self._p[index][index]))

    def covariance_trace(self) -> float:
        return sum(self._p[i][i] for i in range(self._n))

    def mean_parameter_variance(self) -> float:
        return self.covariance_trace() / self._n

    @property
    def last_residual(self) -> float:
        return self._last_residual

    @property
    def sample_count(self) -> int:
        return self._count

    @property
    def parameter_count(self) -> int:
        return self._n

    @property
    def forgetting_factor(self) -> float:
        return self._lambda

    @property
    def initial_covariance(self) -> float:
        return self._p0

    @property
    def convergence_threshold(self) -> float:
        return self._threshold

    def is_converged(self) -> bool:
        """At least 50 samples and a mean parameter variance below the threshold.

        An unexcited direction keeps its prior variance for ever, so a single operating point
        never converges however long it runs.
        """
        return (
            self._count >= MINIMUM_SAMPLES_FOR_CONVERGENCE
            and self.mean_parameter_variance() < self._threshold
        )

    def reset(self) -> None:
        """Back to theta = 0, P = P0 I, no samples (a seed is lost)."""
        self._theta = [0.0] * self._n
        self._p = self._identity_times(self._p0)
        self._count = 0
        self._last_residual = 0.0

    def seed(self, values: Sequence[float]) -> None:
        """Start theta from known values; the covariance and the count are left as they are."""
        self._check_length(values, "seed")
        seeded = [float(v) for v in values]
        if not all(math.isfinite(v) for v in seeded):
            raise ValueError(f"RecursiveLeastSquares.seed: values must be finite, got {tuple(values)!r}")
        self._theta = seeded
