"""Online identification in SysId's form: the acceleration is the dependent variable.

``FeedforwardIdentifier`` (the reference's) fits ``V = kS sgn(v) + kV v + kA a``, so the
acceleration is a regressor, and noise on a differenced acceleration pulls kA towards zero (errors
in variables). SysId fits ``a = alpha v + beta V + gamma sgn(v) [+ delta g]`` instead, where that
noise lands in the dependent variable and does no harm; ``AccelerationFormIdentifier`` is that fit,
one sample at a time, with the same surface as ``FeedforwardIdentifier``.

With a wide prior (P0 = 1e6) the recursive fit is the batch OLS ``identify`` computes over the same
rows. The noise variance comes from the recursive residuals (``sum e_prior * e_posterior`` is the
running SSE), so the gains' uncertainties are the OLS ones carried through ``kS = -gamma/beta``,
``kV = -alpha/beta``, ``kA = 1/beta``, ``kG = -delta/beta``. ``recommendation()`` appears once
there are 50 samples and every gain is pinned down by the same rule ``identify`` uses (1-sigma at
most 10% of the gain; for kS and kG, or at most 0.01 V). An arm's gravity regressor is
``cos(angle)`` with angle 0 horizontal, as in ``FeedforwardIdentifier`` (no offset term).
"""

from __future__ import annotations

import math
from typing import Sequence

from physics_core.errors import ConfigurationError
from physics_core.identification.feedforward import GravityType, Recommendation, check_identifier_arguments, gravity_regressor
from physics_core.identification.rls import MINIMUM_SAMPLES_FOR_CONVERGENCE, RecursiveLeastSquares

__all__ = ["AccelerationFormIdentifier"]

_INITIAL_COVARIANCE = 1e6
_PINNED_RELATIVE = 0.10
_PINNED_ABSOLUTE_V = 0.01


