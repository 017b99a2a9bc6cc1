"""Renderers over a ``MismatchResult``: the contract's JSON, the HTML page and its PNG plots, and
the series of the corrected simulation for ``corrected.wpilog``.

The result is data; everything here only reads it. matplotlib is an optional extra
(``pip install 'physics-core[report]'``), imported only when plots are drawn.
"""

from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np

from physics_core.mismatch.analysis import MismatchResult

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


def to_json(result: MismatchResult) -> dict:
    """The object ``--json OUT`` writes (CONTRACT.md section 7), plus a few documented extras."""
    return {
        "mechanism": result.mechanism,
        "signal": "velocity",
        "units": result.units,
        "baseline": {
            "terms": {k: _num(v) for k, v in result.baseline.terms().items()},
            "rmse": _num(result.baseline_rmse),
            "heldout_rmse": _num(result.baseline_heldout_rmse),
            "source": result.baseline_source,
        },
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
            }
            for f in result.findings
        ],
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


def console_summary(result: MismatchResult) -> str:
    """A few lines for the terminal."""
    lines = [f"{result.mechanism}: {result.verdict}"]
    terms = ", ".join(f"{k}={v:.4g}" for k, v in result.baseline.terms().items())
    lines.append(
        f"  baseline ({result.baseline_source}): {terms}; held-out RMSE {result.baseline_heldout_rmse:.4g} "
        f"{result.units}/s, noise floor {result.floor.sigma:.3g}"
    )
    for f in result.findings:
        lines.append(f"  {f.effect}: {f.description} (held-out RMSE {f.heldout_rmse_before:.4g} -> {f.heldout_rmse_after:.4g})")
    for p in result.indistinguishable:
        lines.append(f"  cannot tell {p.effects[0]} from {p.effects[1]}: {p.experiment}")
    if result.windows:
        lines.append(f"  {len(result.windows)} mismatch windows; shared condition: {result.shared_condition}")
    lines.append(
        f"  corrected: held-out RMSE {result.corrected_heldout_rmse:.4g} ({result.improvement:.0%} better than the baseline)"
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
    units = result.units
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
    rows = "".join(
        f"<tr><td>{esc(f['effect'])}</td><td>{esc(', '.join(f'{k} = {v}' for k, v in f['parameters'].items()))}</td>"
        f"<td>{f['heldout_rmse_before']} &rarr; {f['heldout_rmse_after']}</td><td>{esc(f['description'])}</td></tr>"
        for f in doc["findings"]
    ) or "<tr><td colspan='4'>none</td></tr>"
    twins = "".join(
        f"<li><b>{esc(' or '.join(p['effects']))}</b>: the data cannot tell them apart. {esc(p['experiment'])}.</li>"
        for p in doc["indistinguishable"]
    )
    windows = "".join(
        f"<tr><td>{w['start_s']}</td><td>{w['end_s']}</td><td>{w['peak']}</td><td>{esc(w['condition'])}</td></tr>"
        for w in doc["windows"]
    ) or "<tr><td colspan='4'>none above three noise floors</td></tr>"
    terms = esc(", ".join(f"{k} = {v}" for k, v in doc["baseline"]["terms"].items()))
    images = "".join(f"<p><img src='{esc(name)}' alt='{esc(name)}' style='max-width:100%'></p>" for name in pngs)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Mismatch: {esc(result.mechanism)}</title>
<style>body{{font-family:sans-serif;max-width:72em;margin:2em auto}}td,th{{border:1px solid #ccc;padding:4px 8px}}
table{{border-collapse:collapse}}</style></head><body>
<h1>Simulation versus reality: {esc(result.mechanism)}</h1>
<p><b>Verdict:</b> {esc(doc['verdict'])}</p>
<p>Baseline ({esc(doc['baseline']['source'])}): {terms}. Held-out velocity RMSE
{doc['baseline']['heldout_rmse']} {esc(result.units)}/s; noise floor {doc['noise_floor']['rmse']}
({esc(doc['noise_floor']['source'])}). Corrected: held-out RMSE {doc['corrected']['heldout_rmse']},
an improvement of {doc['corrected']['improvement']}.</p>
<h2>Findings</h2>
<table><tr><th>effect</th><th>parameters</th><th>held-out RMSE</th><th>what it means</th></tr>{rows}</table>
{f'<h2>Cannot tell apart</h2><ul>{twins}</ul>' if twins else ''}
<h2>Where the simulation and reality part</h2>
<p>Shared condition: {esc(doc['shared_condition'])}.</p>
<table><tr><th>start (s)</th><th>end (s)</th><th>peak</th><th>condition</th></tr>{windows}</table>
<h2>Plots</h2>{images}
<p>The corrected simulation is in <code>corrected.wpilog</code> beside this page (entries under
<code>/Mismatch/</code>) for AdvantageScope.</p>
</body></html>
"""
    (out / "report.html").write_text(page, encoding="utf-8")
    return ["report.html", *pngs]
