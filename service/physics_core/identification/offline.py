"""The offline feedforward fit behind ``physics-core identify``: WPILib SysId's OLS, plus honest refusals.

The fit is WPILib SysId's discrete-time ordinary least squares (sysid 2022, the algorithm of
``file.tavsys.net/control/sysid-ols.pdf``): over consecutive rows ``k, k+1`` of one test,

    v[k+1] = alpha v[k] + beta V[k] + gamma sgn(v[k])  [+ delta]                       (elevator)
                                                        [+ delta cos(q[k]) + eps sin(q[k])]  (arm)

which is the exact zero-order-hold solution of ``V = kS sgn v + kV v + kA a [+ gravity]`` over one
sample period ``T``, so no differentiated velocity enters it. The gains follow from
``alpha = exp(-T kV/kA)`` and ``beta = (1 - alpha)/kV``:

    kS = -gamma/beta,  kV = (1 - alpha)/beta,  kA = T (alpha - 1) / (beta ln alpha),
    elevator kG = -delta/beta,  arm kG = hypot(delta, eps)/beta with gravity kG cos(q - offset),
    offset = atan2(-eps, -delta).

``T`` is the mean time step of the pairs used. Like SysId, a pair is used only when its time step
is the recording's period (within 20% of the running mean of the even steps before it: SysId's
1 ms at its 5 ms rows), so a gap (between tests, a dropped row) is never bridged, and only when
``|v[k]|`` is above the motion floor (sgn(v) means nothing below it). Pairs never cross a segment.

``fit="accel"`` keeps the acceleration form ``identify`` ran before (and today's SysId runs):
``a = alpha v + beta V + gamma sgn(v) [+ gravity]`` with ``a`` the central difference of the
velocity, ``kS = -gamma/beta``, ``kV = -alpha/beta``, ``kA = 1/beta``. It is better where the
velocity carries white noise on fast rows (``docs/identification.md`` gives the figures): there
the noisy ``v[k]`` beside ``v[k+1]``, with ``alpha`` near 1, pulls SysId's kA low.

Gains are in volts per the recording's own units: V/(rad/s) and V/(rad/s^2) for a SysId file in
radians (``per_rotation`` gives the V per rotation/s figures too).

Uncertainties: the OLS coefficients' covariance carried through the conversion above by its
gradient (delta method), combined in quadrature with half the spread of the gains when the motion
floor is halved and doubled (``sigmas``). The covariance allows for residuals alike (or opposite)
over neighbouring rows, up to 0.1 s apart (``robust_covariance``, Newey-West): a velocity held for
several rows makes them so, and the plain ``s^2 (X'X)^-1`` (``ols_sigmas``, what the online
identifier computes) was twelve times too small for a real shooter's kA. A gain is *pinned down*
when its uncertainty is at most 10% of it (for kS and kG: or at most 0.01 V).

Fit quality: ``r2_accel``, the mean-centred R^2 of the one-step velocity change per second
``(v[k+1] - v[k])/T`` the model predicts; ``rmse_one_step``, SysId's RMSE of the predicted
``v[k+1]``; and the R^2 and RMSE of a noise-free simulation of the velocity with the fitted gains,
started from each segment's first measured velocity.

When the data cannot be fitted, no gains are returned, only ``warnings``: one sentence per problem
(an encoder that reads nothing or reads backwards, too little motion, no step test to pin kA, two
gains the data cannot tell apart, a sample period too long for the mechanism).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, Sequence

import numpy as np


#: SysId's test names (the recording reader's segment names for a SysId JSON).
SYSID_TESTS = ("slow-forward", "slow-backward", "fast-forward", "fast-backward")


class MechanismRecording(Protocol):
    """What the fit reads from a recording (``adapters.recordings.mechanism_log`` builds these):
    equal-length arrays, position in ``units`` and velocity in ``units``/s, and named segments
    ``(name, start, stop)`` inside which the rows are consecutive in time."""

    name: str
    time_s: np.ndarray
    voltage_v: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    current_a: np.ndarray | None
    battery_v: np.ndarray | None
    units: str
    segments: tuple[tuple[str, int, int], ...]
    side: str | None

__all__ = [
    "BatteryFit",
    "FITS",
    "FeedforwardFit",
    "KINDS",
    "PERIOD_TOLERANCE",
    "SysIdPairs",
    "default_motion_floor",
    "even_steps",
    "robust_covariance",
    "fit_battery",
    "fit_drivetrain",
    "fit_feedforward",
    "gains_from_coefficients",
    "sysid_design",
    "sysid_ols",
    "sysid_pairs",
]

KINDS = ("simple", "elevator", "arm")
#: "sysid": SysId's discrete-time OLS (the default); "accel": a = alpha v + beta V + gamma sgn v
#: with a central-difference acceleration (better under white velocity noise at fast rates).
FITS = ("sysid", "accel")

#: Motion floor (velocity units/s) by unit when none is given; rad/s follows the real-data check.
_DEFAULT_FLOOR = {"rad": 0.5, "rot": 0.08, "deg": 3.0, "m": 0.02, "ft": 0.07, "in": 0.8}
_FALLBACK_FLOOR = 0.05
MINIMUM_MOVING_SAMPLES = 100
#: A pair is used when its time step is within this share of the median step (SysId: 1 ms at 5 ms).
PERIOD_TOLERANCE = 0.2
_PINNED_RELATIVE = 0.10
_PINNED_ABSOLUTE_V = 0.01
_KA_UNUSABLE_RELATIVE = 0.5
#: Residuals may be alike over this long (a motor controller's velocity window is 10-100 ms).
_RESIDUAL_MEMORY_S = 0.1
_MINIMUM_LAG_ROWS = 5
_INSEPARABLE_SINGULAR_VALUE = 0.01
_BACKWARDS_FRACTION = 0.6
_DEAD_ENCODER_VOLTS = 1.0
_ONE_SPEED_VARIATION = 0.05


@dataclass(frozen=True)
class FeedforwardFit:
    """The result of one offline fit; ``gains`` is empty when the data could not be fitted."""

    mechanism: str
    kind: str
    units: str
    gains: dict[str, float]
    sigmas: dict[str, float]
    pinned: dict[str, bool]
    r2_accel: float | None
    r2_velocity: float | None
    rmse_velocity: float | None
    sample_count: int
    motion_floor: float
    warnings: tuple[str, ...]
    fitted: bool
    sides: dict[str, FeedforwardFit] = field(default_factory=dict)
    ols_sigmas: dict[str, float] = field(default_factory=dict)
    rmse_one_step: float | None = None
    period_s: float | None = None
    fit: str = "sysid"

    def per_rotation(self) -> dict[str, float]:
        """kV and kA in V per rotation/s (and /s^2) when the units are radians, else empty."""
        if self.units != "rad" or not self.fitted:
            return {}
        return {k: self.gains[k] * 2.0 * math.pi for k in ("kV", "kA") if k in self.gains}


@dataclass(frozen=True)
class BatteryFit:
    """``V_bus = V_oc - I R`` by OLS over a recording's battery voltage and current."""

    open_circuit_v: float
    resistance_ohm: float
    resistance_sigma_ohm: float
    current_spread_a: float
    sample_count: int
    note: str


