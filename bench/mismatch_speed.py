"""Seconds for ``physics-core mismatch`` on a 30,000-sample recording (target <= 20 s) and on a
30-minute practice session at 50 Hz (target <= 60 s).

The first: a drivetrain side at 200 Hz (150 s of SysId-style ramps and steps) with friction and a
30 ms delay the simulation left out; the simulation recording is as long. Timed: identifying the
baseline from the simulation plus the whole analysis (locate, select, correct), as the verb runs
them.

The second: an AdvantageKit-format swerve log of a practice session (``practice_log.py``: enabled
stints of closed-loop driving with rests, disabled between them; 90,000 loops of 20 ms), module 2
with 0.3 V more friction than the simulation log has. Timed: the verb itself, ``physics-core
mismatch --sim sim.wpilog --real real.wpilog --mechanism Module2`` (reading both logs, enabled
stretches, baseline, analysis), then ``--swerve`` (all four modules and the comparison).

Not timed: generating the recordings. ``python bench/mismatch_speed.py [--rows N] [--minutes M]``
(``--minutes 0`` skips the practice session).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import contextlib  # noqa: E402
import io  # noqa: E402
import tempfile  # noqa: E402

import practice_log  # noqa: E402
from mismatch_cases import DRIVE, _data, _replace, run_plant, sysid_like  # noqa: E402

from physics_core.mismatch.analysis import analyse  # noqa: E402
from physics_core.mismatch.baseline import identify_baseline  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=30_000)
    parser.add_argument("--minutes", type=float, default=30.0, help="practice session length (0: skip it)")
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
    if args.minutes > 0:
        practice(args.minutes)
    return 0


def practice(minutes: float) -> None:
    """The verb on a practice session's AdvantageKit logs, one module and then all four."""
    from physics_core.tools.cli import main as cli

    plants = [practice_log.SIM_MODULE] * practice_log.MODULES
    plants[2] = practice_log.DrivePlant(kS=practice_log.SIM_MODULE.kS + 0.3)
    with tempfile.TemporaryDirectory() as folder:
        sim, real = practice_log.swerve_pair(Path(folder), plants, minutes * 60.0, seed=5, match=False)
        loops = int(round(minutes * 60.0 / practice_log.LOOP_S))
        print(f"practice session: {minutes:g} min at 50 Hz ({loops} loops), AdvantageKit swerve logs of "
              f"{real.stat().st_size / 1e6:.0f} MB each")
        for label, extra in (("one module (--mechanism Module2)", ["--mechanism", "Module2"]),
                             ("four modules (--swerve)", ["--swerve"])):
            out = io.StringIO()
            started = time.perf_counter()
            with contextlib.redirect_stdout(out):
                code = cli(["mismatch", "--sim", str(sim), "--real", str(real), *extra])
            seconds = time.perf_counter() - started
            lines = out.getvalue().strip().splitlines() or [f"exit {code}"]
            verdict = lines[-1] if "--swerve" in extra else lines[0]  # the comparison, or the verdict
            print(f"{label}: {seconds:.2f} s (target <= 60 s)  {'MET' if seconds <= 60.0 and code == 0 else 'NOT MET'}")
            print(f"  {verdict}")


if __name__ == "__main__":
    sys.exit(main())
