"""Renderers over a ``MismatchResult``: the contract's JSON, the HTML page and its PNG plots, and
the series of the corrected simulation for ``corrected.wpilog``.

The result is data; everything here only reads it (the pure finder is ``physics_core.mismatch``;
this module writes files, so it is an adapter). Figures a person reads carry three significant
figures and their units. matplotlib is an optional extra (``pip install 'physics-core[report]'``),
imported only when plots are drawn.
"""

from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np

from physics_core.mismatch.analysis import MismatchResult
from physics_core.mismatch.signature import Signature

__all__ = ["ReportError", "to_json", "wpilog_series", "write_report", "console_summary"]


class ReportError(Exception):
    """A report that cannot be written; the message is one line."""


def _num(x: float, digits: int = 6) -> float | None:
    """A finite float rounded for the JSON, or ``None`` (JSON has no NaN)."""
    if x is None or not math.isfinite(x):
        return None
    return float(f"{x:.{digits}g}")


def _params(params: dict[str, float]) -> dict[str, float | None]:
    return {k: _num(v) for k, v in params.items()}


def _g3(x: float | None) -> str:
    """Three significant figures for a person; "n/a" for a missing number."""
    if x is None or not math.isfinite(x):
        return "n/a"
    return f"{x:.3g}"


def _units(result: MismatchResult) -> dict[str, str]:
    position = result.position_units or result.units
    return {"position": position, "velocity": f"{position}/s"}


def _signature_json(sig: Signature) -> dict:
    return {
        "variable": sig.variable,
        "variable_unit": sig.variable_unit,
        "bins": [
            {
                "centre": _num(c),
                "label": label,
                "rows": n,
                "before_mean": _num(bm),
                "after_mean": _num(am),
                "before_rms": _num(bs),
                "after_rms": _num(as_),
            }
            for c, label, n, bm, am, bs, as_ in zip(
                sig.centres, sig.labels, sig.counts, sig.before_mean, sig.after_mean, sig.before_rms, sig.after_rms
            )
        ],
    }


def to_json(result: MismatchResult) -> dict:
    """The object ``--json OUT`` writes (CONTRACT.md section 7), plus a few documented extras."""
    return {
        "mechanism": result.mechanism,
        "signal": "velocity",
        "units": _units(result),
        "baseline": {
            "terms": {k: _num(v) for k, v in result.baseline.terms().items()},
            "rmse": _num(result.baseline_rmse),
            "heldout_rmse": _num(result.baseline_heldout_rmse),
            "source": result.baseline_source,
        },
        "not_physics": {name: _params(v) for name, v in sorted(result.nuisances.items())},
        "noise_floor": {
            "rmse": _num(result.floor.sigma),
            "correlation_rows": _num(result.floor.correlation_rows, 3),
            "source": result.floor.source,
        },
        "windows": [
            {"start_s": _num(w.start_s), "end_s": _num(w.end_s), "peak": _num(w.peak), "condition": w.condition}
            for w in result.windows
        ],
        "shared_condition": result.shared_condition,
        "findings": [
            {
                "effect": f.effect,
                "parameters": _params(f.parameters),
                "explains": _num(f.explains, 4),
                "heldout_rmse_before": _num(f.heldout_rmse_before),
                "heldout_rmse_after": _num(f.heldout_rmse_after),
                "description": f.description,
                "explained_excess": _num(f.explained_excess, 4),
                "signature": _signature_json(sig) if sig is not None else None,
            }
            for f, sig in zip(result.findings, _signatures_for(result))
        ],
        "explained_excess": _num(result.explained_excess, 4),
        "indistinguishable": [
            {
                "effects": list(p.effects),
                "parameters": {name: _params(v) for name, v in p.parameters.items()},
                "heldout_rmse_after": {name: _num(v) for name, v in p.heldout_rmse_after.items()},
                "experiment": p.experiment,
                "corrected_with": p.stand_in,
            }
            for p in result.indistinguishable
        ],
        "corrected": {
            "rmse": _num(result.corrected_rmse),
            "heldout_rmse": _num(result.corrected_heldout_rmse),
            "improvement": _num(result.improvement, 4),
        },
        "not_applicable": dict(sorted(result.not_applicable.items())),
        "verdict": result.verdict,
    }