@dataclass(frozen=True)
class SysIdPairs:
    """Every consecutive pair ``(k, k+1)`` inside a segment, pooled over the recordings.

    ``used`` marks the pairs the fit takes: ``|v[k]|`` above the motion floor and an even time
    step (``even_steps``). ``period_s`` is the mean step of the used pairs.
    """

    velocity: np.ndarray  # v[k]
    next_velocity: np.ndarray  # v[k+1]
    voltage_v: np.ndarray  # V[k]
    angle_rad: np.ndarray  # q[k]
    dt_s: np.ndarray
    used: np.ndarray
    period_s: float
    acceleration: np.ndarray  # central difference at k (NaN at a segment's first row): fit="accel"
    used_accel: np.ndarray  # |v[k]| above the motion floor and a finite acceleration
    row: np.ndarray  # k's row number, counted so that rows of different segments are never adjacent


def default_motion_floor(units: str) -> float:
    return _DEFAULT_FLOOR.get(units, _FALLBACK_FLOOR)


def sysid_pairs(
    recordings: Sequence[MechanismRecording], motion_floor: float, angle_scale_to_rad: float = 1.0
) -> SysIdPairs:
    """The consecutive-row pairs SysId's fit regresses, and which of them it uses."""
    parts = []
    first_row = 0
    for rec in recordings:
        for _, start, stop in rec.segments:
            if stop - start < 2:
                continue
            rows = np.arange(first_row, first_row + stop - start - 1)
            first_row += stop - start + 1
            t = rec.time_s[start:stop]
            v = rec.velocity[start:stop]
            accel = np.full(v.size - 1, np.nan)
            if v.size >= 3:
                span = t[2:] - t[:-2]
                with np.errstate(divide="ignore", invalid="ignore"):
                    accel[1:] = np.where(span > 0.0, (v[2:] - v[:-2]) / span, np.nan)
            parts.append(
                (
                    v[:-1],
                    v[1:],
                    rec.voltage_v[start : stop - 1],
                    rec.position[start : stop - 1] * angle_scale_to_rad,
                    np.diff(t),
                    accel,
                    rows,
                )
            )
    if not parts:
        empty = np.empty(0)
        none = np.zeros(0, dtype=bool)
        return SysIdPairs(empty, empty, empty, empty, empty, none, math.nan, empty, none, np.zeros(0, dtype=int))
    velocity, next_velocity, voltage, angle, dt, accel, row = (np.concatenate(column) for column in zip(*parts))
    even = even_steps(dt)
    moving = np.abs(velocity) > motion_floor
    used = even & moving
    period = float(dt[used].mean()) if used.any() else math.nan
    return SysIdPairs(
        velocity, next_velocity, voltage, angle, dt, used, period, accel, moving & np.isfinite(accel), row
    )


