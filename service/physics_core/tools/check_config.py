"""``physics-core check-config FILE``: say what a config file describes, or what is wrong with it,
and whether this machine can run it.

Beyond parsing, it loads every part the file asks for (the mass tree, identification, planning)
exactly as the daemon does, and checks the platform (the system libraries the wheels load, glibc
on aarch64, NetworkTables itself), so a missing piece shows before a match and not as a degraded
robot on the field. One verb rather than a separate ``doctor``: the install guide's one command
before deploying is "is this config, on this machine, ready?", and a part that cannot load is
usually a platform problem. Exit 0 ready, 1 a part or the platform fails (each named on stderr
with its fix), 2 a bad config file.
"""

from __future__ import annotations

import argparse
import sys

from physics_core.config import ConfigError, load_config
from physics_core.tools.platform_check import explain_import_failure, platform_problems
from physics_core.tools.wiring import load_parts


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="the TOML config file to check")


def _networktables_problem() -> str | None:
    """One line when ntcore cannot be imported here (the daemon could not start at all)."""
    try:
        import ntcore  # noqa: F401
    except Exception as error:  # ImportError, or OSError from a native library it loads
        short, fix = explain_import_failure(error)
        return f"platform: NetworkTables (ntcore) cannot load: {short} ({type(error).__name__}: {error}): {fix}"
    return None


def run(args: argparse.Namespace) -> int:
    try:
        config = load_config(args.file)
    except ConfigError as exc:
        for line in exc.problems:
            print(line, file=sys.stderr)
        return 2
    try:
        config.robot_model()
    except Exception as exc:  # a model the loader let through but the core cannot build
        print(f"{args.file}: robot: {exc}", file=sys.stderr)
        return 2
    print(config.describe())
    loaded = load_parts(config)
    if loaded.loaded:
        print(f"parts loaded: {', '.join(loaded.loaded)}")
    problems = [
        f"{args.file}: {missing.part.name} (asked for by {missing.part.because}) cannot load: "
        f"{missing.reason}; fix: {missing.fix}"
        for missing in loaded.unavailable
    ]
    problems.extend(platform_problems())
    networktables = _networktables_problem()
    if networktables is not None:
        problems.append(networktables)
    for line in problems:
        print(line, file=sys.stderr)
    return 1 if problems else 0
