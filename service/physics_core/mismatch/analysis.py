"""The pipeline: baseline, locate, name, model and show, as one result that renderers read.

``analyse(real, baseline)`` is pure: arrays and a baseline in, a ``MismatchResult`` out. The JSON,
HTML, PNG and wpilog views are in ``report.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from physics_core.mismatch.baseline import BaselineFit
from physics_core.mismatch.effects import Effect, default_library
from physics_core.mismatch.locate import NoiseFloor, Window, locate, noise_floor, timeline
from physics_core.mismatch.selector import EXPLAINED_ENOUGH, EffectFit, Indistinguishable, select
from physics_core.mismatch.signature import Signature, signature
from physics_core.mismatch.simulate import MechanismData, MechanismModel, Prepared, prepare, simulate_rows

__all__ = ["MismatchResult", "analyse", "verdict_text"]


@dataclass(frozen=True)
class MismatchResult:
    """Everything the report says, plus the traces it plots (one entry per real row)."""

    mechanism: str
    units: str
    baseline: MechanismModel
    baseline_source: str
    baseline_rmse: float
    baseline_heldout_rmse: float
    floor: NoiseFloor
    windows: tuple[Window, ...]
    shared_condition: str
    findings: tuple[EffectFit, ...]
    indistinguishable: tuple[Indistinguishable, ...]
    corrected: MechanismModel
    corrected_rmse: float
    corrected_heldout_rmse: float
    verdict: str
    not_applicable: dict[str, str]
    time_s: np.ndarray
    voltage_v: np.ndarray
    real_velocity: np.ndarray
    sim_velocity: np.ndarray
    corrected_velocity: np.ndarray
    heldout: np.ndarray
    segments: tuple[tuple[str, int, int], ...] = ()
    explained_excess: float = 0.0
    signatures: tuple[Signature, ...] = ()
    position_units: str = ""
    #: Corrections applied that are not physics (a logger's sample skew), by name.
    nuisances: dict[str, dict[str, float]] = field(default_factory=dict)

    @property
    def improvement(self) -> float:
        if not self.baseline_heldout_rmse > 0:
            return 0.0
        return 1.0 - self.corrected_heldout_rmse / self.baseline_heldout_rmse


def _rmse(measured: np.ndarray, predicted: np.ndarray, rows: np.ndarray | None = None) -> float:
    ok = np.isfinite(predicted) if rows is None else rows & np.isfinite(predicted)
    r = measured[ok] - predicted[ok]
    return float(np.sqrt(np.mean(r * r))) if r.size else math.nan


def _count_word(n: int) -> str:
    return {1: "one", 2: "two", 3: "three", 4: "four"}.get(n, str(n))


def verdict_text(
    findings: tuple[EffectFit, ...],
    lookalikes: tuple[Indistinguishable, ...],
    floor: NoiseFloor,
    explained_excess: float = 1.0,
    velocity_units: str = "",
) -> str:
    """What was found, in plain words: the effects, what share of the excess over noise they
    explain, what could not be told apart, or that nothing material was left."""
    parts = []
    unit = f" {velocity_units}" if velocity_units else ""
    if findings:
        noun = "effect" if len(findings) == 1 else "effects"
        parts.append(f"{_count_word(len(findings))} {noun} found: " + ", ".join(f.effect for f in findings))
    for pair in lookalikes:
        a, b = pair.effects
        parts.append(f"{a} and {b} cannot be told apart on this data; to separate them, {pair.experiment}")
    if not parts:
        return (
            f"nothing material: the simulation matches the real recording within its noise floor "
            f"({floor.sigma:.3g}{unit}) or by less than the smallest effect that matters"
        )
    text = "; ".join(parts)
    if findings:
        share = max(0.0, min(1.0, explained_excess))
        subject = "It explains" if len(findings) == 1 else "Together they explain"
        text += f". {subject} {share:.0%} of the error above the noise floor"
        if share < EXPLAINED_ENOUGH:
            text += (
                "; the rest is a difference these effects do not describe (a wrong motor, gear "
                "ratio or mass in the baseline, or physics outside the vocabulary), so check the "
                "simulation's constants before trusting the findings alone"
            )
    return text


def analyse(
    real: MechanismData,
    baseline: BaselineFit,
    library: tuple[Effect, ...] | None = None,
    max_effects: int = 4,
    progress: Callable[[str], None] | None = None,
) -> MismatchResult:
    """Compare ``baseline`` (the simulation's physics) with the ``real`` recording."""
    prep: Prepared = prepare(real)
    if int(prep.fit_rows.sum()) < 10:
        raise ValueError(
            f"real recording {real.name}: only {int(prep.fit_rows.sum())} moving rows, expected at least 10"
        )
    floor = noise_floor(prep, baseline.sim, baseline.model if baseline.sim is not None else None)
    model = baseline.model
    sim_all, _residual, windows, shared = locate(prep, model, floor)
    selection = select(library or default_library(), prep, model, floor, max_effects=max_effects, progress=progress)
    corrected_all = simulate_rows(selection.model, prep, "all")
    signatures = tuple(
        signature(f.effect, prep, model, sim_all, corrected_all, real.units) for f in selection.findings
    )
    return MismatchResult(
        mechanism=real.name,
        units=real.units,
        baseline=model,
        baseline_source=baseline.source,
        baseline_rmse=_rmse(prep.velocity_s, sim_all),
        baseline_heldout_rmse=selection.baseline_heldout_rmse,
        floor=floor,
        windows=windows,
        shared_condition=shared,
        findings=selection.findings,
        indistinguishable=selection.indistinguishable,
        corrected=selection.model,
        corrected_rmse=_rmse(prep.velocity_s, corrected_all),
        corrected_heldout_rmse=selection.heldout_rmse,
        verdict=verdict_text(
            selection.findings, selection.indistinguishable, floor, selection.explained_excess, f"{real.units}/s"
        ),
        not_applicable=selection.not_applicable,
        time_s=timeline(prep),
        voltage_v=real.voltage_v,
        real_velocity=prep.velocity_s,
        sim_velocity=sim_all,
        corrected_velocity=corrected_all,
        heldout=prep.heldout,
        segments=real.segments,
        explained_excess=selection.explained_excess,
        signatures=signatures,
        position_units=real.units,
        nuisances=selection.nuisances,
    )
