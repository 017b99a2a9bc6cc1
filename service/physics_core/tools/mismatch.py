"""``physics-core mismatch``: where a simulation and a real recording disagree, and why.

The baseline (what the simulation models) comes from a simulation recording (``--sim``), from gains
on the command line (``--baseline kS=0,kV=2.4,kA=0.06``), or from a motor's spec sheet
(``--motor falcon500 --gearing 12.75 ...``). ``--swerve`` analyses each swerve module's drive motor
and says which module differs from the others; ``--list-mechanisms LOG`` prints what a log holds.
Exit status: 0 when the analysis ran (whatever it
found), 1 when the recordings cannot be analysed (too little motion, gains that make no sense),
2 on bad usage or an unreadable file.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from physics_core.adapters.recordings.mechanism_log import (
    ANGLE_UNITS,
    LogContents,
    MechanismRecording,
    RecordingError,
    list_mechanisms,
    load_mechanism_recordings,
    load_swerve_recordings,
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
from physics_core.adapters.reports.mismatch_report import ReportError, console_summary, to_json, wpilog_series, write_report
from physics_core.mismatch.simulate import KINDS, MechanismData
from physics_core.mismatch.swerve import ModuleComparison, compare_modules
from physics_core.tools.recording_data import ProgressBar, mechanism_data

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2

_ANGLE_RAD_PER_UNIT = ANGLE_UNITS
_LINEAR_UNITS = ("m", "ft", "in")
_ENTRY_FLAGS = ("voltage", "velocity", "position", "current")
_UNNAMED_UNITS = "the recorded unit: the names do not say (--angle-units; an arm: deg, an elevator: m)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--real", metavar="REAL", help="the real recording (.wpilog, SysId JSON or CSV)")
    parser.add_argument("--list-mechanisms", metavar="LOG",
                        help="print every mechanism and swerve module LOG (a .wpilog) holds, with the entries and "
                             "units an analysis would use, and stop")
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
    parser.add_argument("--mechanism", metavar="NAME",
                        help="which mechanism in a .wpilog (entries /NAME/Voltage ... or AdvantageKit's "
                             "NAME/AppliedVolts ...); the full name or its last part (Module2)")
    entries = parser.add_argument_group("entries named outright (a .wpilog whose names are not recognised)")
    for signal in _ENTRY_FLAGS:
        entries.add_argument(f"--{signal}-entry", metavar="ENTRY",
                             help=f"the {signal} entry's name; its unit is read from the name when it ends in "
                                  "one (RadPerSec, RPM, Rotations, Meters ...)")
    parser.add_argument("--swerve", action="store_true",
                        help="analyse every swerve module's drive motor (Drive/ModuleN/Drive...) and say which "
                             "module differs from the others")
    parser.add_argument("--all-rows", action="store_true",
                        help="a match log: keep disabled rows and rests (default: enabled stretches only)")
    parser.add_argument("--kind", choices=KINDS,
                        help="mechanism kind (default: drivetrain for a drivetrain SysId file or a swerve module, else guessed from "
                             "the mechanism's name (--mechanism, else the SysId test or the CSV file's name) "
                             "containing drive, arm, elevator, flywheel or shooter, else simple)")
    parser.add_argument("--side", choices=("left", "right", "both"), default="both",
                        help="drivetrain SysId recordings: one side, or both pooled (default)")
    parser.add_argument("--angle-units", choices=sorted(_ANGLE_RAD_PER_UNIT),
                        help="the angle unit of entries or columns whose names do not say (converted to rad); "
                             "default for an arm: deg, as Catalyst publishes")
    parser.add_argument("--max-effects", type=int, default=4, help="most effects to name (default 4)")
    parser.add_argument("--json", metavar="OUT", help="write the result as JSON (its fields: docs/mismatch.md, Output); - for stdout")
    parser.add_argument("--report", metavar="DIR", help="write report.html, PNG plots and corrected.wpilog into DIR")
    parser.add_argument("--progress", action="store_true", help="show a progress bar even when stderr is not a terminal")


def _fail(message: str, code: int = EXIT_USAGE) -> int:
    print(f"physics-core mismatch: {message}", file=sys.stderr)
    return code


def _load(path: str, args: argparse.Namespace) -> tuple[MechanismRecording, ...]:
    entries = {signal: getattr(args, f"{signal}_entry") for signal in _ENTRY_FLAGS}
    return load_mechanism_recordings(path, args.mechanism, entries=entries, angle_units=args.angle_units,
                                     all_rows=args.all_rows)


def _baseline(args: argparse.Namespace, real: MechanismData) -> BaselineFit:
    """The baseline from whichever source was given; ``ValueError`` (one line) if it cannot be built."""
    if args.sim:
        sim = mechanism_data(_load(args.sim, args), args.side, real.kind, args.angle_units, args.mechanism)
        return identify_baseline(_same_units(sim, real, args.sim))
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


def _same_units(sim: MechanismData, real: MechanismData, sim_path: str) -> MechanismData:
    """The simulation's recording, if it is in the real one's units (gains are per unit)."""
    if sim.units != real.units:
        raise ValueError(
            f"{sim_path}: the simulation's {sim.name} is in {sim.units} but the real one in {real.units}; "
            "expected the same units (name them in the entries, or give --angle-units)"
        )
    return sim


def _units_per_rad(units: str) -> float:
    return 1.0 / _ANGLE_RAD_PER_UNIT.get(units, 1.0)


def _print_contents(contents: LogContents) -> None:
    """The mechanisms a log holds, their entries and the units an analysis would use."""
    print(f"{contents.path}: {len(contents.mechanisms)} mechanism{'s' if len(contents.mechanisms) != 1 else ''} "
          "to analyse")
    for mech in contents.mechanisms:
        units = mech.si_unit
        where = f", swerve module {mech.module} of {mech.swerve}" if mech.module else ""
        print(f"  {mech.name} ({contents.rows.get(mech.name, 0)} rows{where}; "
              f"analysed in {units + ' and ' + units + '/s' if units else _UNNAMED_UNITS})")
        for signal in _ENTRY_FLAGS:
            entry = mech.entries.get(signal)
            if entry is None:
                print(f"    {signal:<8s} (none)" + ("  integrated from the velocity; an arm needs it"
                                                    if signal == "position" else ""))
                continue
            unit = mech.units.get(signal)
            text = {"voltage": "V", "current": "A"}.get(signal) or (
                f"{unit.recorded}" + (f" -> {unit.si_unit}{'/s' if signal == 'velocity' else ''}"
                                      if unit.factor != 1.0 else "") if unit else "unit not named")
            print(f"    {signal:<8s} {entry}  [{text}]")
    for name, signals in contents.incomplete.items():
        print(f"  not analysable: {name} has {', '.join(signals)} but no "
              f"{' and no '.join(s for s in ('voltage', 'velocity') if s not in signals)}")
    if contents.enabled_entry:
        print(f"  enabled: {contents.enabled_entry}, {contents.enabled_s:.1f} s in all (only enabled stretches are "
              "analysed; --all-rows for every row)")
    else:
        print("  enabled: no DS:enabled or DriverStation/Enabled entry; every row is analysed")


def _is_wpilog(path: str) -> bool:
    """A DataLog by its header; a file that cannot be opened goes to the reader, which says why."""
    try:
        with open(path, "rb") as handle:
            return handle.read(6) == b"WPILOG"
    except OSError:
        return True


def _print_recordings(path: str, recordings: tuple[MechanismRecording, ...]) -> None:
    """A SysId JSON's or a CSV's mechanism(s): rows, runs, the columns read and their units."""
    print(f"{path}: {len(recordings)} mechanism{'s' if len(recordings) != 1 else ''} to analyse")
    for rec in recordings:
        units = (f"{rec.units} and {rec.units}/s" if rec.units != "units"
                 else "the recorded unit (the header does not say)")
        print(f"  {rec.name} ({len(rec)} rows in {len(rec.segments)} run{'s' if len(rec.segments) != 1 else ''}; "
              f"analysed in {units})")
        for role, column in rec.entries.items():
            print(f"    {role:<8s} {column!r}")
        if rec.position is None:
            print("    position (none)  integrated from the velocity; an arm needs it")


def _analyse_one(real: MechanismData, baseline: BaselineFit, args: argparse.Namespace, label: str = ""):
    library = default_library()
    bar = ProgressBar(args.max_effects * len(library), args.progress or sys.stderr.isatty())
    result = analyse(real, baseline, library=library, max_effects=args.max_effects,
                     progress=(lambda text: bar.step(f"{label}{text}")) if label else bar.step)
    bar.finish()
    return result


def _run_swerve(args: argparse.Namespace) -> int:
    """Every module's drive motor against the simulation (its same module) or the given baseline."""
    if args.mechanism or any(getattr(args, f"{s}_entry") for s in _ENTRY_FLAGS):
        return _fail("--swerve finds the modules itself; leave out --mechanism and the --*-entry flags")
    notes: list[str] = []
    try:
        real_modules = load_swerve_recordings(args.real, args.angle_units, args.all_rows)
        sim_modules = load_swerve_recordings(args.sim, args.angle_units, args.all_rows) if args.sim else None
        if sim_modules is not None and set(sim_modules) != set(real_modules):
            return _fail(f"{args.sim}: its modules ({', '.join(sim_modules)}) are not the real log's "
                         f"({', '.join(real_modules)})")
        datas = {label: mechanism_data((rec,), "both", args.kind or "drivetrain", args.angle_units, label, notes)
                 for label, rec in real_modules.items()}
    except RecordingError as exc:
        return _fail(str(exc))
    except ValueError as exc:
        return _fail(str(exc))
    results = {}
    for label, real in datas.items():
        try:
            if sim_modules is not None:
                sim = mechanism_data((sim_modules[label],), "both", real.kind, args.angle_units, label, notes)
                baseline = identify_baseline(_same_units(sim, real, args.sim))
            else:
                baseline = _baseline(args, real)
            results[label] = _analyse_one(real, baseline, args, f"{label} ")
        except ValueError as exc:
            return _fail(f"{label}: {exc}", EXIT_FAILED if args.sim else EXIT_USAGE)
    units = next(iter(datas.values())).units
    if len(results) >= 3:
        comparison = compare_modules({label: r.corrected for label, r in results.items()}, units)
    else:  # two modules: which of them is the odd one cannot be said
        comparison = tuple(
            ModuleComparison(label, False, f"not compared: only {len(results)} modules have drive entries, "
                             "at least 3 are needed to find the one that differs", {})
            for label in results
        )
    doc = {
        "modules": [to_json(r) for r in results.values()],
        "summary": [{"module": c.module, "differs": c.differs, "description": c.description} for c in comparison],
    }
    code = _print_result(args, doc, notes, swerve_table(results, comparison, units))
    if code != EXIT_OK:
        return code
    if args.report:
        for label, result in results.items():
            code = _write_report(result, str(Path(args.report) / label), args.json == "-")
            if code != EXIT_OK:
                return code
    return EXIT_OK


