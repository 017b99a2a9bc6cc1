"""Microseconds per BALANCED ``PhysicsCore.update()``, and per whole daemon frame, over a long stream.

Builds a seeded synthetic stream of 50,000 samples at 50 Hz (about 17 minutes of driving: swerve
module states, robot-relative IMU acceleration with noise, yaw rate, a turning figure-of-eight
with speed changes, now and then a slipping module and a hit), times each ``update()`` with
``perf_counter_ns`` and prints the median and p99 against the budgets (median <= 30 us,
p99 <= 100 us) and the ratio to the Java reference's ~0.9 us per update (JIT-compiled).
Then it times what the daemon pays per frame: ``update`` + ``analyze()`` + ``telemetry()`` +
``health(now)`` + ``predict_launch_state()``, each part and the whole frame (budget: median
<= 50 us, p99 <= 100 us), against the same ~0.9 us (the reference publishes from inside its
update). The parts are timed back to back, so the frame figure includes four extra clock reads.

    python bench/core_update.py [--samples N] [--seed S] [--passes P]

On a shared machine other processes preempt some updates; the first-pass figures include that,
the per-sample best-of-P figures (each sample's fastest of P replays) do not. Both are printed.

The real recording in /work/shared/data/real has no IMU and only 3 of 4 module states, so it
would not exercise the BALANCED diagnostics; this stream does.
"""

from __future__ import annotations

import argparse
import math
import os
import random
import statistics
import sys
import time

from physics_core.core.physics_core import PhysicsCore
from physics_core.gc_pause import without_gc_passes
from physics_core.core.types import ChassisSpeeds, ModuleState, PhysicsSample, Pose2, Vector2
from physics_core.models.robot import RobotModel

MODULES = ((0.37, 0.37), (0.37, -0.37), (-0.37, 0.37), (-0.37, -0.37))
#: issue 17's budgets: update() median <= 30 us, the whole daemon frame median <= 50 us
TARGET_MEDIAN_US = 30.0
TARGET_FRAME_MEDIAN_US = 50.0
TARGET_P99_US = 100.0
JAVA_REFERENCE_US = 0.9


def build_stream(count: int, seed: int) -> list[PhysicsSample]:
    rng = random.Random(seed)
    samples = []
    x = y = heading = 0.0
    prev_vx = prev_vy = 0.0
    dt = 0.02
    for i in range(count):
        t = i * dt
        phase = t * 0.4
        vx = 3.0 * math.sin(phase) + 0.5 * math.sin(3.1 * phase)
        vy = 1.5 * math.sin(0.7 * phase)
        omega = 1.2 * math.cos(0.5 * phase)
        ax_robot = (vx - prev_vx) / dt + rng.gauss(0.0, 0.25)
        ay_robot = (vy - prev_vy) / dt + rng.gauss(0.0, 0.25)
        if i % 997 == 500:
            ay_robot -= 18.0  # a hit now and then
        prev_vx, prev_vy = vx, vy
        modules = []
        for k, (mx, my) in enumerate(MODULES):
            px = vx - omega * my
            py = vy + omega * mx
            speed = math.hypot(px, py) + rng.gauss(0.0, 0.015)
            if i % 1500 < 20 and k == 1:
                speed += 1.5  # a slipping module
            modules.append(ModuleState(speed, math.atan2(py, px)))
        cos_h, sin_h = math.cos(heading), math.sin(heading)
        x += (vx * cos_h - vy * sin_h) * dt
        y += (vx * sin_h + vy * cos_h) * dt
        heading += omega * dt
        samples.append(
            PhysicsSample(
                t,
                Pose2(x, y, heading),
                ChassisSpeeds(vx, vy, omega),
                tuple(modules),
                Vector2(ax_robot, ay_robot),
                omega + rng.gauss(0.0, 0.004),
            )
        )
    return samples


def _core() -> PhysicsCore:
    robot = RobotModel(mass_kg=54.4, track_width_m=0.74, wheelbase_m=0.74)
    return PhysicsCore(robot, MODULES, profile="BALANCED", release_delay_s=0.12)


def measure(samples: list[PhysicsSample]) -> list[float]:
    """Microseconds of each ``update()``."""
    core = _core()
    update = core.update
    clock = time.perf_counter_ns
    timings = []
    append = timings.append
    with without_gc_passes():  # the daemon's loop allocates little; keep collector pauses out of the figure
        for s in samples:
            start = clock()
            update(s)
            append(clock() - start)
    return [ns / 1000.0 for ns in timings]


FRAME_PARTS = ("update", "analyze", "telemetry", "health", "launch", "whole frame")


