"""The offline feedforward fit behind ``physics-core identify``: SysId's OLS, plus honest refusals.

The fit is WPILib SysId's (since sysid PR #305): ordinary least squares with the acceleration as
the dependent variable,

    a = alpha v + beta V + gamma sign(v)  [+ delta]                 (elevator)
                                          [+ delta cos(q) + eps sin(q)]   (arm)

giving ``kS = -gamma/beta``, ``kV = -alpha/beta``, ``kA = 1/beta``, elevator ``kG = -delta/beta``
and arm ``kG = hypot(delta, eps)/beta`` with the gravity term ``kG cos(q - offset)``,
``offset = atan2(-eps, -delta)``. The acceleration is the central difference of the velocity inside
each test segment; rows slower than the motion floor are left out (sign(v) means nothing there).
Gains are in volts per the recording's own units: V/(rad/s) and V/(rad/s^2) for a SysId file in
radians (``per_rotation`` gives the V per rotation/s figures too).

Uncertainties are the OLS standard errors carried through to the gains (delta method), combined in
quadrature with half the spread of the gains when the motion floor is halved and doubled: the
OLS error assumes independent noise, and on real data the floor moves kS more than that. A gain is
*pinned down* when that uncertainty is at most 10% of it (for kS and kG: or at most 0.01 V).

Fit quality is what SysId users read: the acceleration R^2 (mean-centred; SysId's own is not
centred, and it "rarely goes above 0.5"), and the R^2 and RMSE of a noise-free simulation of the
velocity with the fitted gains, started from each segment's first measured velocity.

When the data cannot be fitted, no gains are returned, only ``warnings``: one sentence per problem
(an encoder that reads nothing or reads backwards, too little motion, no step test to pin kA, two
gains the data cannot tell apart).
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
    "FeedforwardFit",
    "KINDS",
    "default_motion_floor",
    "fit_battery",
    "fit_drivetrain",
    "fit_feedforward",
    "gains_from_coefficients",
    "prepare_rows",
    "regression_rows",
]

KINDS = ("simple", "elevator", "arm")

#: Motion floor (velocity units/s) by unit when none is given; rad/s follows the real-data check.
_DEFAULT_FLOOR = {"rad": 0.5, "rot": 0.08, "deg": 3.0, "m": 0.02, "ft": 0.07, "in": 0.8}
_FALLBACK_FLOOR = 0.05
MINIMUM_MOVING_SAMPLES = 100
_PINNED_RELATIVE = 0.10
_PINNED_ABSOLUTE_V = 0.01
_KA_UNUSABLE_RELATIVE = 0.5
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
class _Rows:
    velocity: np.ndarray
    voltage_v: np.ndarray
    acceleration: np.ndarray
    angle_rad: np.ndarray
    moving: np.ndarray  # mask over the rows: fast enough and with a finite acceleration


def default_motion_floor(units: str) -> float:
    return _DEFAULT_FLOOR.get(units, _FALLBACK_FLOOR)


def prepare_rows(
    recordings: Sequence[MechanismRecording], motion_floor: float, angle_scale_to_rad: float = 1.0
) -> _Rows:
    """Central-difference accelerations inside each segment, pooled over the recordings."""
    parts = []
    for rec in recordings:
        for _, start, stop in rec.segments:
            t = rec.time_s[start:stop]
            v = rec.velocity[start:stop]
            a = np.full(v.shape, np.nan)
            if v.size >= 3:
                dt = t[2:] - t[:-2]
                with np.errstate(divide="ignore", invalid="ignore"):
                    a[1:-1] = np.where(dt > 0.0, (v[2:] - v[:-2]) / dt, np.nan)
            parts.append((v, rec.voltage_v[start:stop], a, rec.position[start:stop] * angle_scale_to_rad))
    velocity = np.concatenate([p[0] for p in parts]) if parts else np.empty(0)
    voltage = np.concatenate([p[1] for p in parts]) if parts else np.empty(0)
    accel = np.concatenate([p[2] for p in parts]) if parts else np.empty(0)
    angle = np.concatenate([p[3] for p in parts]) if parts else np.empty(0)
    moving = (np.abs(velocity) > motion_floor) & np.isfinite(accel)
    return _Rows(velocity, voltage, accel, angle, moving)


def regression_rows(
    recordings: Sequence[MechanismRecording],
    kind: str = "simple",
    motion_floor: float | None = None,
    angle_scale_to_rad: float = 1.0,
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The exact rows the fit uses: regressor matrix, accelerations and the column names."""
    floor = default_motion_floor(recordings[0].units) if motion_floor is None else float(motion_floor)
    rows = prepare_rows(recordings, floor, angle_scale_to_rad)
    x, names = _design(rows, kind, rows.moving)
    return x, rows.acceleration[rows.moving], names


