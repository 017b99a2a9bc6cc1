"""Each finding's signature: the residual before and after the correction, binned against the
variable its physics depends on (arm angle for a centre-of-mass offset, direction of motion for
friction, speed for drag, torque-producing voltage or current for a current limit, time since a
reversal for backlash, the shift that best aligns command and response for a delay).

A student reads it as "the residual was this big here and is gone after": the before curve has
the effect's shape, the after curve is flat near zero. Pure: arrays in, numbers out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from physics_core.mismatch.simulate import MechanismModel, Prepared

__all__ = ["Signature", "signature"]

BINS = 8
#: Shifts a delay's signature is tried over, seconds.
LAG_GRID_S = tuple(round(0.01 * k, 3) for k in range(0, 21))


@dataclass(frozen=True)
class Signature:
    """Residual (real - simulated velocity) before and after, per bin of ``variable``."""

    effect: str
    variable: str
    variable_unit: str
    centres: tuple[float, ...]
    labels: tuple[str, ...]
    counts: tuple[int, ...]
    before_mean: tuple[float, ...]
    after_mean: tuple[float, ...]
    before_rms: tuple[float, ...]
    after_rms: tuple[float, ...]


def _variable(effect: str, prep: Prepared, model: MechanismModel, units: str) -> tuple[str, str, np.ndarray, bool]:
    """(name, unit, values per row, categorical) of what ``effect``'s physics depends on."""
    data = prep.data
    v = prep.velocity_s
    if effect in ("gravity", "gravity_offset"):
        if model.kind == "arm":
            return "arm angle", "deg", np.degrees(data.position * data.angle_rad_per_unit), False
        return "position", units, data.position.astype(float), False
    if effect == "coulomb_friction":
        direction = np.where(np.abs(v) <= prep.motion_floor, 0.0, np.sign(v))
        return "direction of motion", "", direction, True
    if effect in ("viscous_friction", "quadratic_drag", "gain"):
        return "speed", f"{units}/s", np.abs(v), False
    if effect == "current_limit":
        if prep.current_s is not None:
            return "current", "A", np.abs(prep.current_s), False
        return "torque-producing voltage", "V", np.abs(prep.voltage_s - model.kV * v), False
    if effect == "battery_sag" and prep.current_s is not None:
        return "current", "A", np.abs(prep.current_s), False
    if effect == "backlash":
        return "time since a reversal", "s", _time_since_reversal(prep), False
    return "acceleration", f"{units}/s^2", np.abs(prep.accel_s), False


def _time_since_reversal(prep: Prepared) -> np.ndarray:
    out = np.full(len(prep.data), np.nan)
    clear = np.abs(prep.velocity_s) > 3.0 * prep.motion_floor
    t = prep.data.time_s
    for _, start, stop in prep.data.segments:
        last_sign, last_t = 0.0, math.nan
        for k in range(start, stop):
            if clear[k]:
                sign = 1.0 if prep.velocity_s[k] > 0 else -1.0
                if last_sign != 0.0 and sign != last_sign:
                    last_t = float(t[k])
                last_sign = sign
            if math.isfinite(last_t):
                out[k] = float(t[k]) - last_t
    return out


def _stats(r: np.ndarray) -> tuple[float, float]:
    r = r[np.isfinite(r)]
    if r.size == 0:
        return math.nan, math.nan
    return float(np.mean(r)), float(np.sqrt(np.mean(r * r)))


def signature(
    effect: str,
    prep: Prepared,
    model: MechanismModel,
    before: np.ndarray,
    after: np.ndarray,
    units: str,
) -> Signature:
    """Bin the held-out residuals ``real - before`` and ``real - after`` for ``effect``."""
    rows = prep.heldout & np.isfinite(before) & np.isfinite(after)
    r_before = prep.velocity_s - before
    r_after = prep.velocity_s - after
    if effect == "latency":
        return _lag_signature(prep, before, after, rows)
    name, unit, x, categorical = _variable(effect, prep, model, units)
    rows = rows & np.isfinite(x)
    xs = x[rows]
    if categorical:
        edges_labels = [(-1.0, "backward"), (0.0, "at rest"), (1.0, "forward")]
        groups = [(xs == value, label, value) for value, label in edges_labels]
    else:
        if xs.size == 0:
            groups = []
        else:
            edges = np.unique(np.quantile(xs, np.linspace(0.0, 1.0, BINS + 1)))
            groups = []
            for i in range(len(edges) - 1):
                last = i == len(edges) - 2
                inside = (xs >= edges[i]) & ((xs <= edges[i + 1]) if last else (xs < edges[i + 1]))
                groups.append((inside, f"{edges[i]:.3g} to {edges[i + 1]:.3g}", 0.5 * (edges[i] + edges[i + 1])))
    rb, ra = r_before[rows], r_after[rows]
    centres, labels, counts, bm, am, bs, as_ = [], [], [], [], [], [], []
    for mask, label, centre in groups:
        if not np.any(mask):
            continue
        mb, sb = _stats(rb[mask])
        ma, sa = _stats(ra[mask])
        centres.append(float(centre))
        labels.append(label)
        counts.append(int(mask.sum()))
        bm.append(mb)
        am.append(ma)
        bs.append(sb)
        as_.append(sa)
    return Signature(effect, name, unit, tuple(centres), tuple(labels), tuple(counts), tuple(bm), tuple(am), tuple(bs), tuple(as_))


def _lag_signature(prep: Prepared, before: np.ndarray, after: np.ndarray, rows: np.ndarray) -> Signature:
    """For a delay: the residual RMS when each simulation is moved later by a trial shift.

    Before the correction the lowest RMS sits at the delay; after it, at zero.
    """
    t = prep.data.time_s
    centres, labels, counts, bm, am, bs, as_ = [], [], [], [], [], [], []
    for lag in LAG_GRID_S:
        shifted_b = np.full_like(before, np.nan)
        shifted_a = np.full_like(after, np.nan)
        for _, start, stop in prep.data.segments:
            ts = t[start:stop]
            for src, dst in ((before, shifted_b), (after, shifted_a)):
                seg = src[start:stop]
                ok = np.isfinite(seg)
                if ok.sum() < 2:
                    continue
                moved = np.interp(ts - lag, ts[ok], seg[ok], left=np.nan, right=np.nan)
                moved[~ok] = np.nan
                dst[start:stop] = moved
        use = rows & np.isfinite(shifted_b) & np.isfinite(shifted_a)
        mb, sb = _stats(prep.velocity_s[use] - shifted_b[use])
        ma, sa = _stats(prep.velocity_s[use] - shifted_a[use])
        centres.append(float(lag))
        labels.append(f"{lag * 1e3:.0f} ms")
        counts.append(int(use.sum()))
        bm.append(mb)
        am.append(ma)
        bs.append(sb)
        as_.append(sa)
    return Signature(
        "latency", "shift of the simulation", "s", tuple(centres), tuple(labels), tuple(counts),
        tuple(bm), tuple(am), tuple(bs), tuple(as_),
    )
