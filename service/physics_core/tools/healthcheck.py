"""The container HEALTHCHECK: is the heartbeat file the daemon's loop touches fresh?

``python -m physics_core.tools.healthcheck [FILE] [--max-age S]`` exits 0 when FILE was touched
within S seconds (default 5), 1 otherwise, with one line saying why. It reads the same signal as
the systemd watchdog: the estimator loop itself is alive.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

DEFAULT_FILE = "/run/physics-core/heartbeat"


def check(path: Path, max_age_s: float, now_s: float | None = None) -> tuple[bool, str]:
    """(healthy, one line) for the heartbeat file at ``path``."""
    try:
        modified = path.stat().st_mtime
    except OSError as error:
        return False, f"{path}: no heartbeat file ({error.strerror or error})"
    age_s = (time.time() if now_s is None else now_s) - modified
    if age_s > max_age_s:
        return False, f"{path}: heartbeat {age_s:.1f} s old (more than {max_age_s:g} s): the loop is stuck or stopped"
    return True, f"{path}: heartbeat {age_s:.1f} s old"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m physics_core.tools.healthcheck", description=__doc__.splitlines()[0])
    parser.add_argument("file", nargs="?", default=DEFAULT_FILE, help=f"the heartbeat file (default {DEFAULT_FILE})")
    parser.add_argument("--max-age", type=float, default=5.0, metavar="S", help="the oldest healthy heartbeat (s)")
    args = parser.parse_args(argv)
    healthy, line = check(Path(args.file), args.max_age)
    print(line)
    return 0 if healthy else 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