def _signatures_for(result: MismatchResult) -> list[Signature | None]:
    by_effect = {sig.effect: sig for sig in result.signatures}
    return [by_effect.get(f.effect) for f in result.findings]


def _skew_words(shift_s: float) -> str:
    side = "the voltage logged early" if shift_s > 0 else "the voltage logged late"
    return f"the log's voltage and measurements are {abs(shift_s) * 1e3:.3g} ms out of step ({side}), a logger's skew"


def console_summary(result: MismatchResult) -> str:
    """A few lines for the terminal."""
    vel = _units(result)["velocity"]
    lines = [f"{result.mechanism}: {result.verdict}"]
    terms = ", ".join(f"{k}={v:.3g}" for k, v in result.baseline.terms().items())
    lines.append(
        f"  baseline ({result.baseline_source}): {terms}; held-out RMSE {_g3(result.baseline_heldout_rmse)} "
        f"{vel}, noise floor {_g3(result.floor.sigma)} {vel}"
    )
    for f in result.findings:
        lines.append(
            f"  {f.effect}: {f.description} (held-out RMSE {_g3(f.heldout_rmse_before)} -> "
            f"{_g3(f.heldout_rmse_after)} {vel}; {f.explained_excess:.0%} of the error above noise)"
        )
    for p in result.indistinguishable:
        lines.append(f"  cannot tell {p.effects[0]} from {p.effects[1]}: {p.experiment}")
    shift = result.nuisances.get("sample_alignment", {}).get("shift_s")
    if shift is not None:
        lines.append(f"  (not physics: {_skew_words(shift)})")
    if result.windows:
        lines.append(f"  {len(result.windows)} mismatch windows; shared condition: {result.shared_condition}")
    lines.append(
        f"  corrected: held-out RMSE {_g3(result.corrected_heldout_rmse)} {vel} "
        f"({result.improvement:.0%} better than the baseline)"
    )
    return "\n".join(lines)


def _safe_name(name: str) -> str:
    cleaned = "".join(c if c.isalnum() or c in "-_" else "_" for c in name.strip())
    return cleaned or "Mechanism"


def wpilog_series(result: MismatchResult) -> dict[str, tuple[list[int], list[float]]]:
    """``{entry: (microsecond stamps, values)}`` for ``corrected.wpilog`` (finite values only).

    Entries sit under ``/Mismatch/<Mechanism>/``: ``Real/Velocity`` (smoothed, as compared),
    ``Sim/Velocity``, ``Corrected/Velocity``, ``Residual/Before``, ``Residual/After``,
    ``Voltage`` and ``HeldOut`` (1 on held-out rows). Time is the report's timeline.
    """
    root = f"/Mismatch/{_safe_name(result.mechanism)}"
    stamps = np.round(result.time_s * 1e6).astype(np.int64)
    columns = {
        "Real/Velocity": result.real_velocity,
        "Sim/Velocity": result.sim_velocity,
        "Corrected/Velocity": result.corrected_velocity,
        "Residual/Before": result.real_velocity - result.sim_velocity,
        "Residual/After": result.real_velocity - result.corrected_velocity,
        "Voltage": result.voltage_v,
        "HeldOut": result.heldout.astype(float),
    }
    out: dict[str, tuple[list[int], list[float]]] = {}
    for name, values in columns.items():
        ok = np.isfinite(values)
        out[f"{root}/{name}"] = (stamps[ok].tolist(), values[ok].astype(float).tolist())
    return out