def gains_from_coefficients(theta: Sequence[float], kind: str = "simple") -> dict[str, float]:
    """kS, kV, kA (and kG) from the SysId regression's coefficients (alpha, beta, gamma, ...)."""
    theta_arr = np.asarray(theta, dtype=float)
    return _gains_from(theta_arr, np.zeros((theta_arr.size, theta_arr.size)), kind)[0]


def _design(rows: _Rows, kind: str, mask: np.ndarray) -> tuple[np.ndarray, list[str]]:
    v = rows.velocity[mask]
    columns = [v, rows.voltage_v[mask], np.sign(v)]
    names = ["velocity", "voltage", "sign"]
    if kind == "elevator":
        columns.append(np.ones_like(v))
        names.append("gravity")
    elif kind == "arm":
        columns += [np.cos(rows.angle_rad[mask]), np.sin(rows.angle_rad[mask])]
        names += ["gravity cos", "gravity sin"]
    return np.column_stack(columns), names


_GAIN_OF_COLUMN = {"velocity": "kV", "voltage": "kA", "sign": "kS", "gravity": "kG", "gravity cos": "kG", "gravity sin": "kG"}


def _gains_from(theta: np.ndarray, cov: np.ndarray, kind: str) -> tuple[dict[str, float], dict[str, float]]:
    alpha, beta, gamma = theta[0], theta[1], theta[2]
    gains = {"kS": -gamma / beta, "kV": -alpha / beta, "kA": 1.0 / beta}
    grads = {
        "kS": np.array([0.0, gamma / beta**2, -1.0 / beta]),
        "kV": np.array([-1.0 / beta, alpha / beta**2, 0.0]),
        "kA": np.array([0.0, -1.0 / beta**2, 0.0]),
    }
    p = theta.size
    full = {k: np.concatenate([g, np.zeros(p - 3)]) for k, g in grads.items()}
    if kind == "elevator":
        delta = theta[3]
        gains["kG"] = -delta / beta
        g = np.zeros(p)
        g[1], g[3] = delta / beta**2, -1.0 / beta
        full["kG"] = g
    elif kind == "arm":
        delta, eps = theta[3], theta[4]
        h = math.hypot(delta, eps)
        gains["kG"] = h / beta
        gains["offset_rad"] = math.atan2(-eps, -delta)
        g = np.zeros(p)
        if h > 0.0:
            g[1], g[3], g[4] = -h / beta**2, delta / (h * beta), eps / (h * beta)
        full["kG"] = g
        o = np.zeros(p)
        if h > 0.0:
            o[3], o[4] = eps / h**2, -delta / h**2
        full["offset_rad"] = o
    sigmas = {k: float(math.sqrt(max(0.0, g @ cov @ g))) for k, g in full.items()}
    return {k: float(v) for k, v in gains.items()}, sigmas


