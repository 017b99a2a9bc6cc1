"""``physics-core``: one program, one verb per tool.

Each verb lives in its own module under ``physics_core.tools`` exposing ``add_arguments(parser)``
and ``run(args) -> int``; only the chosen verb's module is imported, so ``physics-core identify``
never pays for NetworkTables start-up. Exit status: 0 success, 1 a failed check, 2 bad usage or a
bad config file.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: verb -> (module under physics_core.tools, one-line help)
VERBS: dict[str, tuple[str, str]] = {
    "run": ("daemon", "the coprocessor daemon: NT4 client in, /Catalyst/Physics out"),
    "demo": ("demo", "a simulated robot, an in-process NT server and the service; prints what it saw"),
    "sim": ("sim", "the simulated robot alone, as an NT server, for robot-free testing"),
    "validate": ("validate", "the simulation validation of the guide, against your robot model"),
    "replay": ("replay", "run recorded inputs through a fresh core; compare configs or drop a sensor"),
    "mismatch": ("mismatch", "sim versus real: locate the mismatch, name the missing physics, fit it"),
    "identify": ("identify", "offline kS/kV/kA/kG and battery resistance from a recording"),
    "check-config": ("check_config", "check a config file and what it asks of this machine; print what it describes"),
    "trend": ("trend", "what changed on the robot across an event's recordings, in which match, and what physics"),
}

EXIT_OK = 0
EXIT_CHECK_FAILED = 1
EXIT_USAGE = 2


def build_parser(verb: str | None = None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="physics-core",
        description="Physics Core for FRC coprocessors. Run 'physics-core VERB --help' for a verb.",
    )
    from physics_core import __version__

    parser.add_argument("--version", action="version", version=f"physics-core {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    for name, (module_name, help_text) in VERBS.items():
        verb_parser = sub.add_parser(name, help=help_text, description=help_text)
        if name == verb:
            module = importlib.import_module(f"physics_core.tools.{module_name}")
            module.add_arguments(verb_parser)
            verb_parser.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    verb = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(verb if verb in VERBS else None)
    if verb is None:
        args = parser.parse_args(argv)  # handles --help and --version
        parser.print_help()
        return EXIT_USAGE
    args = parser.parse_args(argv)
    try:
        return int(args._run(args))
    except KeyboardInterrupt:
        return EXIT_OK
    except BrokenPipeError:
        return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
