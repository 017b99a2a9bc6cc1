"""``physics-core identify LOG``: feedforward gains (and battery resistance) from a recording.

Reads a ``.wpilog`` (our entry names or AdvantageKit's; a match log's enabled stretches only), a
WPILib SysId JSON (2022-2023) or a CSV, fits kS, kV, kA (and kG) with WPILib SysId's discrete-time
OLS (``--fit accel``: the acceleration form), and prints them with their uncertainty, whether each
is pinned down, and the fit quality SysId users know. Gains are in volts per the recording's units;
for a SysId file in radians that is V/(rad/s) and V/(rad/s^2), and the V per rotation/s figures are
printed beside them. A drivetrain file is fitted with both sides together, and each side beside it.

Exit status: 0 fitted; 1 the data cannot be fitted (no gains, one sentence per problem); 2 bad usage
or a file that cannot be read as a recording.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from physics_core.adapters.recordings.mechanism_log import (
    ANGLE_UNITS,
    MechanismRecording,
    RecordingError,
    load_mechanism_recordings,
    with_kind_units,
)
from physics_core.identification.offline import (
    FITS,
    KINDS,
    FeedforwardFit,
    fit_battery,
    fit_drivetrain,
    fit_feedforward,
)

EXIT_OK = 0
EXIT_CANNOT_FIT = 1
EXIT_USAGE = 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("log", metavar="LOG", help="a .wpilog, a WPILib SysId JSON or a CSV (time, voltage, velocity[, position, current] columns)")
    parser.add_argument("--mechanism", metavar="NAME",
                        help="the mechanism in a .wpilog (entries /NAME/Voltage, /NAME/Velocity ... or AdvantageKit's "
                             "NAME/AppliedVolts, NAME/VelocityRadPerSec ...); see mismatch --list-mechanisms")
    for signal in ("voltage", "velocity", "position", "current"):
        parser.add_argument(f"--{signal}-entry", metavar="ENTRY",
                            help=f"the {signal} entry of a .wpilog, named outright (unit read from the name)")
    parser.add_argument("--all-rows", action="store_true",
                        help="a match log: keep disabled rows and rests (default: enabled stretches only)")
    parser.add_argument("--json", metavar="OUT", help="also write the result as JSON to OUT")
    parser.add_argument(
        "--kind",
        choices=KINDS,
        help="the model: simple (no gravity), elevator (constant kG) or arm (kG cos angle); "
        "default: the SysId file's test, else simple",
    )
    parser.add_argument(
        "--motion-floor",
        type=float,
        metavar="SPEED",
        help="leave out rows slower than this (velocity units/s); default by unit, 0.5 rad/s for radians",
    )
    parser.add_argument(
        "--fit",
        choices=FITS,
        default="sysid",
        help="sysid: WPILib SysId's discrete-time OLS (the default); accel: the acceleration form with "
        "a central-difference acceleration, better when the velocity carries white noise at 5-10 ms rows",
    )
    parser.add_argument(
        "--angle-units",
        choices=sorted(ANGLE_UNITS),
        help="the angle unit of entries or columns whose names do not say (converted to rad); default for an "
        "arm: the SysId file's, degrees for a .wpilog (Catalyst publishes degrees), radians for a CSV",
    )


def _kind_of(records, requested: str | None) -> str:
    if requested:
        return requested
    test = (records[0].sysid_test or "").lower()
    if records[0].side is not None:
        return "simple"
    for kind in ("elevator", "arm"):
        if test.startswith(kind):
            return kind
    return "simple"


def _angle_scale(records) -> float:
    """Radians per position unit, for an arm's gravity term."""
    return ANGLE_UNITS.get(records[0].units, 1.0)


def _ready(
    records: tuple[MechanismRecording, ...], kind: str, path: str
) -> tuple[tuple[MechanismRecording, ...], list[str]]:
    """Units for recordings whose names did not say them, and a position where one is missing
    (the velocity's integral; an arm needs its real angle: ``ValueError``)."""
    arm_units = "deg" if path.lower().endswith(".wpilog") else "rad"
    out, notes = [], []
    for rec in records:
        rec, note = with_kind_units(rec, kind, arm_units)
        if note:
            notes.append(note)
        if rec.position is None:
            if kind == "arm":
                raise ValueError(
                    f"{path}: {rec.name} has no position, and an arm's gravity depends on its angle; log the "
                    "position (PositionRad, PositionDeg ...) or name it with --position-entry"
                )
            rec = rec.with_position_from_velocity()
        out.append(rec)
    return tuple(out), notes


def _fit_as_json(fit: FeedforwardFit) -> dict[str, Any]:
    out: dict[str, Any] = {
        "mechanism": fit.mechanism,
        "kind": fit.kind,
        "units": fit.units,
        "gain_units": _gain_units(fit.units),
        "fit": fit.fit,
    }
    if fit.fitted:
        out.update({k: v for k, v in fit.gains.items()})
        out["uncertainty"] = dict(fit.sigmas)
        out["pinned_down"] = dict(fit.pinned)
        if fit.per_rotation():
            out["per_rotation"] = fit.per_rotation()
    out["r2_accel"] = fit.r2_accel
    out["r2_velocity"] = fit.r2_velocity
    out["rmse_velocity"] = fit.rmse_velocity
    out["rmse_one_step"] = fit.rmse_one_step
    out["period_s"] = fit.period_s
    out["samples"] = fit.sample_count
    out["motion_floor"] = fit.motion_floor
    out["warnings"] = list(fit.warnings)
    return out


