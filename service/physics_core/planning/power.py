"""Planning against the battery: ``V = V_oc - I R``, asked about the future rather than the present.

A brownout monitor watches the present and backs off (a reflex); ``PowerPredictor`` answers "can I
afford this?" before it is done (a plan). The open-circuit voltage is inferred from the present
reading, ``V_now + I_now R``, so the prediction follows the battery down over a match instead of
assuming it is always fresh. ``plan`` packs demands into waves in the order given: the priority you
chose is kept, never silently reordered.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from physics_core.core.numerics import java_format
from physics_core.errors import ConfigurationError

__all__ = ["PowerDemand", "PowerPlan", "PowerPredictor"]


@dataclass(frozen=True, slots=True)
class PowerDemand:
    """A named extra current draw (A) something wants to start."""

    name: str
    amps: float

    def __post_init__(self) -> None:
        if not (self.amps >= 0.0):
            raise ValueError(f"PowerDemand({self.name}).amps: must be >= 0 A, got {self.amps!r}")


@dataclass(frozen=True, slots=True)
class PowerPlan:
    """Demands grouped into waves that each fit the headroom; ``oversized`` never fit alone."""

    waves: tuple[tuple[PowerDemand, ...], ...]
    oversized: tuple[str, ...]
    headroom_a: float
    minimum_voltage_v: float

    def fits_in_one_wave(self) -> bool:
        return len(self.waves) <= 1 and not self.oversized

    def wave_count(self) -> int:
        return len(self.waves)

    def describe(self) -> str:
        if not self.waves:
            return "nothing to sequence"
        text = " then ".join(" + ".join(d.name for d in wave) for wave in self.waves)
        if self.oversized:
            verb = "exceeds" if len(self.oversized) == 1 else "exceed"
            text += (
                f"  ({', '.join(self.oversized)} {verb} the {java_format(self.headroom_a, 0)} A headroom alone)"
            )
        return text


class PowerPredictor:
    """Predicts the bus voltage under extra load from the present voltage (V) and current (A).

    ``present_voltage_v`` and ``present_current_a`` are read on every call (zero-argument
    callables); ``internal_resistance_ohm`` is the battery plus wiring; ``minimum_voltage_v`` is the
    floor to stay above (7.5 V leaves room over the roboRIO's 6.8 V brownout).
    """

    def __init__(
        self,
        present_current_a: Callable[[], float],
        present_voltage_v: Callable[[], float],
        internal_resistance_ohm: float = 0.020,
        minimum_voltage_v: float = 7.5,
    ) -> None:
        if present_current_a is None or present_voltage_v is None:
            raise ConfigurationError(
                "PowerPredictor: both the present current and the present voltage are required "
                "(pass zero-argument callables, e.g. the PDH total current and the battery voltage)"
            )
        if not (internal_resistance_ohm > 0.0) or math.isinf(internal_resistance_ohm):
            raise ConfigurationError(
                f"PowerPredictor.internal_resistance_ohm: must be > 0, got {internal_resistance_ohm!r}"
            )
        if not (minimum_voltage_v > 0.0) or math.isinf(minimum_voltage_v):
            raise ConfigurationError(f"PowerPredictor.minimum_voltage_v: must be > 0, got {minimum_voltage_v!r}")
        self._current = present_current_a
        self._voltage = present_voltage_v
        self._r_ohm = float(internal_resistance_ohm)
        self._floor_v = float(minimum_voltage_v)

    def present_current_a(self) -> float:
        return float(self._current())

    def present_voltage_v(self) -> float:
        return float(self._voltage())

    def internal_resistance_ohm(self) -> float:
        return self._r_ohm

    def minimum_voltage_v(self) -> float:
        return self._floor_v

    def open_circuit_v(self) -> float:
        """``V_now + I_now R``: inferred from the present load, so it sags with the battery."""
        return self.present_voltage_v() + self.present_current_a() * self._r_ohm

    def predicted_voltage_v(self, extra_current_a: float) -> float:
        """The bus voltage with ``extra_current_a`` more drawn: ``V_now - dI R``."""
        return self.open_circuit_v() - (self.present_current_a() + extra_current_a) * self._r_ohm

    def can_sustain(self, extra_current_a: float) -> bool:
        return self.predicted_voltage_v(extra_current_a) >= self._floor_v

    def headroom_a(self) -> float:
        """Extra current before the floor; negative when already below it (the amount to shed).

        Each present reading is taken once (the constraints ask every frame):
        ``(open_circuit_v() - floor) / R - present_current_a()`` on the same two numbers."""
        current_a = float(self._current())
        open_circuit_v = float(self._voltage()) + current_a * self._r_ohm
        return (open_circuit_v - self._floor_v) / self._r_ohm - current_a

    def plan(self, *demands: PowerDemand) -> PowerPlan:
        """Pack demands, in the order given, into waves that each fit today's headroom."""
        headroom = self.headroom_a()
        waves: list[tuple[PowerDemand, ...]] = []
        oversized: list[str] = []
        wave: list[PowerDemand] = []
        total = 0.0
        for demand in demands:
            if not (demand.amps <= headroom):
                if wave:
                    waves.append(tuple(wave))
                    wave, total = [], 0.0
                waves.append((demand,))
                oversized.append(demand.name)
                continue
            if total + demand.amps > headroom and wave:
                waves.append(tuple(wave))
                wave, total = [], 0.0
            wave.append(demand)
            total += demand.amps
        if wave:
            waves.append(tuple(wave))
        return PowerPlan(tuple(waves), tuple(oversized), headroom, self._floor_v)

    def describe(self) -> str:
        return (
            f"PowerPredictor[{java_format(self.present_voltage_v(), 1)} V at "
            f"{java_format(self.present_current_a(), 0)} A, open-circuit {java_format(self.open_circuit_v(), 2)} V, "
            f"{java_format(self.headroom_a(), 0)} A headroom to {java_format(self._floor_v, 1)} V]"
        )
