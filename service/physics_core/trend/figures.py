"""Per-recording figures that are not feedforward gains: the battery's internal resistance and what
the service sees of a drivetrain without motor voltages. Each comes with a 1-sigma uncertainty from
the recording's own scatter, measured over contiguous blocks (neighbouring rows are alike, so the
rows' own spread would be far too small)."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from physics_core.trend.event import Figure

__all__ = [
    "BLOCKS",
    "MINIMUM_CURRENT_SPREAD_A",
    "SPEED_FLOOR_MPS",
    "battery_figures",
    "block_estimate",
    "drivetrain_figures",
]

#: Contiguous blocks a recording is cut into for a figure's uncertainty.
BLOCKS = 8
#: The battery fit needs the load to vary by this much (a steady current cannot separate V0 and R).
MINIMUM_CURRENT_SPREAD_A = 20.0
#: Wheel-versus-IMU disagreement is read only above this speed, where a wheel radius shows.
SPEED_FLOOR_MPS = 1.0
_MINIMUM_ROWS = 50


def block_estimate(values: np.ndarray, statistic: Callable[[np.ndarray], float], blocks: int = BLOCKS) -> Figure | None:
    """``statistic`` of ``values`` with the spread of its value over ``blocks`` contiguous blocks as
    the uncertainty (the standard error of their mean), or ``None`` with too few rows."""
    values = np.asarray(values, dtype=float)
    if values.size < max(_MINIMUM_ROWS, 4 * blocks):
        return None
    per_block = np.array([statistic(part) for part in np.array_split(values, blocks)])
    sigma = float(np.std(per_block, ddof=1) / math.sqrt(blocks))
    value = float(statistic(values))
    if not (math.isfinite(value) and math.isfinite(sigma)):
        return None
    return Figure(value, max(sigma, 1e-12))


def battery_figures(volts_v: np.ndarray, amps_a: np.ndarray) -> tuple[dict[str, Figure], str | None]:
    """``V = V0 - I R`` by least squares over aligned battery-voltage and total-current rows: the
    resistance and open-circuit voltage, each with its uncertainty from the fit over blocks; or no
    figures and the reason."""
    ok = np.isfinite(volts_v) & np.isfinite(amps_a)
    volts, amps = np.asarray(volts_v)[ok], np.asarray(amps_a)[ok]
    if volts.size < max(_MINIMUM_ROWS, 4 * BLOCKS):
        return {}, f"battery: {volts.size} rows with both voltage and current, expected at least {_MINIMUM_ROWS}"
    spread = float(np.percentile(amps, 95) - np.percentile(amps, 5))
    if spread < MINIMUM_CURRENT_SPREAD_A:
        return {}, (f"battery: the current varied by {spread:.0f} A, expected at least "
                    f"{MINIMUM_CURRENT_SPREAD_A:.0f} A to tell the resistance from the open-circuit voltage")

    def fit(v: np.ndarray, i: np.ndarray) -> tuple[float, float]:
        design = np.column_stack([np.ones_like(i), -i])
        theta, *_ = np.linalg.lstsq(design, v, rcond=None)
        return float(theta[0]), float(theta[1])

    v0, r = fit(volts, amps)
    parts = [fit(v, i) for v, i in zip(np.array_split(volts, BLOCKS), np.array_split(amps, BLOCKS)) if np.ptp(i) > 1.0]
    if len(parts) < 3:
        return {}, "battery: too few stretches of varying current to measure the resistance's uncertainty"
    v0s, rs = np.array(parts).T
    scale = 1.0 / math.sqrt(len(parts))
    return {
        "resistance_ohm": Figure(r, max(float(np.std(rs, ddof=1)) * scale, 1e-9)),
        "open_circuit_v": Figure(v0, max(float(np.std(v0s, ddof=1)) * scale, 1e-9)),
    }, None


def drivetrain_figures(
    speed_mps: np.ndarray | None,
    disagreement_mps: np.ndarray | None,
    slip_factor: np.ndarray | None,
    traction_usage: np.ndarray | None,
) -> dict[str, Figure]:
    """What the service publishes of a drivetrain, reduced per recording (rows of the daemon's own
    output topics, on one time base): the wheel-versus-IMU disagreement as a share of the speed
    while moving faster than ``SPEED_FLOOR_MPS`` (a worn tread or a wrong wheel radius), the mean
    slip score while moving, and the peak traction use (its 99th percentile, not one spike)."""
    figures: dict[str, Figure] = {}
    moving = None
    if speed_mps is not None:
        moving = np.isfinite(speed_mps) & (np.abs(speed_mps) > SPEED_FLOOR_MPS)
    if moving is not None and disagreement_mps is not None:
        ratio = np.abs(disagreement_mps[moving]) / np.abs(speed_mps[moving])
        fig = block_estimate(ratio[np.isfinite(ratio)], np.median)
        if fig is not None:
            figures["wheel_imu_disagreement"] = fig
    if moving is not None and slip_factor is not None:
        fig = block_estimate(slip_factor[moving & np.isfinite(slip_factor)], np.mean)
        if fig is not None:
            figures["slip_mean"] = fig
    if traction_usage is not None:
        usage = traction_usage[np.isfinite(traction_usage)]
        fig = block_estimate(usage, lambda u: float(np.percentile(u, 99)))
        if fig is not None:
            figures["traction_peak"] = fig
    return figures