def _gain_units(units: str) -> dict[str, str]:
    return {"kS": "V", "kV": f"V/({units}/s)", "kA": f"V/({units}/s^2)", "kG": "V"}


def _gain_lines(fit: FeedforwardFit, indent: str = "  ") -> list[str]:
    units = _gain_units(fit.units)
    per_rot = fit.per_rotation()
    lines = []
    for k in ("kS", "kV", "kA", "kG"):
        if k not in fit.gains:
            continue
        line = (
            f"{indent}{k} = {fit.gains[k]:.4g} {units[k]}  +/- {fit.sigmas[k]:.2g}  "
            f"{'pinned down' if fit.pinned.get(k) else 'NOT pinned down'}"
        )
        if k in per_rot:
            suffix = "rotation/s" if k == "kV" else "rotation/s^2"
            line += f"  ({per_rot[k]:.4g} V per {suffix})"
        lines.append(line)
    if "offset_rad" in fit.gains:
        lines.append(f"{indent}gravity offset = {math.degrees(fit.gains['offset_rad']):.1f} deg (kG cos(angle - offset))")
    return lines


def _quality_line(fit: FeedforwardFit, indent: str = "  ") -> str:
    def show(value: float | None, digits: int = 3) -> str:
        return "n/a" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"

    period = "n/a" if fit.period_s is None else f"{fit.period_s * 1000:.3g} ms"
    return (
        f"{indent}fit: one-step RMSE {show(fit.rmse_one_step)} {fit.units}/s, acceleration R^2 "
        f"{show(fit.r2_accel)}, simulated velocity R^2 {show(fit.r2_velocity)}, RMSE "
        f"{show(fit.rmse_velocity)} {fit.units}/s (period {period})"
    )


def run(args: argparse.Namespace) -> int:
    path = str(args.log)
    entries = {signal: getattr(args, f"{signal}_entry") for signal in ("voltage", "velocity", "position", "current")}
    try:
        records = load_mechanism_recordings(path, args.mechanism, entries=entries, angle_units=args.angle_units,
                                            all_rows=args.all_rows)
        kind = "simple" if len(records) == 2 and all(r.side for r in records) else _kind_of(records, args.kind)
        records, notes = _ready(records, kind, path)
    except (RecordingError, ValueError) as exc:
        print(f"physics-core identify: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if args.motion_floor is not None and not (args.motion_floor >= 0.0 and math.isfinite(args.motion_floor)):
        print(f"physics-core identify: --motion-floor must be a number >= 0, got {args.motion_floor}", file=sys.stderr)
        return EXIT_USAGE

    if len(records) == 2 and all(r.side for r in records):
        fit = fit_drivetrain(records, args.motion_floor, name=args.mechanism, fit=args.fit)
    else:
        fit = fit_feedforward(
            records, kind, args.motion_floor, _angle_scale(records), name=args.mechanism, fit=args.fit
        )

    result = _fit_as_json(fit)
    if fit.sides:
        for side, side_fit in fit.sides.items():
            result[side] = _fit_as_json(side_fit)
    battery = fit_battery(records[0]) if len(records) == 1 else None
    if battery is not None:
        result["battery"] = {
            "resistance_ohm": battery.resistance_ohm,
            "uncertainty_ohm": battery.resistance_sigma_ohm,
            "open_circuit_v": battery.open_circuit_v,
            "current_spread_a": battery.current_spread_a,
            "samples": battery.sample_count,
            "note": battery.note,
        }

    for note in notes:
        print(note)
    floor_text = f"{fit.motion_floor:g} {fit.units}/s"
    scope = "both sides together" if fit.sides else fit.kind
    print(f"{fit.mechanism} ({scope}, {fit.sample_count} samples faster than {floor_text}), from {path}")
    if fit.fitted:
        method = "WPILib SysId's discrete-time OLS" if fit.fit == "sysid" else "acceleration form, --fit accel"
        print(f"  gains in volts per {fit.units}, {fit.units}/s, {fit.units}/s^2 ({method}):")
        for line in _gain_lines(fit):
            print(line)
        print(_quality_line(fit))
        for side, side_fit in fit.sides.items():
            if side_fit.fitted:
                print(f"  {side} side:")
                for line in _gain_lines(side_fit, "    "):
                    print(line)
                print(_quality_line(side_fit, "    "))
        if battery is not None:
            print(
                f"  battery: R = {battery.resistance_ohm:.4f} ohm +/- {battery.resistance_sigma_ohm:.4f}, "
                f"open-circuit {battery.open_circuit_v:.2f} V over {battery.current_spread_a:.0f} A ({battery.note})"
            )
    else:
        print("  no gains: the data cannot be fitted")
    for warning in fit.warnings:
        print(f"  warning: {warning}")

    if args.json:
        try:
            with open(args.json, "w", encoding="utf-8") as handle:
                json.dump(_finite(result), handle, indent=2, allow_nan=False)
                handle.write("\n")
        except OSError as exc:
            print(f"physics-core identify: cannot write {args.json} ({exc.strerror or exc})", file=sys.stderr)
            return EXIT_USAGE
    return EXIT_OK if fit.fitted else EXIT_CANNOT_FIT


def _finite(value: Any) -> Any:
    """NaN and infinity are not JSON: they become null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value
