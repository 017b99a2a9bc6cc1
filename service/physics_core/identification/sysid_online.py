"""Online identification with WPILib SysId's discrete-time fit, one measurement at a time.

``FeedforwardIdentifier`` (the reference's) fits ``V = kS sgn(v) + kV v + kA a``, so a
differentiated acceleration is a regressor, and its noise pulls kA towards zero (errors in
variables). ``SysIdIdentifier`` fits what ``identify`` fits, SysId's

    v[k+1] = alpha v[k] + beta V[k] + gamma sgn(v[k])  [+ delta g[k]]

over consecutive measurements, with ``g = 1`` for an elevator and ``cos(angle)`` for an arm
(angle 0 horizontal, no offset term, as in ``FeedforwardIdentifier``). The gains are
``kS = -gamma/beta``, ``kV = (1 - alpha)/beta``, ``kA = T (alpha - 1)/(beta ln alpha)``,
``kG = -delta/beta``, with ``T`` the mean time step of the pairs fed.

Pairs are chosen by ``identify``'s rule: a pair is fed when its time step is within
``PERIOD_TOLERANCE`` (20%) of the period (here the running mean of the even steps so far) and
``|v[k]|`` is above the deadband; ``break_sequence()`` (a gap) never pairs across. With a wide prior
(P0 = 1e6) the recursive fit is the batch OLS ``identify`` computes over the same pairs. The noise
variance comes from the recursive residuals (``sum e_prior * e_posterior`` is the running SSE), so
the gains' uncertainties are the OLS ones carried through the conversion. ``recommendation()``
appears once there are 50 samples and every gain is pinned down by ``identify``'s rule (1-sigma at
most 10% of the gain; for kS and kG, or at most 0.01 V).
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

from physics_core.errors import ConfigurationError
from physics_core.identification.feedforward import GravityType, Recommendation, check_identifier_arguments, gravity_regressor
from physics_core.identification.offline import PERIOD_TOLERANCE
from physics_core.identification.rls import MINIMUM_SAMPLES_FOR_CONVERGENCE, RecursiveLeastSquares

__all__ = ["SysIdIdentifier"]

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


class SysIdIdentifier:
    """kS, kV, kA (and kG) from consecutive (time, volts, velocity) measurements, fitted as SysId does."""

    def __init__(
        self,
        name: str,
        gravity: GravityType = GravityType.NONE,
        *,
        velocity_deadband: float = 0.05,
        seed: Sequence[float] | None = None,
    ) -> None:
        count = check_identifier_arguments(type(self).__name__, name, gravity, velocity_deadband, seed)
        if seed is not None and not (seed[1] > 0.0 and seed[2] > 0.0):
            raise ConfigurationError(
                f"SysIdIdentifier({name}).seed: kV and kA must be > 0 to start from, got {tuple(seed)!r}"
            )
        self._name = str(name)
        self._gravity = gravity
        self._deadband = float(velocity_deadband)
        self._count = count
        self._seed = tuple(float(v) for v in seed) if seed is not None else None
        self._rls = RecursiveLeastSquares(count, 1.0, _INITIAL_COVARIANCE, math.inf)
        self._reset_state()

    def _reset_state(self) -> None:
        self._sse = 0.0
        self._rejected = 0
        self._derived: _Derived | None = None
        self._previous: tuple[float, float, float, float | None] | None = None
        self._even_steps = 0
        self._even_sum_s = 0.0
        self._fed_sum_s = 0.0
        self._seeded = self._seed is None

    def _apply_seed(self, period_s: float) -> None:
        """The seed as coefficients at the first pair's time step (the fit needs T to hold one)."""
        assert self._seed is not None
        ks, kv, ka = self._seed[:3]
        alpha = math.exp(-period_s * kv / ka)
        beta = (1.0 - alpha) / kv
        theta = [alpha, beta, -beta * ks]
        if self._count == 4:
            theta.append(-beta * self._seed[3])
        self._rls.seed(theta)
        self._seeded = True

    @property
    def name(self) -> str:
        return self._name

    @property
    def gravity(self) -> GravityType:
        return self._gravity

    def break_sequence(self) -> None:
        """A gap: the next measurement is not paired with the last one."""
        self._previous = None

    def add_measurement(self, t_s: float, volts: float, velocity: float, angle_rad: float | None = None) -> bool:
        """Offer one measurement; True when it completed a pair that went into the fit.

        A pair is rejected (and counted) when the earlier velocity is at or below the deadband or
        the time step is not within 20% of the period; a non-finite value breaks the sequence.
        """
        if self._gravity is GravityType.ARM and angle_rad is None:
            raise ValueError(f"SysIdIdentifier({self._name}).add_measurement: an arm measurement needs angle_rad")
        values = (t_s, volts, velocity) + ((angle_rad,) if angle_rad is not None else ())
        if not all(math.isfinite(v) for v in values):
            self._previous = None
            return False
        previous, self._previous = self._previous, (t_s, volts, velocity, angle_rad)
        if previous is None:
            return False
        t0, volts0, velocity0, angle0 = previous
        dt = t_s - t0
        if not dt > 0.0:
            return False  # a repeated stamp or the clock going back: pair from this one on
        period = self._even_sum_s / self._even_steps if self._even_steps else dt
        if abs(dt - period) > PERIOD_TOLERANCE * period:
            self._rejected += 1
            return False
        self._even_steps += 1
        self._even_sum_s += dt
        if abs(velocity0) <= self._deadband:
            self._rejected += 1
            return False
        if not self._seeded:
            self._apply_seed(dt)
        sign = 1.0 if velocity0 > 0.0 else -1.0
        regressors = [velocity0, volts0, sign]
        if self._gravity is not GravityType.NONE:
            regressors.append(gravity_regressor(self._gravity, angle0))
        rls = self._rls
        before = rls.sample_count
        prior = rls.add(regressors, velocity)
        if rls.sample_count == before:
            return False
        # The a-priori times the a-posteriori residual is the exact SSE increment (lambda 1).
        self._sse += prior * (velocity - rls.predict(regressors))
        self._fed_sum_s += dt
        return True

    def period_s(self) -> float:
        """The mean time step of the pairs fed (the ``T`` of the kA conversion); NaN before any."""
        count = self._rls.sample_count
        return self._fed_sum_s / count if count else math.nan

    def _fit_now(self) -> _Derived:
        """The gains, sigmas, pinned flags and recommendation of the fit as it stands, kept until
        the next sample or reset: a daemon frame asks for them several times (the gains, pinned,
        recommendation, describe) and they change only when a sample goes in."""
        cached = self._derived
        count = self._rls.sample_count
        if cached is None or cached.sample_count != count:
            cached = self._derived = self._derive(count)
        return cached

    def _gradients(self, theta: tuple[float, ...], period_s: float) -> dict[str, list[float]] | None:
        alpha, beta, gamma = theta[0], theta[1], theta[2]
        if not (0.0 < alpha < 1.0 and beta > 0.0):
            return None
        n = self._count
        log_alpha = math.log(alpha)
        ka = period_s * (alpha - 1.0) / (beta * log_alpha)
        pad = [0.0] * (n - 3)
        grads = {
            "kS": [0.0, gamma / beta**2, -1.0 / beta] + pad,
            "kV": [-1.0 / beta, -(1.0 - alpha) / beta**2, 0.0] + pad,
            "kA": [period_s / beta * (log_alpha - (alpha - 1.0) / alpha) / log_alpha**2, -ka / beta, 0.0] + pad,
        }
        if n == 4:
            grads["kG"] = [0.0, theta[3] / beta**2, 0.0, -1.0 / beta]
        return grads

    def _derive(self, count: int) -> _Derived:
        theta = self._rls.parameters()
        alpha, beta, gamma = theta[0], theta[1], theta[2]
        n = self._count
        period = self.period_s()
        valid = count > 0 and 0.0 < alpha < 1.0 and beta > 0.0
        if valid:
            ka = period * (alpha - 1.0) / (beta * math.log(alpha))
            gains = (-gamma / beta, (1.0 - alpha) / beta, ka, -theta[3] / beta if n == 4 else 0.0)
        elif count == 0 and self._seed is not None:
            gains = (self._seed[0], self._seed[1], self._seed[2], self._seed[3] if n == 4 else 0.0)
        else:
            gains = (0.0, 0.0, 0.0, 0.0)  # no sign of a mechanism yet: nothing to report
        sigmas = self._compute_sigmas(theta, period) if valid else {k: math.inf for k in list(_GAIN_INDEX)[:n]}
        pinned = {}
        for k, s in sigmas.items():
            allowance = _PINNED_RELATIVE * abs(gains[_GAIN_INDEX[k]])
            if k in ("kS", "kG"):
                allowance = max(allowance, _PINNED_ABSOLUTE_V)
            pinned[k] = s <= allowance
        ks, kv, ka, kg = gains
        converged = count >= MINIMUM_SAMPLES_FOR_CONVERGENCE and valid and all(pinned.values())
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
        """The residual variance of ``v[k+1]``, (units/s)^2; inf until there is a dof."""
        dof = self._rls.sample_count - self._count
        return self._sse / dof if dof > 0 else math.inf

    def sigmas(self) -> dict[str, float]:
        """1-sigma of each gain from the OLS covariance s^2 P, by the delta method (kept until
        the next sample or reset, with the rest of the fit's figures); inf while the fit does
        not describe a mechanism yet."""
        return dict(self._fit_now().sigmas)

    def _compute_sigmas(self, theta: tuple[float, ...], period_s: float) -> dict[str, float]:
        s2 = self.noise_variance()
        grads = self._gradients(theta, period_s)
        if grads is None or not math.isfinite(s2):
            return {k: math.inf for k in list(_GAIN_INDEX)[: self._count]}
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
        self._reset_state()