def measure_frame(samples: list[PhysicsSample]) -> list[list[float]]:
    """Microseconds of each part of each daemon frame, in FRAME_PARTS order (the last is the sum)."""
    core = _core()
    update = core.update
    analyze = core.analyze
    telemetry = core.telemetry
    health = core.health
    launch = core.predict_launch_state
    clock = time.perf_counter_ns
    rows: list[tuple[int, int, int, int, int, int]] = []
    append = rows.append
    with without_gc_passes():
        for s in samples:
            t0 = clock()
            update(s)
            t1 = clock()
            analyze()
            t2 = clock()
            telemetry()
            t3 = clock()
            health(s.timestamp_s)
            t4 = clock()
            launch()
            t5 = clock()
            append((t0, t1, t2, t3, t4, t5))
    parts: list[list[float]] = [[] for _ in FRAME_PARTS]
    for t0, t1, t2, t3, t4, t5 in rows:
        parts[0].append((t1 - t0) / 1000.0)
        parts[1].append((t2 - t1) / 1000.0)
        parts[2].append((t3 - t2) / 1000.0)
        parts[3].append((t4 - t3) / 1000.0)
        parts[4].append((t5 - t4) / 1000.0)
        parts[5].append((t5 - t0) / 1000.0)
    return parts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=50_000)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--passes", type=int, default=3,
                        help="replays of the stream; the best-of figure takes each sample's fastest")
    args = parser.parse_args(argv)
    samples = build_stream(args.samples, args.seed)
    measure(samples[:2000])  # warm-up: imports, caches, branch history
    passes = [measure(samples) for _ in range(max(1, args.passes))]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"PhysicsCore.update() BALANCED, {len(samples)} samples x {len(passes)} passes "
          f"(python {sys.version.split()[0]}, {os.cpu_count()} cores, load average {load:.1f})")
    report("first pass, as measured", passes[0])
    if len(passes) > 1:
        # Each sample's fastest pass: the cost of the code without other processes' preemption.
        report(f"per-sample best of {len(passes)}", [min(ts) for ts in zip(*passes)])
    measure_frame(samples[:2000])
    frames = [measure_frame(samples) for _ in range(max(1, args.passes))]
    print(f"whole daemon frame (update + analyze + telemetry + health + launch), "
          f"{len(samples)} samples x {len(frames)} passes")
    report_frame("first pass, as measured", frames[0])
    if len(frames) > 1:
        best = [[min(ts) for ts in zip(*(f[k] for f in frames))] for k in range(len(FRAME_PARTS))]
        report_frame(f"per-sample best of {len(frames)}", best)
    return 0


def percentile_99(us_sorted: list[float]) -> float:
    return us_sorted[min(len(us_sorted) - 1, int(0.99 * len(us_sorted)))]


def report_frame(label: str, parts: list[list[float]]) -> None:
    """One line per part: median and p99, each against its target and the Java reference."""
    print(f"  {label}:")
    print(f"    {'part':<12} {'median us':>9} {'/target':>7} {'/java':>6}   {'p99 us':>7} {'/target':>7}")
    for name, us in zip(FRAME_PARTS, parts):
        us_sorted = sorted(us)
        median = statistics.median(us_sorted)
        p99 = percentile_99(us_sorted)
        print(f"    {name:<12} {median:9.2f} {median / TARGET_MEDIAN_US:7.2f} "
              f"{median / JAVA_REFERENCE_US:5.1f}x   {p99:7.2f} {p99 / TARGET_P99_US:7.2f}")
    whole = sorted(parts[-1])
    median = statistics.median(whole)
    p99 = percentile_99(whole)
    print(f"    whole frame: median {'OK' if median <= TARGET_FRAME_MEDIAN_US else 'OVER'} "
          f"(<= {TARGET_FRAME_MEDIAN_US:.0f} us), p99 {'OK' if p99 <= TARGET_P99_US else 'OVER'} "
          f"(<= {TARGET_P99_US:.0f} us); {median / 20_000 * 100:.3f}% of a 20 ms robot loop")


def report(label: str, us: list[float]) -> None:
    us_sorted = sorted(us)
    median = statistics.median(us_sorted)
    p99 = percentile_99(us_sorted)
    print(f"  {label}:")
    print(f"    median {median:7.2f} us   target <= {TARGET_MEDIAN_US:.0f} us   "
          f"{'OK' if median <= TARGET_MEDIAN_US else 'OVER'}")
    print(f"    p99    {p99:7.2f} us   target <= {TARGET_P99_US:.0f} us  "
          f"{'OK' if p99 <= TARGET_P99_US else 'OVER'}")
    print(f"    mean   {statistics.fmean(us):7.2f} us   max {us_sorted[-1]:.1f} us")
    print(f"    {median / JAVA_REFERENCE_US:.0f}x the Java reference's ~{JAVA_REFERENCE_US} us per "
          f"update (JIT-compiled); {median / 20_000 * 100:.3f}% of a 20 ms robot loop")


if __name__ == "__main__":
    raise SystemExit(main())
