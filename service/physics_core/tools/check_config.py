"""``physics-core check-config FILE``: say what a config file describes, or what is wrong with it."""

from __future__ import annotations

import argparse
import sys

from physics_core.config import ConfigError, load_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="the TOML config file to check")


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
    return 0
