"""Replay throughput and validation run time: the figures behind the issue's speed targets.

    python bench/replay_throughput.py

Prints samples per second for a BALANCED replay (the core alone over assembled frames; reading
the .wpilog into its inputs alone; reading and assembling; and end to end: read, assemble,
replay and the frees, under the CLI's ``one_shot_heap`` as ``physics-core replay`` runs them) of
a long simulated recording with every input, and of the real team 302 log, each with its ratio
to the target; then the wall time of the nine reference scenarios and of the whole validation.
Targets: >= 30,000 samples/s (600x real time at 50 Hz) and the nine scenarios in under 5 s.
Figures are the best of five runs, by wall time and by CPU time: on a shared machine they move
with its load (the CPU-time ones less).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from physics_core.config import default_config, load_config
from physics_core.simulation.validator import PhysicsValidator
from physics_core.adapters.recordings.wpilog_reader import read_inputs
from physics_core.tools.replay import core_factory, extension_topics, extensions_for, load_recording, one_shot_heap

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from recordings.sim_log import write_sim_log  # noqa: E402
from shared_data import TEAM302_WPILOG  # noqa: E402

REAL_LOG = TEAM302_WPILOG
#: issue 8: samples per second for a BALANCED replay
TARGET_SAMPLES_PER_S = 30_000


def best_of(runs: int, fn) -> float:
    best = float("inf")
    for _ in range(runs):
        started = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - started)
    return best


def best_of_both(runs: int, fn) -> tuple[float, float]:
    """(best wall time, best CPU time of this process) in seconds: on a shared machine the CPU
    time is the steadier figure (the wall time includes waiting for a core)."""
    wall, cpu = float("inf"), float("inf")
    for _ in range(runs):
        started, started_cpu = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - started)
        cpu = min(cpu, time.process_time() - started_cpu)
    return wall, cpu


def one_shot(fn) -> None:
    """``fn()`` and the frees of what it made under the CLI's ``one_shot_heap``, as ``physics-core
    replay`` runs its load and replay (no collector pass over the frames and states after)."""
    with one_shot_heap():
        fn()


def rate_line(label: str, samples: int, times: tuple[float, float]) -> None:
    rate, cpu_rate = samples / times[0], samples / times[1]
    print(f"  {label:<27}{rate:9,.0f} samples/s = {rate / TARGET_SAMPLES_PER_S:4.2f}x target "
          f"({rate * 0.02:,.0f}x real time); by CPU time {cpu_rate:9,.0f} = {cpu_rate / TARGET_SAMPLES_PER_S:4.2f}x")


def replay_figures(label: str, path: Path, config) -> None:
    loaded = load_recording(path, config)
    replay = loaded.replay
    n = replay.sample_count
    factory = core_factory(config)
    topics = extension_topics(extensions_for(config))
    core_s = best_of_both(5, lambda: replay.run(factory))
    read_s = best_of_both(5, lambda: read_inputs(path, config, extra_topics=topics))
    load_s = best_of_both(5, lambda: load_recording(path, config))
    whole_s = best_of_both(5, lambda: one_shot(lambda: load_recording(path, config).replay.run(factory)))
    print(f"{label}: {n} samples ({replay.duration_s():.0f} s of robot time); "
          f"target {TARGET_SAMPLES_PER_S:,} samples/s")
    rate_line("core replay (BALANCED):", n, core_s)
    rate_line("read (.wpilog to inputs):", n, read_s)
    rate_line("read + assemble:", n, load_s)
    rate_line("read + assemble + replay:", n, whole_s)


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
