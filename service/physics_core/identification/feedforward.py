"""Online feedforward identification: what kS, kV, kA (and kG) look like now, from normal driving.

Model ``V = kS sign(v) + kV v + kA a [+ kG g]`` with ``g = 1`` for an elevator and ``cos(angle)``
for an arm (angle 0 = horizontal), fitted by recursive least squares with a prior variance of 100.
It only reports: nothing here writes a gain. ``recommendation()`` stays ``None`` until the
covariance says the fit has pinned the values down, so a mechanism that only ever runs at one speed
(where kS and kV explain the same thing) never gets one.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Sequence

from physics_core.core.numerics import java_format
from physics_core.errors import ConfigurationError
from physics_core.identification.rls import RecursiveLeastSquares

__all__ = ["FeedforwardIdentifier", "GravityType", "MechanismIdentifier", "Recommendation", "check_identifier_arguments", "gravity_regressor"]

_INITIAL_COVARIANCE = 100.0


class GravityType(enum.Enum):
    """Which gravity term the model carries: none, a constant (elevator) or cos(angle) (arm)."""

    NONE = "NONE"
    ELEVATOR = "ELEVATOR"
    ARM = "ARM"


@dataclass(frozen=True, slots=True)
class Recommendation:
    """Gains a converged fit measured, with their 1-sigma RLS uncertainties (no sigma for kG)."""

    mechanism: str
    kS: float
    kV: float
    kA: float
    kG: float
    gravity: GravityType
    sample_count: int
    sigma_kS: float
    sigma_kV: float
    sigma_kA: float

    def describe(self) -> str:
        text = (
            f"{self.mechanism} measured gains after {self.sample_count} samples: "
            f"kS={java_format(self.kS, 4)} (+/-{java_format(self.sigma_kS, 4)}), "
            f"kV={java_format(self.kV, 4)} (+/-{java_format(self.sigma_kV, 4)}), "
            f"kA={java_format(self.kA, 4)} (+/-{java_format(self.sigma_kA, 4)})"
        )
        if self.gravity is not GravityType.NONE:
            text += f", kG={java_format(self.kG, 4)}"
        return text

    def relative_change_from(self, kS: float, kV: float, kA: float) -> float:
        """Mean over kS, kV, kA of ``|measured - current| / max(1e-6, |current|)``."""
        pairs = ((self.kS, kS), (self.kV, kV), (self.kA, kA))
        return sum(abs(m - c) / max(1e-6, abs(c)) for m, c in pairs) / 3.0


def gravity_regressor(gravity: GravityType, angle_rad: float | None) -> float:
    """The gravity term's regressor: 1 for an elevator, cos(angle) for an arm (angle 0 =
    horizontal). cos(inf) raises, so a non-finite angle becomes NaN, which the fits skip."""
    if gravity is GravityType.ELEVATOR:
        return 1.0
    return math.cos(angle_rad) if angle_rad is not None and math.isfinite(angle_rad) else math.nan


def check_identifier_arguments(
    kind: str, name: str, gravity: GravityType, velocity_deadband: float, seed: Sequence[float] | None
) -> int:
    """Check an identifier's constructor arguments (one-line ConfigurationError naming ``kind``
    and the mechanism); returns how many gains its model has (3, or 4 with gravity)."""
    if name is None or not str(name).strip():
        raise ConfigurationError(f"{kind}.name: a mechanism name is required, got a blank name")
    if not isinstance(gravity, GravityType):
        raise ConfigurationError(f"{kind}({name}).gravity: expected a GravityType, got {gravity!r}")
    if not (velocity_deadband >= 0.0) or math.isinf(velocity_deadband):
        raise ConfigurationError(f"{kind}({name}).velocity_deadband: must be >= 0, got {velocity_deadband!r}")
    count = 3 if gravity is GravityType.NONE else 4
    if seed is not None and len(seed) != count:
        raise ConfigurationError(
            f"{kind}({name}).seed: a {gravity.value} model takes {count} gains "
            f"(kS, kV, kA{', kG' if count == 4 else ''}), got {len(seed)}"
        )
    return count


class MechanismIdentifier:
    """What both online identifiers hold alike: the mechanism's name, gravity model and
    deadband (checked once), the arm's angle check, and their RLS fit's counts."""

    _rls: RecursiveLeastSquares
    _rejected: int

    def __init__(
        self, name: str, gravity: GravityType, velocity_deadband: float, seed: Sequence[float] | None
    ) -> None:
        self._count = check_identifier_arguments(type(self).__name__, name, gravity, velocity_deadband, seed)
        self._name = str(name)
        self._gravity = gravity
        self._deadband = float(velocity_deadband)

    @property
    def name(self) -> str:
        return self._name

    @property
    def gravity(self) -> GravityType:
        return self._gravity

    def _require_angle(self, angle_rad: float | None, method: str, what: str) -> None:
        """An arm's gravity term needs the angle with every sample: a missing one is a caller bug."""
        if self._gravity is GravityType.ARM and angle_rad is None:
            raise ValueError(f"{type(self).__name__}({self._name}).{method}: an arm {what} needs angle_rad")

    @property
    def sample_count(self) -> int:
        return self._rls.sample_count

    @property
    def rejected_sample_count(self) -> int:
        return self._rejected

    def fit(self) -> RecursiveLeastSquares:
        """The underlying fit (of the gains here; of SysId's alpha, beta, gamma[, delta] in
        ``SysIdIdentifier``), for its parameters and covariance; treat it as read-only."""
        return self._rls


