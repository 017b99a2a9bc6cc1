"""Is a model residual noise or bias? Bias is called only when it beats a tolerance and its own error.

A residual that swings both ways and averages to zero is a noisy sensor on a correct model; one
that sits to one side is a wrong model. ``ModelResidualMonitor`` keeps Welford's running mean and
variance over every sample plus an exponential moving average of the recent ones, and calls bias
when the recent mean is beyond the tolerance **and** beyond ``significance`` standard errors of the
long-run mean, so a 12 cm offset buried in 40 cm of scatter is still caught once enough samples
are in.
"""

from __future__ import annotations

import math

from physics_core.core.numerics import Ema, java_format

__all__ = ["MAX_RESIDUAL", "ModelResidualMonitor"]

#: A residual beyond this magnitude (in any unit) is a broken reading, not a residual: it is
#: ignored like a non-finite one, so the running sums cannot overflow to infinity.
MAX_RESIDUAL = 1e12


class ModelResidualMonitor:
    """One named residual (measured minus modelled), in whatever unit it carries."""

    def __init__(
        self,
        name: str,
        tolerance: float,
        significance: float = 3.0,
        minimum_samples: int = 30,
        smoothing: float = 0.05,
    ) -> None:
        if not (tolerance > 0.0) or math.isinf(tolerance):
            raise ValueError(f"ModelResidualMonitor({name}).tolerance: must be a positive number, got {tolerance!r}")
        if minimum_samples < 2:
            raise ValueError(
                f"ModelResidualMonitor({name}).minimum_samples: must be at least 2, got {minimum_samples!r}"
            )
        self._name = name
        self._tolerance = float(tolerance)
        self._significance = float(significance)
        self._minimum_samples = int(minimum_samples)
        self._recent = Ema(smoothing)
        self._count = 0
        self._mean = 0.0
        self._m2 = 0.0
        self._last = 0.0

    @property
    def name(self) -> str:
        return self._name

    @property
    def tolerance(self) -> float:
        return self._tolerance

    def record(self, residual: float) -> float:
        """Add one residual; returns the recent mean. A non-finite residual, or one beyond
        ``MAX_RESIDUAL``, is ignored."""
        if not math.isfinite(residual) or abs(residual) > MAX_RESIDUAL:
            return self._recent.value
        self._last = residual
        self._count += 1
        delta = residual - self._mean
        self._mean += delta / self._count
        self._m2 += delta * (residual - self._mean)
        return self._recent.update(residual)

    def mean(self) -> float:
        """The long-run mean over every sample."""
        return self._mean

    def recent_mean(self) -> float:
        return self._recent.value

    def last_value(self) -> float:
        return self._last

    @property
    def sample_count(self) -> int:
        return self._count

    def standard_deviation(self) -> float:
        return math.sqrt(self._m2 / (self._count - 1)) if self._count >= 2 else 0.0

    def standard_error(self) -> float:
        return self.standard_deviation() / math.sqrt(self._count) if self._count >= 2 else math.inf

    def is_biased(self) -> bool:
        recent = abs(self._recent.value)
        return (
            self._count >= self._minimum_samples
            and recent > self._tolerance
            and recent > self._significance * self.standard_error()
        )

    def normalized_bias(self) -> float:
        """|recent mean| / tolerance, whether or not it is called a bias."""
        return abs(self._recent.value) / self._tolerance

    def bias_direction(self) -> int:
        if not self.is_biased():
            return 0
        return 1 if self._recent.value > 0 else -1

    def reset(self) -> None:
        self._recent.reset()
        self._count = 0
        self._mean = 0.0
        self._m2 = 0.0
        self._last = 0.0

    def describe(self) -> str:
        if self._count < self._minimum_samples:
            return f"{self._name}: only {self._count} samples, no verdict yet"
        recent = self._recent.value
        noise = java_format(self.standard_deviation(), 4)
        if not self.is_biased():
            return f"{self._name}: unbiased (mean {_signed(recent)}, noise {noise})"
        return f"{self._name}: {_signed(recent)} bias ({java_format(self.normalized_bias(), 1)}x tolerance, noise {noise})"


def _signed(value: float) -> str:
    text = java_format(value, 4)
    return text if text.startswith("-") else "+" + text