def even_steps(dt_s: np.ndarray) -> np.ndarray:
    """Which time steps are the recording's period: within ``PERIOD_TOLERANCE`` of the mean of the
    even steps before them (the first positive step starts the mean), taken in order, as the
    online identifier must; a gap, a dropped row or a repeated time stamp is not."""
    even = np.zeros(dt_s.size, dtype=bool)
    count, total = 0, 0.0
    for i, dt in enumerate(dt_s.tolist()):
        if not dt > 0.0:
            continue
        period = total / count if count else dt
        if abs(dt - period) <= PERIOD_TOLERANCE * period:
            even[i] = True
            count += 1
            total += dt
    return even


def sysid_design(pairs: SysIdPairs, kind: str, fit: str = "sysid") -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The regressor matrix, the dependent variable (``v[k+1]``; the acceleration for ``fit =
    "accel"``) and the column names over the rows that fit uses."""
    mask = pairs.used if fit == "sysid" else pairs.used_accel
    v = pairs.velocity[mask]
    columns = [v, pairs.voltage_v[mask], np.sign(v)]
    names = ["velocity", "voltage", "sign"]
    if kind == "elevator":
        columns.append(np.ones_like(v))
        names.append("gravity")
    elif kind == "arm":
        columns += [np.cos(pairs.angle_rad[mask]), np.sin(pairs.angle_rad[mask])]
        names += ["gravity cos", "gravity sin"]
    target = pairs.next_velocity if fit == "sysid" else pairs.acceleration
    return np.column_stack(columns), target[mask], names


def gains_from_coefficients(
    theta: Sequence[float], period_s: float, kind: str = "simple", fit: str = "sysid"
) -> dict[str, float]:
    """kS, kV, kA (and kG, offset) from the fit's coefficients (alpha, beta, gamma, ...)."""
    theta_arr = np.asarray(theta, dtype=float)
    return _gains_from(theta_arr, np.zeros((theta_arr.size, theta_arr.size)), period_s, kind, fit)[0]