def swerve_table(results: dict, comparison, units: str) -> str:
    """One table: each module's findings, its held-out error before and after, and how it differs."""
    rows = [("module", "findings", f"held-out RMSE ({units}/s)", "against the others")]
    for c in comparison:
        r = results[c.module]
        found = "; ".join(f.description for f in r.findings) or "nothing found"
        rows.append((c.module, found, f"{r.baseline_heldout_rmse:.3g} -> {r.corrected_heldout_rmse:.3g}",
                     c.description))
    widths = [max(len(row[i]) for row in rows) for i in range(3)]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row[:3], widths)) + "  " + row[3] for row in rows]
    differing = [c for c in comparison if c.differs]
    if differing:
        lines.append("; ".join(f"{c.module} differs: {c.description}" for c in differing))
    elif len(comparison) < 3:
        lines.append(comparison[0].description if comparison else "no modules")
    else:
        lines.append(f"no module differs materially from the others ({len(comparison)} modules compared)")
    return "\n".join(lines)


def _print_result(args: argparse.Namespace, doc: dict, notes: list[str], summary: str) -> int:
    """The JSON alone on stdout for ``--json -``; else the notes and the summary, and the JSON
    written to ``--json FILE`` when asked."""
    if args.json == "-":
        print(json.dumps(doc, indent=2))
        return EXIT_OK
    for note in notes:
        print(note)
    print(summary)
    if args.json:
        try:
            Path(args.json).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
        except OSError as exc:
            return _fail(f"{args.json}: cannot write the JSON ({exc.strerror or exc})")
    return EXIT_OK