def _plots(result: MismatchResult, directory: Path) -> list[str]:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ReportError(
            "--report needs matplotlib for its plots, which is not installed: pip install 'physics-core[report]'"
        ) from None
    units = _units(result)["position"]
    files: list[str] = []
    # A NaN between segments keeps the plot from drawing a line across the gap between runs.
    cuts = sorted(start for _, start, _ in result.segments if start > 0)

    def broken(x: np.ndarray) -> np.ndarray:
        return np.insert(x.astype(float), cuts, np.nan) if cuts else x

    t = broken(result.time_s)
    real = broken(result.real_velocity)
    sim = broken(result.sim_velocity)
    corrected = broken(result.corrected_velocity)

    def shade(ax) -> None:
        for i, w in enumerate(result.windows):
            ax.axvspan(w.start_s, w.end_s, color="tab:red", alpha=0.15, label="mismatch window" if i == 0 else None)

    fig, ax = plt.subplots(figsize=(12, 5))
    ax.plot(t, real, color="black", lw=1.0, label="real")
    ax.plot(t, sim, color="tab:blue", lw=0.9, label="simulation (baseline)")
    ax.plot(t, corrected, color="tab:green", lw=0.9, label="corrected simulation")
    shade(ax)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"velocity ({units}/s)")
    ax.set_title(f"{result.mechanism}: simulation, reality and the corrected simulation")
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(directory / "velocity.png", dpi=100)
    plt.close(fig)
    files.append("velocity.png")

    fig, ax = plt.subplots(figsize=(12, 4))
    ax.plot(t, real - sim, color="tab:blue", lw=0.8, label="residual before")
    ax.plot(t, real - corrected, color="tab:green", lw=0.8, label="residual after")
    for sign in (1, -1):
        ax.axhline(sign * 3 * result.floor.sigma, color="gray", ls="--", lw=0.8,
                   label="3 x noise floor" if sign == 1 else None)
    shade(ax)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"real - simulated ({units}/s)")
    ax.set_title("residual before and after the correction")
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(directory / "residual.png", dpi=100)
    plt.close(fig)
    files.append("residual.png")

    for i, sig in enumerate(_signatures_for(result)):
        if sig is None or not sig.centres:
            continue
        fig, ax = plt.subplots(figsize=(8, 4))
        x = np.arange(len(sig.centres))
        if sig.effect == "latency":
            ax.plot(sig.centres, sig.before_rms, "o-", color="tab:blue", label="before: residual RMS")
            ax.plot(sig.centres, sig.after_rms, "o-", color="tab:green", label="after: residual RMS")
            ax.set_xlabel(f"{sig.variable} ({sig.variable_unit})")
            ax.set_ylabel(f"residual RMS ({units}/s)")
        else:
            width = 0.38
            ax.bar(x - width / 2, sig.before_mean, width, color="tab:blue", label="before: mean residual")
            ax.bar(x + width / 2, sig.after_mean, width, color="tab:green", label="after: mean residual")
            ax.axhline(0.0, color="black", lw=0.6)
            ax.set_xticks(x)
            ax.set_xticklabels(sig.labels, rotation=30, ha="right", fontsize=8)
            unit = f" ({sig.variable_unit})" if sig.variable_unit else ""
            ax.set_xlabel(f"{sig.variable}{unit}")
            ax.set_ylabel(f"real - simulated ({units}/s)")
        ax.set_title(f"signature of {sig.effect}: residual before and after, by {sig.variable}")
        ax.legend(loc="best")
        fig.tight_layout()
        name = f"signature_{i + 1}_{_safe_name(sig.effect)}.png"
        fig.savefig(directory / name, dpi=100)
        plt.close(fig)
        files.append(name)
    return files