_GAIN_OF_COLUMN = {
    "velocity": "kV", "voltage": "kA", "sign": "kS", "gravity": "kG", "gravity cos": "kG", "gravity sin": "kG"
}


def _gains_from(
    theta: np.ndarray, cov: np.ndarray, period_s: float, kind: str, fit: str = "sysid"
) -> tuple[dict[str, float], dict[str, float]]:
    """The gains and their delta-method sigmas; needs ``_valid_coefficients``."""
    alpha, beta, gamma = float(theta[0]), float(theta[1]), float(theta[2])
    p = theta.size
    full = {"kS": np.zeros(p), "kV": np.zeros(p), "kA": np.zeros(p)}
    full["kS"][1], full["kS"][2] = gamma / beta**2, -1.0 / beta
    if fit == "sysid":
        log_alpha = math.log(alpha)
        ka = period_s * (alpha - 1.0) / (beta * log_alpha)
        gains = {"kS": -gamma / beta, "kV": (1.0 - alpha) / beta, "kA": ka}
        # d/d alpha of (alpha - 1)/ln(alpha) is (ln(alpha) - (alpha - 1)/alpha) / ln(alpha)^2.
        dka_dalpha = period_s / beta * (log_alpha - (alpha - 1.0) / alpha) / log_alpha**2
        full["kV"][0], full["kV"][1] = -1.0 / beta, -(1.0 - alpha) / beta**2
        full["kA"][0], full["kA"][1] = dka_dalpha, -ka / beta
    else:  # a = alpha v + beta V + gamma sgn v: kV = -alpha/beta, kA = 1/beta
        gains = {"kS": -gamma / beta, "kV": -alpha / beta, "kA": 1.0 / beta}
        full["kV"][0], full["kV"][1] = -1.0 / beta, alpha / beta**2
        full["kA"][1] = -1.0 / beta**2
    if kind == "elevator":
        delta = float(theta[3])
        gains["kG"] = -delta / beta
        g = np.zeros(p)
        g[1], g[3] = delta / beta**2, -1.0 / beta
        full["kG"] = g
    elif kind == "arm":
        delta, eps = float(theta[3]), float(theta[4])
        h = math.hypot(delta, eps)
        gains["kG"] = h / beta
        gains["offset_rad"] = math.atan2(-eps, -delta)
        g = np.zeros(p)
        o = np.zeros(p)
        if h > 0.0:
            g[1], g[3], g[4] = -h / beta**2, delta / (h * beta), eps / (h * beta)
            o[3], o[4] = eps / h**2, -delta / h**2
        full["kG"] = g
        full["offset_rad"] = o
    sigmas = {k: float(math.sqrt(max(0.0, g @ cov @ g))) for k, g in full.items()}
    return {k: float(v) for k, v in gains.items()}, sigmas