def _write_report(result, directory: str, quiet: bool) -> int:
    try:
        files = write_report(result, directory)
    except ReportError as exc:
        return _fail(str(exc))
    from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder

    try:
        events = sorted(
            (t_us, name, value)
            for name, (stamps, values) in wpilog_series(result).items()
            for t_us, value in zip(stamps, values)
        )
        with WpilogRecorder(Path(directory) / "corrected.wpilog", extra_header="physics-core mismatch") as log:
            for t_us, name, value in events:  # in time order, as a logger writes
                log.append_double(name, t_us, value)
    except RecordingError as exc:
        return _fail(str(exc))
    if not quiet:
        print(f"  report: {', '.join(files + ['corrected.wpilog'])} in {directory}")
    return EXIT_OK


def run(args: argparse.Namespace) -> int:
    if args.list_mechanisms:
        try:
            if not _is_wpilog(args.list_mechanisms):
                _print_recordings(args.list_mechanisms, load_mechanism_recordings(args.list_mechanisms))
            else:
                _print_contents(list_mechanisms(args.list_mechanisms))
        except RecordingError as exc:
            return _fail(str(exc))
        return EXIT_OK
    if not args.real:
        return _fail("--real REAL is required (or --list-mechanisms LOG)")
    sources = [s for s in (args.sim, args.baseline, args.motor) if s]
    if len(sources) != 1:
        return _fail("give exactly one baseline: --sim SIM, --baseline TERMS or --motor NAME --gearing G")
    if args.max_effects < 1:
        return _fail(f"--max-effects must be at least 1, got {args.max_effects}")
    if args.swerve:
        return _run_swerve(args)
    notes: list[str] = []
    try:
        real = mechanism_data(_load(args.real, args), args.side, args.kind, args.angle_units, args.mechanism, notes)
        baseline = _baseline(args, real)
    except RecordingError as exc:
        return _fail(str(exc))
    except ValueError as exc:
        return _fail(str(exc), EXIT_FAILED if args.sim else EXIT_USAGE)

    try:
        result = _analyse_one(real, baseline, args)
    except ValueError as exc:
        return _fail(str(exc), EXIT_FAILED)

    doc = to_json(result)
    code = _print_result(args, doc, notes, console_summary(result))
    if code != EXIT_OK:
        return code
    if args.report:
        return _write_report(result, args.report, args.json == "-")
    return EXIT_OK