def _ols(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    theta, *_ = np.linalg.lstsq(x, y, rcond=None)
    residual = y - x @ theta
    dof = max(1, x.shape[0] - x.shape[1])
    s2 = float(residual @ residual) / dof
    cov = s2 * np.linalg.pinv(x.T @ x)
    centred = y - y.mean()
    sst = float(centred @ centred)
    r2 = 1.0 - float(residual @ residual) / sst if sst > 0.0 else float("nan")
    return theta, cov, r2


def _data_problems(
    recordings: Sequence[MechanismRecording], rows: _Rows, kind: str, floor: float, units: str
) -> list[str]:
    """The one-sentence reasons these data cannot be fitted, found before any fit."""
    problems: list[str] = []
    unit_text = f"{units}/s"
    velocity_span = float(np.ptp(rows.velocity)) if rows.velocity.size else 0.0
    position_span = max((float(np.ptp(r.position)) for r in recordings if r.time_s.size), default=0.0)
    peak_volts = float(np.max(np.abs(rows.voltage_v))) if rows.voltage_v.size else 0.0
    moving_count = int(rows.moving.sum())
    if velocity_span == 0.0 and position_span == 0.0 and peak_volts >= _DEAD_ENCODER_VOLTS:
        problems.append(
            f"The encoder reads nothing: velocity and position never change while up to "
            f"{peak_volts:.1f} V is applied (check the encoder wiring and which signal is logged)."
        )
        return problems
    if moving_count < MINIMUM_MOVING_SAMPLES:
        peak_speed = float(np.max(np.abs(rows.velocity))) if rows.velocity.size else 0.0
        problems.append(
            f"Too little motion: only {moving_count} samples move faster than {floor:g} {unit_text} "
            f"(peak {peak_speed:.3g} {unit_text}, at least {MINIMUM_MOVING_SAMPLES} needed); "
            "apply more voltage or record for longer."
        )
        return problems
    v = rows.velocity[rows.moving]
    volts = rows.voltage_v[rows.moving]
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
) -> FeedforwardFit:
    """Fit kS, kV, kA (and kG) over the pooled rows of ``recordings`` (both drivetrain sides together).

    ``angle_scale_to_rad`` converts an arm's position to radians (pi/180 for degrees).
    """
    if kind not in KINDS:
        raise ValueError(f"fit_feedforward.kind: must be one of {', '.join(KINDS)}, got {kind!r}")
    if not recordings:
        raise ValueError("fit_feedforward.recordings: at least one recording is required")
    units = recordings[0].units
    floor = default_motion_floor(units) if motion_floor is None else float(motion_floor)
    label = name or recordings[0].name
    rows = prepare_rows(recordings, floor, angle_scale_to_rad)

    def refused(problems: list[str], count: int) -> FeedforwardFit:
        return FeedforwardFit(label, kind, units, {}, {}, {}, None, None, None, count, floor, tuple(problems), False)

    problems = _data_problems(recordings, rows, kind, floor, units)
    if problems:
        return refused(problems, int(rows.moving.sum()))

    x, names = _design(rows, kind, rows.moving)
    y = rows.acceleration[rows.moving]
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
    theta, cov, r2_accel = _ols(x, y)
    if not theta[1] > 0.0:
        return refused(
            [
                "No step test to pin kA: the fit gives a negative or infinite kA, so the recording "
                "never accelerated the mechanism enough to measure it (add a voltage step)."
            ],
            int(y.size),
        )
    gains, sigmas = _gains_from(theta, cov, kind)
    if gains["kV"] <= 0.0:
        return refused(
            [
                f"The fit gives a negative kV ({gains['kV']:.3g}), which no real mechanism has: the "
                "voltage and the velocity do not rise together (check the encoder sign and units)."
            ],
            int(y.size),
        )

    # How much the gains move with the motion floor: half the spread over floor/2 and 2*floor.
    spread: dict[str, list[float]] = {k: [v] for k, v in gains.items()}
    for scale in (0.5, 2.0):
        other = prepare_rows(recordings, floor * scale, angle_scale_to_rad)
        if other.moving.sum() < MINIMUM_MOVING_SAMPLES:
            continue
        xo, _ = _design(other, kind, other.moving)
        theta_o, cov_o, _ = _ols(xo, other.acceleration[other.moving])
        if theta_o[1] > 0.0:
            for k, v in _gains_from(theta_o, cov_o, kind)[0].items():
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
    sides: Sequence[MechanismRecording], motion_floor: float | None = None, name: str | None = None
) -> FeedforwardFit:
    """Both drivetrain sides pooled into one fit, with each side's own fit in ``sides``."""
    pooled = fit_feedforward(sides, "simple", motion_floor, name=name or sides[0].name.rsplit(" ", 1)[0])
    per_side = {(rec.side or rec.name): fit_feedforward([rec], "simple", motion_floor) for rec in sides}
    warnings = list(pooled.warnings)
    for side, fit in per_side.items():
        warnings += [f"{side} side: {w[0].lower()}{w[1:]}" for w in fit.warnings]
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
    )
