"""``physics-core mismatch``: where a simulation and a real recording disagree, and why.

The baseline (what the simulation models) comes from a simulation recording (``--sim``), from gains
on the command line (``--baseline kS=0,kV=2.4,kA=0.06``), or from a motor's spec sheet
(``--motor falcon500 --gearing 12.75 ...``). Exit status: 0 when the analysis ran (whatever it
found), 1 when the recordings cannot be analysed (too little motion, gains that make no sense),
2 on bad usage or an unreadable file.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from physics_core.adapters.recordings.mechanism_log import (
    MechanismRecording,
    RecordingError,
    load_mechanism_recordings,
)
from physics_core.mismatch.analysis import analyse
from physics_core.mismatch.baseline import (
    MOTORS,
    BaselineFit,
    identify_baseline,
    parse_baseline_terms,
    spec_sheet_baseline,
)
from physics_core.mismatch.effects import default_library
from physics_core.mismatch.report import ReportError, console_summary, to_json, wpilog_series, write_report
from physics_core.mismatch.simulate import KINDS, MechanismData

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2

_ANGLE_RAD_PER_UNIT = {"rad": 1.0, "deg": math.pi / 180.0, "rot": 2.0 * math.pi}
_LINEAR_UNITS = ("m", "ft", "in")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--real", required=True, metavar="REAL", help="the real recording (.wpilog, SysId JSON or CSV)")
    source = parser.add_argument_group("baseline (one of)")
    source.add_argument("--sim", metavar="SIM", help="a recording of the simulation doing the same kind of run")
    source.add_argument("--baseline", metavar="TERMS", help="the simulation's gains, e.g. kS=0,kV=2.4,kA=0.06[,kG=0.4]")
    source.add_argument("--motor", choices=sorted(MOTORS), help="a spec-sheet model of this motor (needs --gearing)")
    spec = parser.add_argument_group("spec-sheet model (with --motor)")
    spec.add_argument("--gearing", type=float, help="motor turns per output turn, e.g. 12.75")
    spec.add_argument("--motors", type=int, default=1, help="motors driving the mechanism (default 1)")
    spec.add_argument("--wheel-radius-m", type=float, help="wheel or drum radius, m")
    spec.add_argument("--mass-kg", type=float, help="mass the mechanism moves (one drivetrain side: its share), kg")
    spec.add_argument("--moi-kg-m2", type=float, help="moment of inertia at the output, kg m^2 (flywheel, arm)")
    spec.add_argument("--arm-com-m", type=float, help="arm pivot to centre of mass, m (gives the spec kG)")
    parser.add_argument("--mechanism", metavar="NAME", help="which mechanism in a .wpilog (entries /NAME/Voltage ...)")
    parser.add_argument("--kind", choices=KINDS,
                        help="mechanism kind (default: drivetrain for a drivetrain SysId file, else guessed from "
                             "the mechanism's name (--mechanism, else the SysId test or the CSV file's name) "
                             "containing drive, arm, elevator, flywheel or shooter, else simple)")
    parser.add_argument("--side", choices=("left", "right", "both"), default="both",
                        help="drivetrain SysId recordings: one side, or both pooled (default)")
    parser.add_argument("--angle-units", choices=sorted(_ANGLE_RAD_PER_UNIT),
                        help="an arm's position unit when the recording does not say (default deg, as Catalyst publishes)")
    parser.add_argument("--max-effects", type=int, default=4, help="most effects to name (default 4)")
    parser.add_argument("--json", metavar="OUT", help="write the result as JSON (its fields: docs/mismatch.md, Output); - for stdout")
    parser.add_argument("--report", metavar="DIR", help="write report.html, PNG plots and corrected.wpilog into DIR")
    parser.add_argument("--progress", action="store_true", help="show a progress bar even when stderr is not a terminal")


def _fail(message: str, code: int = EXIT_USAGE) -> int:
    print(f"physics-core mismatch: {message}", file=sys.stderr)
    return code


def _kind_from_name(name: str) -> str:
    lowered = name.lower()
    for word, kind in (("drivetrain", "drivetrain"), ("drive", "drivetrain"), ("arm", "arm"),
                       ("elevator", "elevator"), ("flywheel", "flywheel"), ("shooter", "flywheel")):
        if word in lowered:
            return kind
    return "simple"


def _to_data(recordings: tuple[MechanismRecording, ...], side: str, kind: str | None,
             angle_units: str | None, name: str | None) -> MechanismData:
    """Pick or pool drivetrain sides, and turn a recording into the analysis's plain arrays."""
    if len(recordings) == 2 and side in ("left", "right"):
        recordings = tuple(r for r in recordings if r.side == side)
    first = recordings[0]
    inferred = kind or ("drivetrain" if first.side is not None else _kind_from_name(name or first.name))
    segments: list[tuple[str, int, int]] = []
    offset = 0
    for rec in recordings:
        prefix = f"{rec.side} " if rec.side and len(recordings) > 1 else ""
        for seg_name, start, stop in rec.segments:
            segments.append((prefix + seg_name, start + offset, stop + offset))
        offset += len(rec)

    def column(attr: str) -> np.ndarray | None:
        parts = [getattr(r, attr) for r in recordings]
        return None if any(p is None for p in parts) else np.concatenate(parts)

    units = first.units
    angle = 1.0
    if inferred == "arm":
        angle = _ANGLE_RAD_PER_UNIT.get(angle_units or (units if units in _ANGLE_RAD_PER_UNIT else "deg"), 1.0)
    base_name = name or (first.name.rsplit(" ", 1)[0] if first.side and len(recordings) > 1 else first.name)
    return MechanismData(
        name=base_name,
        kind=inferred,
        units=units,
        time_s=np.concatenate([r.time_s for r in recordings]),
        voltage_v=np.concatenate([r.voltage_v for r in recordings]),
        position=np.concatenate([r.position for r in recordings]),
        velocity=np.concatenate([r.velocity for r in recordings]),
        current_a=column("current_a"),
        battery_v=column("battery_v"),
        segments=tuple(segments),
        angle_rad_per_unit=angle,
    )


