"""First-order error propagation: how sure each limit is, and which measurement to improve.

Each measurement's 1-sigma error is independent, so they combine in quadrature. The answer is the
measurement guidance in numbers: friction alone sets the traction limit (mass cancels out of it),
the centre-of-mass height and the footprint set the tipping limit, and the binding limit takes the
error of whichever of the two binds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from physics_core.core.numerics import java_format
from physics_core.core.types import GRAVITY_MPS2
from physics_core.errors import ConfigurationError
from physics_core.models.robot import DrivetrainModel, RobotModel

__all__ = ["DominantSource", "ModelUncertainty", "REPORT_SPEED_MPS"]

#: The speed the report's stopping-distance row is computed for.
REPORT_SPEED_MPS = 4.0


class DominantSource(NamedTuple):
    """The measurement behind most of the binding limit's error, its share of the variance
    (0..1) and why."""

    measurement: str
    variance_share: float
    why: str


@dataclass(frozen=True, slots=True)
class ModelUncertainty:
    """1-sigma measurement errors on a RobotModel: mass (kg), CoM height (m), friction (-) and
    footprint (m, each of track and wheelbase)."""

    model: RobotModel
    mass_kg: float = 1.0
    com_height_m: float = 0.04
    friction_coefficient: float = 0.15
    footprint_m: float = 0.005

    def __post_init__(self) -> None:
        if self.model is None:
            raise ValueError("ModelUncertainty.model: a RobotModel is required, got None")
        for name in ("mass_kg", "com_height_m", "friction_coefficient", "footprint_m"):
            sigma = getattr(self, name)
            if sigma < 0.0:
                raise ConfigurationError(
                    f"ModelUncertainty.{name}: a 1-sigma error must be >= 0, got {sigma!r}"
                )

    @property
    def _drivetrain(self) -> DrivetrainModel:
        return DrivetrainModel(self.model)

    def traction_limit_sigma_mps2(self) -> float:
        """``sigma_mu * g``: nothing else enters the traction limit."""
        return self.friction_coefficient * GRAVITY_MPS2

    def _tipping_terms(self) -> tuple[float, float]:
        """The footprint and CoM-height contributions to the tipping limit's sigma, m/s^2."""
        tipping = self._drivetrain.max_tipping_acceleration_mps2()
        half_width = self.model.tipping_half_width_m
        footprint = tipping * (self.footprint_m / 2.0) / half_width
        height = tipping * self.com_height_m / self.model.com_height_m
        return footprint, height

    def tipping_limit_sigma_mps2(self) -> float:
        footprint, height = self._tipping_terms()
        return math.hypot(footprint, height)

    def safe_acceleration_sigma_mps2(self) -> float:
        """The sigma of whichever limit binds."""
        if self._drivetrain.is_tipping_limited():
            return self.tipping_limit_sigma_mps2()
        return self.traction_limit_sigma_mps2()

    def stopping_distance_sigma_m(self, speed_mps: float) -> float:
        """The stopping distance inherits the binding limit's relative error."""
        drivetrain = self._drivetrain
        limit = drivetrain.max_safe_acceleration_mps2()
        if not (limit > 0.0):
            return math.inf
        return drivetrain.stopping_distance_m(speed_mps) * self.safe_acceleration_sigma_mps2() / limit

    def traction_force_sigma_n(self) -> float:
        """``mu m g`` with the friction and mass errors in quadrature."""
        force = self._drivetrain.max_traction_force_n()
        return force * math.hypot(
            self.friction_coefficient / self.model.friction_coefficient,
            self.mass_kg / self.model.mass_kg,
        )

    def dominant_source(self) -> DominantSource:
        """Which measurement to improve first to tighten the binding limit."""
        if not self._drivetrain.is_tipping_limited():
            return DominantSource(
                "coefficient of friction",
                1.0,
                "the traction limit is mu*g and depends on nothing else",
            )
        footprint, height = self._tipping_terms()
        total = footprint * footprint + height * height
        if total <= 0.0:
            return DominantSource("nothing", 0.0, "every input is exact")
        if height >= footprint:
            return DominantSource(
                "centre-of-mass height",
                height * height / total,
                "the tipping limit is inversely proportional to it",
            )
        return DominantSource(
            "footprint", footprint * footprint / total, "the tipping limit is proportional to the half-width"
        )

    def describe(self) -> str:
        """The model's line, one row per limit (value +/- sigma, relative), and what limits it."""
        drivetrain = self._drivetrain
        rows = (
            ("traction limit", drivetrain.max_traction_acceleration_mps2(), "m/s^2",
             self.traction_limit_sigma_mps2()),
            ("tipping limit", drivetrain.max_tipping_acceleration_mps2(), "m/s^2",
             self.tipping_limit_sigma_mps2()),
            ("binding limit", drivetrain.max_safe_acceleration_mps2(), "m/s^2",
             self.safe_acceleration_sigma_mps2()),
            ("traction force", drivetrain.max_traction_force_n(), "N", self.traction_force_sigma_n()),
            (f"stopping distance from {REPORT_SPEED_MPS:g} m/s",
             drivetrain.stopping_distance_m(REPORT_SPEED_MPS), "m",
             self.stopping_distance_sigma_m(REPORT_SPEED_MPS)),
        )
        lines = [self.model.describe()]
        for name, value, units, sigma in rows:
            pct = abs(sigma / value) * 100.0 if value != 0.0 else 0.0
            lines.append(
                f"  {name:<28} {java_format(value, 2):>8} {units:<6} +/- "
                f"{java_format(sigma, 2):>6}  ({java_format(pct, 1):>4}%)"
            )
        source = self.dominant_source()
        lines.append(
            f"  limited by: {source.measurement} "
            f"({java_format(source.variance_share * 100.0, 0)}% of the variance) - {source.why}"
        )
        return "\n".join(lines)
