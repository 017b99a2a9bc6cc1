"""Seconds for ``physics-core mismatch`` to analyse a 30,000-sample recording (target <= 20 s).

A drivetrain side at 200 Hz (150 s of SysId-style ramps and steps) with friction and a 30 ms delay
the simulation left out; the simulation recording is as long. Timed: identifying the baseline from
the simulation plus the whole analysis (locate, select, correct), as the verb runs them. Not timed:
generating the recordings. ``python bench/mismatch_speed.py [--rows N]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from mismatch_cases import DRIVE, _data, _replace, run_plant, sysid_like  # noqa: E402

from physics_core.mismatch.analysis import analyse  # noqa: E402
from physics_core.mismatch.baseline import identify_baseline  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=30_000)
    args = parser.parse_args(argv)
    dt_s = 0.005
    t_end_s = args.rows * dt_s
    command = sysid_like(7.0, 7.0, 0.8, 3.0)
    real_plant = _replace(DRIVE, kS=0.3, delay_s=0.03)
    sim = _data("sim", "drivetrain", "m", run_plant(DRIVE, t_end_s, dt_s, command, np.random.default_rng(1), 0.02), False)
    real = _data("real", "drivetrain", "m", run_plant(real_plant, t_end_s, dt_s, command, np.random.default_rng(2), 0.02), False)
    started = time.perf_counter()
    baseline = identify_baseline(sim)
    identified = time.perf_counter()
    result = analyse(real, baseline)
    finished = time.perf_counter()
    total = finished - started
    print(f"rows: {len(real)} real, {len(sim)} simulated ({dt_s * 1000:.0f} ms rows)")
    print(f"baseline from the simulation: {identified - started:.2f} s")
    print(f"analysis (locate, select, correct): {finished - identified:.2f} s")
    print(f"total: {total:.2f} s (target <= 20 s)  {'MET' if total <= 20.0 else 'NOT MET'}")
    print(f"verdict: {result.verdict}")
    for f in result.findings:
        print(f"  {f.effect}: {', '.join(f'{k} = {v:.4g}' for k, v in f.parameters.items())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