def sysid_ols(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """OLS ``y = x theta``: theta, its covariance ``s^2 (X'X)^-1`` and the residuals."""
    theta, *_ = np.linalg.lstsq(x, y, rcond=None)
    residual = y - x @ theta
    dof = max(1, x.shape[0] - x.shape[1])
    s2 = float(residual @ residual) / dof
    cov = s2 * np.linalg.pinv(x.T @ x)
    return theta, cov, residual


def robust_covariance(x: np.ndarray, residual: np.ndarray, rows: np.ndarray, lag: int) -> np.ndarray:
    """The OLS coefficients' covariance allowing for residuals correlated over up to ``lag`` rows
    (Newey-West, Bartlett weights): ``(X'X)^-1 S (X'X)^-1`` with ``S`` the weighted sum of
    ``x_i e_i e_j x_j'`` over pairs of adjacent rows of one run. ``s^2 (X'X)^-1`` assumes every
    residual independent; a velocity held over several rows, or noise on ``v[k]`` and ``v[k+1]``,
    makes neighbouring residuals alike or opposite."""
    xe = x * residual[:, None]
    meat = xe.T @ xe
    for step in range(1, min(lag, rows.size - 1) + 1):
        adjacent = (rows[step:] - rows[:-step]) == step
        cross = xe[step:][adjacent].T @ xe[:-step][adjacent]
        meat += (1.0 - step / (lag + 1.0)) * (cross + cross.T)
    bread = np.linalg.pinv(x.T @ x)
    return bread @ meat @ bread


def _valid_coefficients(theta: np.ndarray, fit: str = "sysid") -> bool:
    if fit == "sysid":
        return bool(0.0 < theta[0] < 1.0 and theta[1] > 0.0)
    return bool(theta[0] < 0.0 and theta[1] > 0.0)


def _data_problems(
    recordings: Sequence[MechanismRecording], pairs: SysIdPairs, kind: str, floor: float, units: str
) -> list[str]:
    """The one-sentence reasons these data cannot be fitted, found before any fit."""
    problems: list[str] = []
    unit_text = f"{units}/s"
    velocity_span = float(np.ptp(pairs.velocity)) if pairs.velocity.size else 0.0
    position_span = max((float(np.ptp(r.position)) for r in recordings if r.time_s.size), default=0.0)
    peak_volts = float(np.max(np.abs(pairs.voltage_v))) if pairs.voltage_v.size else 0.0
    moving_count = int(pairs.used.sum())
    if velocity_span == 0.0 and position_span == 0.0 and peak_volts >= _DEAD_ENCODER_VOLTS:
        problems.append(
            f"The encoder reads nothing: velocity and position never change while up to "
            f"{peak_volts:.1f} V is applied (check the encoder wiring and which signal is logged)."
        )
        return problems
    if moving_count < MINIMUM_MOVING_SAMPLES:
        peak_speed = float(np.max(np.abs(pairs.velocity))) if pairs.velocity.size else 0.0
        problems.append(
            f"Too little motion: only {moving_count} samples (with an even time step) move faster "
            f"than {floor:g} {unit_text} "
            f"(peak {peak_speed:.3g} {unit_text}, at least {MINIMUM_MOVING_SAMPLES} needed); "
            "apply more voltage or record for longer."
        )
        return problems
    v = pairs.velocity[pairs.used]
    volts = pairs.voltage_v[pairs.used]
    driven = np.abs(volts) >= 0.5
    if driven.sum() >= MINIMUM_MOVING_SAMPLES // 2:
        opposite = float(np.mean(np.sign(v[driven]) != np.sign(volts[driven])))
        if opposite > _BACKWARDS_FRACTION:
            problems.append(
                f"The encoder reads backwards: the velocity is opposite to the applied voltage in "
                f"{opposite * 100:.0f}% of moving samples (invert the encoder or the motor so that "
                "positive volts move it positive)."
            )
            return problems
    speeds = np.abs(v)
    if speeds.mean() > 0 and speeds.std() / speeds.mean() < _ONE_SPEED_VARIATION:
        problems.append(
            f"kS and kV cannot be separated: the mechanism only ran at about {speeds.mean():.3g} "
            f"{unit_text}, where a constant and a speed-proportional voltage look the same "
            "(vary the speed, for example with a quasistatic ramp)."
        )
    if kind in ("elevator", "arm") and (np.all(v > 0) or np.all(v < 0)):
        problems.append(
            "kS and kG cannot be separated: the mechanism only moved one way, so friction and "
            "gravity push the same way throughout (record it moving both up and down)."
        )
    segment_names = {name for rec in recordings for name, _, _ in rec.segments}
    if segment_names & set(SYSID_TESTS) and not segment_names & {"fast-forward", "fast-backward"}:
        problems.append(
            "No step test to pin kA: the recording has no fast-forward or fast-backward (dynamic) "
            "test, and a slow ramp barely accelerates the mechanism."
        )
    return problems


def _simulate_velocity(
    recordings: Sequence[MechanismRecording], gains: dict[str, float], kind: str, floor: float, angle_scale: float
) -> tuple[float | None, float | None]:
    """Noise-free simulation of every segment from its first velocity; R^2 and RMSE over moving rows."""
    ks, kv, ka = gains["kS"], gains["kV"], gains["kA"]
    kg = gains.get("kG", 0.0)
    offset = gains.get("offset_rad", 0.0)
    if not (ka > 0.0 and kv > 0.0):
        return None, None
    sims, meas = [], []
    for rec in recordings:
        for _, start, stop in rec.segments:
            t = rec.time_s[start:stop]
            v = rec.velocity[start:stop]
            volts = rec.voltage_v[start:stop]
            angle = rec.position[start:stop] * angle_scale
            if v.size < 2:
                continue
            sim = np.empty_like(v)
            sim[0] = v[0]
            for k in range(v.size - 1):
                dt = t[k + 1] - t[k]
                gravity = kg if kind == "elevator" else (kg * math.cos(angle[k] - offset) if kind == "arm" else 0.0)
                drive = volts[k] - gravity
                vk = sim[k]
                if vk == 0.0 and abs(drive) <= ks:
                    sim[k + 1] = 0.0  # static friction holds it
                    continue
                direction = math.copysign(1.0, vk) if vk != 0.0 else math.copysign(1.0, drive)
                target = (drive - ks * direction) / kv
                decay = math.exp(-kv * dt / ka) if dt > 0 else 1.0
                nxt = target + (vk - target) * decay
                if vk != 0.0 and nxt * vk < 0.0 and abs(drive) <= ks:
                    nxt = 0.0  # friction stops it, it does not reverse it
                sim[k + 1] = nxt
            keep = np.abs(v) > floor
            sims.append(sim[keep])
            meas.append(v[keep])
    if not sims:
        return None, None
    s = np.concatenate(sims)
    m = np.concatenate(meas)
    if m.size < 2 or not np.all(np.isfinite(s)):
        return None, None
    err = m - s
    sst = float(((m - m.mean()) ** 2).sum())
    r2 = 1.0 - float(err @ err) / sst if sst > 0 else None
    return r2, float(math.sqrt(float(err @ err) / m.size))


def fit_feedforward(
    recordings: Sequence[MechanismRecording],
    kind: str = "simple",
    motion_floor: float | None = None,
    angle_scale_to_rad: float = 1.0,
    name: str | None = None,
    fit: str = "sysid",
) -> FeedforwardFit:
    """Fit kS, kV, kA (and kG) over the pooled rows of ``recordings`` (both drivetrain sides together).

    ``angle_scale_to_rad`` converts an arm's position to radians (pi/180 for degrees). ``fit`` is
    ``"sysid"`` (SysId's discrete-time OLS, the default) or ``"accel"`` (the acceleration form).
    """
    if kind not in KINDS:
        raise ValueError(f"fit_feedforward.kind: must be one of {', '.join(KINDS)}, got {kind!r}")
    if fit not in FITS:
        raise ValueError(f"fit_feedforward.fit: must be one of {', '.join(FITS)}, got {fit!r}")
    if not recordings:
        raise ValueError("fit_feedforward.recordings: at least one recording is required")
    units = recordings[0].units
    floor = default_motion_floor(units) if motion_floor is None else float(motion_floor)
    label = name or recordings[0].name
    pairs = sysid_pairs(recordings, floor, angle_scale_to_rad)

    def refused(problems: list[str], count: int) -> FeedforwardFit:
        return FeedforwardFit(
            label, kind, units, {}, {}, {}, None, None, None, count, floor, tuple(problems), False, fit=fit
        )

    problems = _data_problems(recordings, pairs, kind, floor, units)
    if problems:
        return refused(problems, int(pairs.used.sum()))

    x, y, names = sysid_design(pairs, kind, fit)
    normalised = x / np.maximum(np.linalg.norm(x, axis=0), 1e-300)
    _, singular, vt = np.linalg.svd(normalised, full_matrices=False)
    if singular[-1] < _INSEPARABLE_SINGULAR_VALUE:
        weights = np.abs(vt[-1])
        first, second = (int(i) for i in np.argsort(weights)[::-1][:2])
        gain_a, gain_b = sorted({_GAIN_OF_COLUMN[names[first]], _GAIN_OF_COLUMN[names[second]]})
        return refused(
            [
                f"{gain_a} and {gain_b} cannot be separated: the {names[first]} and {names[second]} "
                "terms moved together throughout the recording (vary the speed and the voltage more)."
            ],
            int(y.size),
        )
    theta, cov, residual = sysid_ols(x, y)
    if not theta[1] > 0.0:
        return refused(
            [
                "No step test to pin kA: the fit gives a negative or infinite kA, so the recording "
                "never accelerated the mechanism enough to measure it (add a voltage step)."
            ],
            int(y.size),
        )
    if not (theta[0] < 1.0 if fit == "sysid" else theta[0] < 0.0):
        kv = (1.0 - theta[0]) / theta[1] if fit == "sysid" else -theta[0] / theta[1]
        return refused(
            [
                f"The fit gives a negative kV ({kv:.3g}), which no real mechanism "
                "has: the voltage and the velocity do not rise together (check the encoder sign and units)."
            ],
            int(y.size),
        )
    period = pairs.period_s
    if fit == "sysid" and not theta[0] > 0.0:
        return refused(
            [
                f"The sample period ({period * 1000:.3g} ms) is too long for this mechanism: it settles "
                "within one sample, so kA cannot be measured (record faster, e.g. every 5-10 ms)."
            ],
            int(y.size),
        )
    gains, ols_sigmas = _gains_from(theta, cov, period, kind, fit)
    rows = pairs.row[pairs.used if fit == "sysid" else pairs.used_accel]
    lag = max(_MINIMUM_LAG_ROWS, int(round(_RESIDUAL_MEMORY_S / period)))
    sigmas = _gains_from(theta, robust_covariance(x, residual, rows, lag), period, kind, fit)[1]

    # How much the gains move with the motion floor: half the spread over floor/2 and 2*floor.
    spread: dict[str, list[float]] = {k: [v] for k, v in gains.items()}
    for scale in (0.5, 2.0):
        other = sysid_pairs(recordings, floor * scale, angle_scale_to_rad)
        if other.used.sum() < MINIMUM_MOVING_SAMPLES:
            continue
        xo, yo, _ = sysid_design(other, kind, fit)
        theta_o, cov_o, _ = sysid_ols(xo, yo)
        if _valid_coefficients(theta_o, fit):
            for k, v in _gains_from(theta_o, cov_o, other.period_s, kind, fit)[0].items():
                spread[k].append(v)
    for k in sigmas:
        sigmas[k] = math.hypot(sigmas[k], 0.5 * (max(spread[k]) - min(spread[k])))

    warnings: list[str] = []
    ka_relative = sigmas["kA"] / gains["kA"]
    if ka_relative > _KA_UNUSABLE_RELATIVE:
        return refused(
            [
                f"No step test to pin kA: kA = {gains['kA']:.3g} +/- {sigmas['kA']:.2g}, because the "
                "recording barely accelerates the mechanism (add a dynamic, voltage-step test)."
            ],
            int(y.size),
        )
    pinned = {}
    for k in ("kS", "kV", "kA", "kG"):
        if k not in gains:
            continue
        allowance = _PINNED_RELATIVE * abs(gains[k])
        if k in ("kS", "kG"):
            allowance = max(allowance, _PINNED_ABSOLUTE_V)
        pinned[k] = sigmas[k] <= allowance
        if not pinned[k]:
            warnings.append(
                f"{k} is not pinned down: {gains[k]:.4g} +/- {sigmas[k]:.2g} "
                "(it moves with the motion floor or the noise; treat it as a rough value)."
            )
    # The one-step change per second, measured and predicted: residual / T is its error (for the
    # acceleration form, the acceleration itself).
    scale = period if fit == "sysid" else 1.0
    change = (y - x[:, 0]) / period if fit == "sysid" else y
    centred = change - change.mean()
    sst = float(centred @ centred)
    r2_accel = 1.0 - float(residual @ residual) / scale**2 / sst if sst > 0.0 else None
    r2_velocity, rmse_velocity = _simulate_velocity(recordings, gains, kind, floor, angle_scale_to_rad)
    return FeedforwardFit(
        mechanism=label,
        kind=kind,
        units=units,
        gains=gains,
        sigmas=sigmas,
        pinned=pinned,
        r2_accel=r2_accel,
        r2_velocity=r2_velocity,
        rmse_velocity=rmse_velocity,
        sample_count=int(y.size),
        motion_floor=floor,
        warnings=tuple(warnings),
        fitted=True,
        ols_sigmas=ols_sigmas,
        rmse_one_step=float(math.sqrt(float(residual @ residual) / residual.size)) if fit == "sysid" else None,
        period_s=period,
        fit=fit,
    )


def fit_battery(recording: MechanismRecording) -> BatteryFit | None:
    """Battery resistance from the recording's battery voltage and current, when both exist.

    Only the mechanism's own current is recorded, so the other loads count as noise; ``None``
    when either signal is missing or the current never varies by 5 A.
    """
    if recording.battery_v is None or recording.current_a is None:
        return None
    volts = recording.battery_v
    amps = recording.current_a
    ok = np.isfinite(volts) & np.isfinite(amps)
    if ok.sum() < 50:
        return None
    spread = float(np.ptp(amps[ok]))
    if spread < 5.0:
        return None
    x = np.column_stack([np.ones(int(ok.sum())), -amps[ok]])
    theta, *_ = np.linalg.lstsq(x, volts[ok], rcond=None)
    residual = volts[ok] - x @ theta
    s2 = float(residual @ residual) / max(1, int(ok.sum()) - 2)
    cov = s2 * np.linalg.pinv(x.T @ x)
    return BatteryFit(
        open_circuit_v=float(theta[0]),
        resistance_ohm=float(theta[1]),
        resistance_sigma_ohm=float(math.sqrt(max(0.0, cov[1, 1]))),
        current_spread_a=spread,
        sample_count=int(ok.sum()),
        note="from this mechanism's current only; other loads on the battery count as noise",
    )


def fit_drivetrain(
    sides: Sequence[MechanismRecording],
    motion_floor: float | None = None,
    name: str | None = None,
    fit: str = "sysid",
) -> FeedforwardFit:
    """Both drivetrain sides pooled into one fit, with each side's own fit in ``sides``."""
    pooled = fit_feedforward(sides, "simple", motion_floor, name=name or sides[0].name.rsplit(" ", 1)[0], fit=fit)
    per_side = {(rec.side or rec.name): fit_feedforward([rec], "simple", motion_floor, fit=fit) for rec in sides}
    warnings = list(pooled.warnings)
    for side, side_fit in per_side.items():
        warnings += [f"{side} side: {w[0].lower()}{w[1:]}" for w in side_fit.warnings]
    return FeedforwardFit(
        mechanism=pooled.mechanism,
        kind="drivetrain",
        units=pooled.units,
        gains=pooled.gains,
        sigmas=pooled.sigmas,
        pinned=pooled.pinned,
        r2_accel=pooled.r2_accel,
        r2_velocity=pooled.r2_velocity,
        rmse_velocity=pooled.rmse_velocity,
        sample_count=pooled.sample_count,
        motion_floor=pooled.motion_floor,
        warnings=tuple(warnings),
        fitted=pooled.fitted,
        sides=per_side,
        ols_sigmas=pooled.ols_sigmas,
        rmse_one_step=pooled.rmse_one_step,
        period_s=pooled.period_s,
        fit=fit,
    )
