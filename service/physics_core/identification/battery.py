"""Battery internal resistance from normal driving: ``V_bus = V_oc - I R`` by recursive least squares.

Every brownout prediction rests on R and nobody measures it. The fit needs the load to vary: with a
steady current V_oc and R explain the same reading, so ``recommendation()`` stays ``None`` until
the covariance has converged **and** the current has spanned at least ``minimum_current_spread_a``.
A battery under a perfectly steady load reports nothing, for ever, and that is correct.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from physics_core.core.numerics import java_format
from physics_core.identification.rls import RecursiveLeastSquares

__all__ = ["BatteryRecommendation", "BatteryResistanceIdentifier"]

_SEED = (12.6, 0.020)
_INITIAL_COVARIANCE = 100.0
_CONVERGENCE_THRESHOLD = 0.05
_WORSE_THAN_FACTOR = 1.25


@dataclass(frozen=True, slots=True)
class BatteryRecommendation:
    open_circuit_v: float
    resistance_ohm: float
    resistance_sigma_ohm: float
    sample_count: int
    current_spread_a: float

    def describe(self) -> str:
        return (
            f"battery measured after {self.sample_count} samples over "
            f"{java_format(self.current_spread_a, 0)} A of load variation: "
            f"R={java_format(self.resistance_ohm, 4)} ohm (+/-{java_format(self.resistance_sigma_ohm, 4)}), "
            f"open-circuit {java_format(self.open_circuit_v, 2)} V"
        )

    def is_worse_than(self, assumed_resistance_ohm: float) -> bool:
        """True when the measured R is more than 25% above the value you assumed."""
        return self.resistance_ohm > _WORSE_THAN_FACTOR * assumed_resistance_ohm


class BatteryResistanceIdentifier:
    """Fits open-circuit volts and internal resistance from (bus volts, total amps) samples."""

    def __init__(self, forgetting_factor: float = 0.9995, minimum_current_spread_a: float = 5.0) -> None:
        self._rls = RecursiveLeastSquares(2, forgetting_factor, _INITIAL_COVARIANCE, _CONVERGENCE_THRESHOLD)
        self._rls.seed(_SEED)
        self._minimum_spread_a = float(minimum_current_spread_a)
        self._min_current_a = math.inf
        self._max_current_a = -math.inf
        #: (readings taken, the recommendation then): the telemetry asks for it, and describe()
        #: again, every frame; it changes only with a reading or a reset
        self._readings = 0
        self._recommendation: tuple[int, BatteryRecommendation | None] | None = None

    def add_sample(self, bus_voltage_v: float, total_current_a: float) -> None:
        """One reading; a non-finite voltage or current is ignored entirely."""
        if not (math.isfinite(bus_voltage_v) and math.isfinite(total_current_a)):
            return
        self._readings += 1  # the spread may move even when the fit skips the reading
        self._min_current_a = min(self._min_current_a, total_current_a)
        self._max_current_a = max(self._max_current_a, total_current_a)
        self._rls.add((1.0, -total_current_a), bus_voltage_v)

    def open_circuit_v(self) -> float:
        return self._rls.parameter(0)

    def resistance_ohm(self) -> float:
        return self._rls.parameter(1)

    @property
    def sample_count(self) -> int:
        return self._rls.sample_count

    def current_spread_a(self) -> float:
        if self._max_current_a > self._min_current_a:
            return self._max_current_a - self._min_current_a
        return 0.0

    def is_converged(self) -> bool:
        return self._rls.is_converged() and self.current_spread_a() >= self._minimum_spread_a

    def predicted_voltage_at(self, current_a: float) -> float:
        return self.open_circuit_v() - self.resistance_ohm() * current_a

    def fit(self) -> RecursiveLeastSquares:
        return self._rls

    def recommendation(self) -> BatteryRecommendation | None:
        cached = self._recommendation
        if cached is None or cached[0] != self._readings:
            cached = self._recommendation = (self._readings, self._recommend())
        return cached[1]

    def _recommend(self) -> BatteryRecommendation | None:
        if not self.is_converged():
            return None
        return BatteryRecommendation(
            open_circuit_v=self.open_circuit_v(),
            resistance_ohm=self.resistance_ohm(),
            resistance_sigma_ohm=self._rls.uncertainty(1),
            sample_count=self.sample_count,
            current_spread_a=self.current_spread_a(),
        )

    def describe(self) -> str:
        rec = self.recommendation()
        if rec is not None:
            return rec.describe()
        return (
            f"battery: not pinned down yet after {self.sample_count} samples over "
            f"{java_format(self.current_spread_a(), 0)} A of load variation "
            f"(needs {java_format(self._minimum_spread_a, 0)} A and a settled fit)"
        )

    def reset(self) -> None:
        """Forget everything and start again from the seed (12.6 V, 0.020 ohm)."""
        self._rls.reset()
        self._rls.seed(_SEED)
        self._min_current_a = math.inf
        self._max_current_a = -math.inf
        self._recommendation = None