class _ProgressBar:
    """A text bar on stderr, redrawn in place; silent unless enabled."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = max(1, total)
        self.done = 0
        self.enabled = enabled

    def step(self, label: str) -> None:
        self.done = min(self.total - 1, self.done + 1)
        self._draw(label)

    def finish(self) -> None:
        self.done = self.total
        self._draw("done")
        if self.enabled:
            sys.stderr.write("\n")

    def _draw(self, label: str) -> None:
        if not self.enabled:
            return
        width = 30
        filled = int(width * self.done / self.total)
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {100 * self.done // self.total:3d}% {label:<20s}")
        sys.stderr.flush()


def _baseline(args: argparse.Namespace, real: MechanismData) -> BaselineFit:
    """The baseline from whichever source was given; ``ValueError`` (one line) if it cannot be built."""
    if args.sim:
        sim = _to_data(load_mechanism_recordings(args.sim, args.mechanism), args.side, real.kind,
                       args.angle_units, args.mechanism)
        return identify_baseline(sim)
    if args.baseline:
        return BaselineFit(parse_baseline_terms(args.baseline, real.kind), "given on the command line")
    if args.gearing is None:
        raise ValueError("--motor needs --gearing (motor turns per output turn)")
    linear = real.units in _LINEAR_UNITS or (
        real.units == "units" and real.kind in ("elevator", "drivetrain") and args.wheel_radius_m is not None
        and args.moi_kg_m2 is None
    )
    model = spec_sheet_baseline(
        args.motor, args.gearing, real.kind, motors=args.motors, wheel_radius_m=args.wheel_radius_m,
        mass_kg=args.mass_kg, moment_of_inertia_kg_m2=args.moi_kg_m2, arm_com_m=args.arm_com_m,
        units_per_rad=1.0 / real.angle_rad_per_unit if real.kind == "arm" else _units_per_rad(real.units),
        linear=linear,
    )
    return BaselineFit(model, f"spec sheet: {args.motors} x {args.motor} through {args.gearing:g}:1, no friction")


def _units_per_rad(units: str) -> float:
    return 1.0 / _ANGLE_RAD_PER_UNIT.get(units, 1.0)


def run(args: argparse.Namespace) -> int:
    sources = [s for s in (args.sim, args.baseline, args.motor) if s]
    if len(sources) != 1:
        return _fail("give exactly one baseline: --sim SIM, --baseline TERMS or --motor NAME --gearing G")
    if args.max_effects < 1:
        return _fail(f"--max-effects must be at least 1, got {args.max_effects}")
    try:
        real = _to_data(load_mechanism_recordings(args.real, args.mechanism), args.side, args.kind,
                        args.angle_units, args.mechanism)
        baseline = _baseline(args, real)
    except RecordingError as exc:
        return _fail(str(exc))
    except ValueError as exc:
        return _fail(str(exc), EXIT_FAILED if args.sim else EXIT_USAGE)

    library = default_library()
    bar = _ProgressBar(args.max_effects * len(library), args.progress or sys.stderr.isatty())
    try:
        result = analyse(real, baseline, library=library, max_effects=args.max_effects, progress=bar.step)
    except ValueError as exc:
        return _fail(str(exc), EXIT_FAILED)
    bar.finish()

    doc = to_json(result)
    if args.json == "-":
        print(json.dumps(doc, indent=2))
    else:
        print(console_summary(result))
        if args.json:
            try:
                Path(args.json).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
            except OSError as exc:
                return _fail(f"{args.json}: cannot write the JSON ({exc.strerror or exc})")
    if args.report:
        try:
            files = write_report(result, args.report)
        except ReportError as exc:
            return _fail(str(exc))
        from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder

        try:
            events = sorted(
                (t_us, name, value)
                for name, (stamps, values) in wpilog_series(result).items()
                for t_us, value in zip(stamps, values)
            )
            with WpilogRecorder(Path(args.report) / "corrected.wpilog", extra_header="physics-core mismatch") as log:
                for t_us, name, value in events:  # in time order, as a logger writes
                    log.append_double(name, t_us, value)
        except RecordingError as exc:
            return _fail(str(exc))
        if args.json != "-":
            print(f"  report: {', '.join(files + ['corrected.wpilog'])} in {args.report}")
    return EXIT_OK
