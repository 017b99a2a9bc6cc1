"""``physics-core validate``: the guide's simulation validation, against your own robot model.

Runs every scenario (the reference's nine, the guards it lacks, and the informational
velocity-controlled-wheels figure) for the config's robot, or the guide's example robot when no
config is given, and prints the report with the reference's figures beside ours; ``--json``
prints the machine-readable form instead. With ``--profile ADVANCED`` BALANCED runs the same
seed beside it and the report shows both profiles side by side (``compared_with`` in the JSON).
Exit 0 when every judged scenario passes, 1 otherwise, 2 for a bad config or bad usage.
"""

from __future__ import annotations

import argparse
import json
import sys

from physics_core.config import PROFILES, config_or_default, config_problem_lines
from physics_core.errors import ConfigurationError
from physics_core.simulation.robot import DEFAULT_SEED


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", metavar="FILE", help="your robot's TOML config (default: the guide's example robot)")
    parser.add_argument(
        "--profile", metavar="P", type=str.upper, choices=PROFILES,
        help=f"compute profile to validate ({', '.join(PROFILES)}; default: the config's)",
    )
    parser.add_argument("--seed", metavar="N", type=int, default=DEFAULT_SEED,
                        help=f"simulator noise seed (default {DEFAULT_SEED})")
    parser.add_argument("--json", action="store_true", help="print the result as JSON on stdout")


def run(args: argparse.Namespace) -> int:
    from physics_core.simulation.validator import PhysicsValidator, describe_side_by_side

    try:
        config = config_or_default(args.config)
        validator = PhysicsValidator.from_config(config, seed=args.seed, profile=args.profile)
    except (ConfigurationError, ValueError) as exc:  # a ConfigError is a ConfigurationError
        for line in config_problem_lines(exc, args.config):
            print(line, file=sys.stderr)
        return 2
    report = validator.run_all()
    baseline = None
    if report.profile == "ADVANCED":
        # ADVANCED is judged against what it replaces: BALANCED runs the same seed beside it.
        baseline = PhysicsValidator.from_config(config, seed=args.seed, profile="BALANCED").run_all()
    if args.json:
        if baseline is None:
            print(report.to_json())
        else:
            print(json.dumps({**report.to_dict(), "compared_with": baseline.to_dict()}, indent=2))
    else:
        print(f"robot: {config.source} - {report.robot}")
        print(f"profile {report.profile}, seed {report.seed}")
        if baseline is None:
            print(report.describe())
        else:
            print(describe_side_by_side((report, baseline)))
            print(f"(exit status from {report.profile} alone; BALANCED is shown for comparison)")
    return 0 if report.all_passed else 1
