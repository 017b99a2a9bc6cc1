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
from typing import NamedTuple, Sequence

from physics_core.errors import ConfigurationError
from physics_core.identification.feedforward import GravityType, Recommendation, check_identifier_arguments, gravity_regressor
from physics_core.identification.rls import MINIMUM_SAMPLES_FOR_CONVERGENCE, RecursiveLeastSquares

__all__ = ["AccelerationFormIdentifier"]

_INITIAL_COVARIANCE = 1e6
_PINNED_RELATIVE = 0.10
_PINNED_ABSOLUTE_V = 0.01
_GAIN_INDEX = {"kS": 0, "kV": 1, "kA": 2, "kG": 3}


class _Derived(NamedTuple):
    """What the fit says at one sample count: (kS, kV, kA, kG), sigmas, pinned, recommendation."""

    sample_count: int
    gains: tuple[float, float, float, float]
    sigmas: dict[str, float]
    pinned: dict[str, bool]
    recommendation: Recommendation | None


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
        self._derived: _Derived | None = None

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
        rls = self._rls
        before = rls.sample_count
        prior = rls.add(regressors, acceleration)
        if rls.sample_count > before:
            # The a-priori times the a-posteriori residual is the exact SSE increment (lambda 1).
            self._sse += prior * (acceleration - rls.predict(regressors))
        return True

    def _coefficients(self) -> tuple[float, ...]:
        return self._rls.parameters()

    def _fit_now(self) -> _Derived:
        """The gains, sigmas, pinned flags and recommendation of the fit as it stands, kept until
        the next sample or reset: a daemon frame asks for them several times (the gains, pinned,
        recommendation, describe) and they change only when a sample goes in."""
        cached = self._derived
        count = self._rls.sample_count
        if cached is None or cached.sample_count != count:
            cached = self._derived = self._derive(count)
        return cached

    def _derive(self, count: int) -> _Derived:
        theta = self._coefficients()
        alpha, beta, gamma = theta[0], theta[1], theta[2]
        n = self._count
        if beta == 0.0:
            gains = (0.0, 0.0, 0.0, 0.0)
        else:
            gains = (-gamma / beta, -alpha / beta, 1.0 / beta, -theta[3] / beta if n == 4 else 0.0)
        sigmas = self._compute_sigmas(theta)
        pinned = {}
        for k, s in sigmas.items():
            allowance = _PINNED_RELATIVE * abs(gains[_GAIN_INDEX[k]])
            if k in ("kS", "kG"):
                allowance = max(allowance, _PINNED_ABSOLUTE_V)
            pinned[k] = s <= allowance
        ks, kv, ka, kg = gains
        converged = count >= MINIMUM_SAMPLES_FOR_CONVERGENCE and ka > 0.0 and kv > 0.0 and all(pinned.values())
        recommendation = None
        if converged:
            recommendation = Recommendation(
                mechanism=self._name, kS=ks, kV=kv, kA=ka, kG=kg, gravity=self._gravity,
                sample_count=count, sigma_kS=sigmas["kS"], sigma_kV=sigmas["kV"], sigma_kA=sigmas["kA"],
            )
        return _Derived(count, gains, sigmas, pinned, recommendation)

    def kS(self) -> float:
        return self._fit_now().gains[0]

    def kV(self) -> float:
        return self._fit_now().gains[1]

    def kA(self) -> float:
        return self._fit_now().gains[2]

    def kG(self) -> float:
        return self._fit_now().gains[3]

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
        """1-sigma of each gain from the OLS covariance s^2 P, by the delta method (kept until
        the next sample or reset, with the rest of the fit's figures)."""
        return dict(self._fit_now().sigmas)

    def _compute_sigmas(self, theta: tuple[float, ...]) -> dict[str, float]:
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
        form = self._rls.quadratic_form
        return {k: math.sqrt(max(0.0, form(g) * s2)) for k, g in grads.items()}

    def pinned(self) -> dict[str, bool]:
        return dict(self._fit_now().pinned)

    def is_converged(self) -> bool:
        return self._fit_now().recommendation is not None

    def fit(self) -> RecursiveLeastSquares:
        """The underlying fit of (alpha, beta, gamma[, delta]); treat it as read-only."""
        return self._rls

    def recommendation(self) -> Recommendation | None:
        return self._fit_now().recommendation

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
        self._derived = None