class AccelerationFormIdentifier:
    """kS, kV, kA (and kG) from (volts, velocity, acceleration) samples, fitted as SysId does."""

    def __init__(
        self,
        name: str,
        gravity: GravityType = GravityType.NONE,
        *,
        velocity_deadband: float = 0.05,
        seed: Sequence[float] | None = None,
    ) -> None:
        count = check_identifier_arguments(type(self).__name__, name, gravity, velocity_deadband, seed)
        if seed is not None:
            if not seed[2] > 0.0:
                raise ConfigurationError(
                    f"AccelerationFormIdentifier({name}).seed: kA must be > 0 to start from, got {seed[2]!r}"
                )
        self._name = str(name)
        self._gravity = gravity
        self._deadband = float(velocity_deadband)
        self._count = count
        self._seed = tuple(float(v) for v in seed) if seed is not None else None
        self._rls = RecursiveLeastSquares(count, 1.0, _INITIAL_COVARIANCE, math.inf)
        self._apply_seed()
        self._sse = 0.0
        self._rejected = 0
        self._sigma_cache: tuple[int, dict[str, float]] | None = None

    def _apply_seed(self) -> None:
        if self._seed is None:
            return
        ks, kv, ka = self._seed[:3]
        theta = [-kv / ka, 1.0 / ka, -ks / ka]
        if self._count == 4:
            theta.append(-self._seed[3] / ka)
        self._rls.seed(theta)

    @property
    def name(self) -> str:
        return self._name

    @property
    def gravity(self) -> GravityType:
        return self._gravity

    def add_sample(
        self, volts: float, velocity: float, acceleration: float, angle_rad: float | None = None
    ) -> bool:
        """Offer one sample; False when it is too slow to sign (counted as rejected)."""
        if self._gravity is GravityType.ARM and angle_rad is None:
            raise ValueError(f"AccelerationFormIdentifier({self._name}).add_sample: an arm sample needs angle_rad")
        if abs(velocity) < self._deadband:
            self._rejected += 1
            return False
        sign = 1.0 if velocity > 0.0 else (-1.0 if velocity < 0.0 else 0.0)
        regressors = [velocity, volts, sign]
        if self._gravity is not GravityType.NONE:
            regressors.append(gravity_regressor(self._gravity, angle_rad))
        before = self._rls.sample_count
        prior = self._rls.add(regressors, acceleration)
        if self._rls.sample_count > before:
            # The a-priori times the a-posteriori residual is the exact SSE increment (lambda 1).
            self._sse += prior * (acceleration - self._rls.predict(regressors))
        return True

    def _coefficients(self) -> tuple[float, ...]:
        return self._rls.parameters()

    def _gain(self, index: int) -> float:
        theta = self._coefficients()
        beta = theta[1]
        if beta == 0.0:
            return 0.0
        if index == 0:
            return -theta[2] / beta
        if index == 1:
            return -theta[0] / beta
        if index == 2:
            return 1.0 / beta
        return -theta[3] / beta

    def kS(self) -> float:
        return self._gain(0)

    def kV(self) -> float:
        return self._gain(1)

    def kA(self) -> float:
        return self._gain(2)

    def kG(self) -> float:
        return 0.0 if self._gravity is GravityType.NONE else self._gain(3)

    @property
    def sample_count(self) -> int:
        return self._rls.sample_count

    @property
    def rejected_sample_count(self) -> int:
        return self._rejected

    def noise_variance(self) -> float:
        """The residual variance of the acceleration, (units/s^2)^2; inf until there is a dof."""
        dof = self._rls.sample_count - self._count
        return self._sse / dof if dof > 0 else math.inf

    def sigmas(self) -> dict[str, float]:
        """1-sigma of each gain from the OLS covariance s^2 P, by the delta method.

        Kept until the next sample or reset: a frame asks for it several times (pinned,
        recommendation, describe) and each is a quadratic form over the covariance."""
        cached = self._sigma_cache
        if cached is None or cached[0] != self._rls.sample_count:
            cached = self._sigma_cache = (self._rls.sample_count, self._compute_sigmas())
        return dict(cached[1])

    def _compute_sigmas(self) -> dict[str, float]:
        theta = self._coefficients()
        alpha, beta, gamma = theta[0], theta[1], theta[2]
        s2 = self.noise_variance()
        if beta == 0.0 or not math.isfinite(s2):
            return {k: math.inf for k in ("kS", "kV", "kA", "kG")[: self._count]}
        n = self._count
        grads = {
            "kS": [0.0, gamma / beta**2, -1.0 / beta] + [0.0] * (n - 3),
            "kV": [-1.0 / beta, alpha / beta**2, 0.0] + [0.0] * (n - 3),
            "kA": [0.0, -1.0 / beta**2, 0.0] + [0.0] * (n - 3),
        }
        if n == 4:
            grads["kG"] = [0.0, theta[3] / beta**2, 0.0, -1.0 / beta]
        cov = self._rls.covariance()
        out = {}
        for k, g in grads.items():
            q = sum(g[i] * cov[i][j] * g[j] for i in range(n) for j in range(n))
            out[k] = math.sqrt(max(0.0, q * s2))
        return out

    def pinned(self) -> dict[str, bool]:
        sig = self.sigmas()
        gains = {"kS": self.kS(), "kV": self.kV(), "kA": self.kA(), "kG": self.kG()}
        out = {}
        for k, s in sig.items():
            allowance = _PINNED_RELATIVE * abs(gains[k])
            if k in ("kS", "kG"):
                allowance = max(allowance, _PINNED_ABSOLUTE_V)
            out[k] = s <= allowance
        return out

    def is_converged(self) -> bool:
        return (
            self._rls.sample_count >= MINIMUM_SAMPLES_FOR_CONVERGENCE
            and self.kA() > 0.0
            and self.kV() > 0.0
            and all(self.pinned().values())
        )

    def fit(self) -> RecursiveLeastSquares:
        """The underlying fit of (alpha, beta, gamma[, delta]); treat it as read-only."""
        return self._rls

    def recommendation(self) -> Recommendation | None:
        if not self.is_converged():
            return None
        sig = self.sigmas()
        return Recommendation(
            mechanism=self._name,
            kS=self.kS(),
            kV=self.kV(),
            kA=self.kA(),
            kG=self.kG(),
            gravity=self._gravity,
            sample_count=self._rls.sample_count,
            sigma_kS=sig["kS"],
            sigma_kV=sig["kV"],
            sigma_kA=sig["kA"],
        )

    def describe(self) -> str:
        rec = self.recommendation()
        if rec is not None:
            return rec.describe()
        loose = [k for k, ok in self.pinned().items() if not ok] or ["the signs of kV and kA"]
        return (
            f"{self._name}: not pinned down yet after {self.sample_count} samples "
            f"({', '.join(loose)} still loose; needs at least 50 samples, varied speed and acceleration)"
        )

    def reset(self) -> None:
        """Forget every sample and start again from the seed (if any)."""
        self._rls.reset()
        self._apply_seed()
        self._sse = 0.0
        self._rejected = 0
        self._sigma_cache = None