def write_report(result: MismatchResult, directory: str | Path) -> list[str]:
    """Write ``report.html`` and its PNG plots into ``directory``; returns the file names."""
    out = Path(directory)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"{out}: cannot create the report directory ({exc.strerror or exc})") from None
    pngs = _plots(result, out)
    doc = to_json(result)
    esc = html.escape
    vel = esc(_units(result)["velocity"])
    sig_files = {name.split("_", 2)[1]: name for name in pngs if name.startswith("signature_")}
    rows = "".join(
        f"<tr><td>{esc(f.effect)}</td><td>{esc(', '.join(f'{k} = {_g3(v)}' for k, v in f.parameters.items()))}</td>"
        f"<td>{_g3(f.heldout_rmse_before)} &rarr; {_g3(f.heldout_rmse_after)} {vel}</td>"
        f"<td>{f.explained_excess:.0%}</td><td>{esc(f.description)}</td></tr>"
        for f in result.findings
    ) or "<tr><td colspan='5'>nothing material</td></tr>"
    signatures = "".join(
        f"<h3>{esc(f.effect)}</h3><p>The residual against {esc(sig.variable)} before the correction "
        f"(the effect's shape) and after it (near zero when the finding explains it).</p>"
        f"<p><img src='{esc(sig_files[str(i + 1)])}' alt='signature of {esc(f.effect)}' style='max-width:100%'></p>"
        for i, (f, sig) in enumerate(zip(result.findings, _signatures_for(result)))
        if sig is not None and str(i + 1) in sig_files
    )
    twins = "".join(
        f"<li><b>{esc(' or '.join(p['effects']))}</b>: the data cannot tell them apart. {esc(p['experiment'])}.</li>"
        for p in doc["indistinguishable"]
    )
    windows = "".join(
        f"<tr><td>{_g3(w.start_s)}</td><td>{_g3(w.end_s)}</td><td>{_g3(w.peak)} {vel}</td><td>{esc(w.condition)}</td></tr>"
        for w in result.windows
    ) or "<tr><td colspan='4'>none above three noise floors</td></tr>"
    terms = esc(", ".join(f"{k} = {_g3(v)}" for k, v in result.baseline.terms().items()))
    images = "".join(
        f"<p><img src='{esc(name)}' alt='{esc(name)}' style='max-width:100%'></p>"
        for name in pngs if not name.startswith("signature_")
    )
    shift = result.nuisances.get("sample_alignment", {}).get("shift_s")
    skew = "" if shift is None else f" Corrected as no physics: {esc(_skew_words(shift))}."
    verdict = esc(result.verdict[0].upper() + result.verdict[1:]) + ("" if result.verdict.endswith(".") else ".")
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Mismatch: {esc(result.mechanism)}</title>
<style>body{{font-family:sans-serif;max-width:72em;margin:2em auto}}td,th{{border:1px solid #ccc;padding:4px 8px}}
table{{border-collapse:collapse}}</style></head><body>
<h1>Simulation versus reality: {esc(result.mechanism)}</h1>
<h2>Verdict</h2>
<p id="verdict">{verdict} The simulation's velocity was off by {_g3(result.baseline_heldout_rmse)} {vel} (RMS, on
rows the fit never saw); the real sensor's noise alone accounts for {_g3(result.floor.sigma)} {vel}. With the
findings added the simulation is off by {_g3(result.corrected_heldout_rmse)} {vel},
{result.improvement:.0%} better.</p>
<p>Baseline ({esc(result.baseline_source)}): {terms}. Noise floor: {esc(result.floor.source)}.{skew}</p>
<h2>Findings</h2>
<table><tr><th>effect</th><th>parameters</th><th>held-out RMSE</th><th>share of the error above noise</th><th>what it means</th></tr>{rows}</table>
{f'<h2>Signatures</h2>{signatures}' if signatures else ''}
{f'<h2>Cannot tell apart</h2><ul>{twins}</ul>' if twins else ''}
<h2>Where the simulation and reality part</h2>
<p>Stretches where the residual, averaged over a quarter second, stays above three noise floors.
Shared condition: {esc(result.shared_condition)}.</p>
<table><tr><th>start (s)</th><th>end (s)</th><th>peak</th><th>condition</th></tr>{windows}</table>
<h2>Plots</h2>{images}
<p>The corrected simulation is in <code>corrected.wpilog</code> beside this page (entries under
<code>/Mismatch/</code>) for AdvantageScope.</p>
</body></html>
"""
    (out / "report.html").write_text(page, encoding="utf-8")
    return ["report.html", *pngs]