class FeedforwardIdentifier(MechanismIdentifier):
    """Learns one mechanism's feedforward gains from (volts, velocity, acceleration) samples.

    Velocity and acceleration are in the mechanism's own units (m/s or rad/s and per second);
    samples slower than ``velocity_deadband`` are rejected because sign(v) is meaningless there.
    ``seed`` is (kS, kV, kA) or (kS, kV, kA, kG): your current gains as a starting point.
    """

    def __init__(
        self,
        name: str,
        gravity: GravityType = GravityType.NONE,
        *,
        velocity_deadband: float = 0.05,
        forgetting_factor: float = 1.0,
        convergence_threshold: float = 0.02,
        seed: Sequence[float] | None = None,
    ) -> None:
        super().__init__(name, gravity, velocity_deadband, seed)
        # An invalid forgetting factor surfaces here as ValueError, as the reference's RLS does.
        self._rls = RecursiveLeastSquares(self._count, forgetting_factor, _INITIAL_COVARIANCE, convergence_threshold)
        if seed is not None:
            self._rls.seed(seed)
        self._rejected = 0

    @classmethod
    def simple(cls, name: str, **options) -> FeedforwardIdentifier:
        """A flywheel, a drivetrain side, a roller: no gravity term."""
        return cls(name, GravityType.NONE, **options)

    @classmethod
    def elevator(cls, name: str, **options) -> FeedforwardIdentifier:
        """A constant gravity load kG."""
        return cls(name, GravityType.ELEVATOR, **options)

    @classmethod
    def arm(cls, name: str, **options) -> FeedforwardIdentifier:
        """Gravity ``kG cos(angle)``; pass the angle (rad, 0 = horizontal) with every sample."""
        return cls(name, GravityType.ARM, **options)

    def add_sample(
        self, volts: float, velocity: float, acceleration: float, angle_rad: float | None = None
    ) -> bool:
        """Offer one sample; False when it is too slow to sign (counted as rejected).

        True means it passed the deadband; the fit itself still skips a non-finite sample.
        """
        self._require_angle(angle_rad, "add_sample", "sample")
        if abs(velocity) < self._deadband:
            self._rejected += 1
            return False
        sign = 1.0 if velocity > 0.0 else (-1.0 if velocity < 0.0 else 0.0)
        regressors = [sign, velocity, acceleration]
        if self._gravity is not GravityType.NONE:
            regressors.append(gravity_regressor(self._gravity, angle_rad))
        self._rls.add(regressors, volts)
        return True

    def kS(self) -> float:
        return self._rls.parameter(0)

    def kV(self) -> float:
        return self._rls.parameter(1)

    def kA(self) -> float:
        return self._rls.parameter(2)

    def kG(self) -> float:
        return 0.0 if self._gravity is GravityType.NONE else self._rls.parameter(3)

    @property
    def last_residual_v(self) -> float:
        return self._rls.last_residual

    def is_converged(self) -> bool:
        return self._rls.is_converged()

    def recommendation(self) -> Recommendation | None:
        """The measured gains once the fit has pinned them down, else ``None``."""
        if not self._rls.is_converged():
            return None
        return Recommendation(
            mechanism=self._name,
            kS=self.kS(),
            kV=self.kV(),
            kA=self.kA(),
            kG=self.kG(),
            gravity=self._gravity,
            sample_count=self._rls.sample_count,
            sigma_kS=self._rls.uncertainty(0),
            sigma_kV=self._rls.uncertainty(1),
            sigma_kA=self._rls.uncertainty(2),
        )

    def describe(self) -> str:
        """The recommendation's sentence, or why there is none yet."""
        rec = self.recommendation()
        if rec is not None:
            return rec.describe()
        return (
            f"{self._name}: not pinned down yet after {self.sample_count} samples "
            f"(mean parameter variance {java_format(self._rls.mean_parameter_variance(), 4)}, "
            f"needs at least 50 samples and below {java_format(self._rls.convergence_threshold, 4)}; "
            "vary the speed and the acceleration)"
        )

    def reset(self) -> None:
        """Forget every sample (the seed is not re-applied) and the rejected count."""
        self._rls.reset()
        self._rejected = 0

