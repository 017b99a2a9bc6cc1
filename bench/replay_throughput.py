"""Replay throughput and validation run time: the figures behind the issue's speed targets.

    python bench/replay_throughput.py

Prints samples per second for a BALANCED replay (the core alone over assembled frames, and end
to end: read, assemble, replay) of a long simulated recording with every input, and of the real
team 302 log; then the wall time of the nine reference scenarios and of the whole validation.
Targets: >= 30,000 samples/s (600x real time at 50 Hz) and the nine scenarios in under 5 s.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from physics_core.config import default_config, load_config
from physics_core.simulation.validator import PhysicsValidator
from physics_core.tools.replay import core_factory, load_recording

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from recordings.sim_log import write_sim_log  # noqa: E402

REAL_LOG = Path("/work/shared/data/real/team302-2024-swerve-practice.wpilog")


def best_of(runs: int, fn) -> float:
    best = float("inf")
    for _ in range(runs):
        started = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - started)
    return best


def replay_figures(label: str, path: Path, config) -> None:
    loaded = load_recording(path, config)
    replay = loaded.replay
    n = replay.sample_count
    factory = core_factory(config)
    core_s = best_of(5, lambda: replay.run(factory))
    whole_s = best_of(2, lambda: load_recording(path, config).replay.run(factory))
    print(f"{label}: {n} samples ({replay.duration_s():.0f} s of robot time)")
    print(f"  core replay (BALANCED):       {n / core_s:10,.0f} samples/s  ({n / core_s * 0.02:,.0f}x real time)")
    print(f"  read + assemble + replay:     {n / whole_s:10,.0f} samples/s")


def main() -> None:
    config = default_config()
    with tempfile.TemporaryDirectory() as tmp:
        sim_log = write_sim_log(Path(tmp) / "long.wpilog", loops=15_000)
        from physics_core.config import parse_config

        replay_figures("simulated recording, every input", sim_log, parse_config({"vision": [{"name": "front"}]}))
    if REAL_LOG.exists():
        replay_figures("team 302 real log", REAL_LOG, load_config(ROOT / "config" / "team302-2024.toml"))
    validator = PhysicsValidator.from_config(config)
    nine_s = best_of(3, validator.run_reference)
    all_s = best_of(3, validator.run_all)
    print(f"validation: the nine reference scenarios {nine_s:.2f} s; all {len(validator.run_all().results)} scenarios {all_s:.2f} s")


if __name__ == "__main__":
    main()
