"""Replay end to end as a user runs it, and validation run time: the figures behind the budgets.

    python bench/replay_throughput.py [--before OTHER/.venv/bin/physics-core]

Times ``physics-core replay LOG`` run as a process, imports included, on a 3-minute match (9,000
samples at 50 Hz, a simulated recording with every input) and on the real team 302 log, against
the budget: a 3-minute match in <= 1 s. ``--before`` runs another checkout's ``physics-core`` on
the same files in the same run (its figure and the ratio printed beside this one's, and whether
both printed the same lines). Then this checkout's split inside one process (reading the .wpilog
into events; reading and assembling; the core replay), and the wall time of the validation
scenarios (budget: all of them in <= 1 s). Figures are the best of five runs, by wall time and
by CPU time: on a shared machine they move with its load (the CPU-time ones less).
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from physics_core.adapters.recordings.wpilog_reader import read_inputs
from physics_core.config import default_config, load_config
from physics_core.simulation.validator import PhysicsValidator
from physics_core.tools.replay import core_factory, extension_topics, extensions_for, load_recording

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from recordings.sim_log import write_sim_log  # noqa: E402
from shared_data import TEAM302_WPILOG  # noqa: E402

#: issue 17: a 3-minute match (9,000 samples at 50 Hz) replays end to end, as a process, in this
MATCH_BUDGET_S = 1.0
MATCH_SAMPLES = 9_000
#: issue 17: every validation scenario in this
VALIDATION_BUDGET_S = 1.0
THIS = Path(sys.executable).parent / "physics-core"


def best_of_both(runs: int, fn) -> tuple[float, float]:
    """(best wall time, best CPU time of this process) in seconds."""
    wall, cpu = float("inf"), float("inf")
    for _ in range(runs):
        started, started_cpu = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - started)
        cpu = min(cpu, time.process_time() - started_cpu)
    return wall, cpu


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_cli(executable: Path, log: Path, config: Path, runs: int = 5) -> tuple[float, float, str]:
    """(best wall time, best CPU time, stdout) of ``executable replay LOG --config CONFIG``."""
    wall, cpu, out = float("inf"), float("inf"), ""
    for _ in range(runs):
        started, started_cpu = time.perf_counter(), _children_cpu_s()
        done = subprocess.run([str(executable), "replay", str(log), "--config", str(config)],
                              capture_output=True, text=True, check=True)
        wall = min(wall, time.perf_counter() - started)
        cpu = min(cpu, _children_cpu_s() - started_cpu)
        out = done.stdout
    return wall, cpu, out


def end_to_end(label: str, log: Path, config: Path, samples: int, before: Path | None) -> None:
    """``physics-core replay`` as a process: this checkout's, and ``before``'s when given; the
    3-minute match against its budget."""
    budget = f" = {{:4.2f}}x the {MATCH_BUDGET_S:.0f} s budget" if samples == MATCH_SAMPLES else ""
    wall, cpu, out = run_cli(THIS, log, config)
    print(f"{label}: {samples} samples, `physics-core replay` as a process, imports included")
    print(f"  this checkout: {wall:5.2f} s wall{budget.format(wall / MATCH_BUDGET_S)}, {cpu:5.2f} s CPU")
    if before is not None:
        before_wall, before_cpu, before_out = run_cli(before, log, config)
        print(f"  before ({before}): {before_wall:5.2f} s wall{budget.format(before_wall / MATCH_BUDGET_S)}, "
              f"{before_cpu:5.2f} s CPU")
        print(f"  this checkout / before: {wall / before_wall:4.2f}x wall, {cpu / before_cpu:4.2f}x CPU; "
              f"the same lines printed: {'yes' if out == before_out else 'NO'}")


def split(label: str, path: Path, config) -> None:
    """Inside one process: reading, reading + assembling, and the core replay alone."""
    loaded = load_recording(path, config)
    replay = loaded.replay
    factory = core_factory(config)
    topics = extension_topics(extensions_for(config))
    read_s = best_of_both(5, lambda: read_inputs(path, config, extra_topics=topics))
    load_s = best_of_both(5, lambda: load_recording(path, config))
    core_s = best_of_both(5, lambda: replay.run(factory))
    print(f"  in one process ({replay.sample_count} samples), wall / CPU: read {read_s[0]:.3f} / {read_s[1]:.3f} s; "
          f"read + assemble {load_s[0]:.3f} / {load_s[1]:.3f} s; core replay (BALANCED) "
          f"{core_s[0]:.3f} / {core_s[1]:.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--before", type=Path, help="another checkout's physics-core, run on the same files")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        sim_log = write_sim_log(Path(tmp) / "match.wpilog", loops=MATCH_SAMPLES)
        camera = Path(tmp) / "camera.toml"
        camera.write_text('[[vision]]\nname = "front"\n')
        end_to_end("3-minute match, simulated, every input", sim_log, camera, MATCH_SAMPLES, args.before)
        split("3-minute match", sim_log, load_config(camera))
    if TEAM302_WPILOG.exists():
        team302 = ROOT / "config" / "team302-2024.toml"
        samples = load_recording(TEAM302_WPILOG, load_config(team302)).replay.sample_count
        end_to_end("team 302 real log", TEAM302_WPILOG, team302, samples, args.before)
        split("team 302 real log", TEAM302_WPILOG, load_config(team302))
    validator = PhysicsValidator.from_config(default_config())
    count = len(validator.run_all().results)
    all_s = best_of_both(3, validator.run_all)[0]
    print(f"validation: all {count} scenarios {all_s:.2f} s = {all_s / VALIDATION_BUDGET_S:4.2f}x the "
          f"{VALIDATION_BUDGET_S:.0f} s budget")


if __name__ == "__main__":
    main()
