"""ADVANCED against BALANCED: the cost per update, and the validator's figures over many seeds.

    python bench/advanced_profile.py [--samples N] [--passes P] [--seeds S] [--skip-validation]

1. Cost. One seeded SimulatedRobot stream (realistic sensors, a figure-of-eight with speed steps,
   a slick patch now and then, a hit, a slipping module) is built once; both profiles replay the
   same samples, alternating, P times. Each sample's fastest of the P replays is kept (other
   processes preempt updates on a shared machine) and the median and p99 of those are printed,
   with the ADVANCED/BALANCED ratio (issue 9's target: p99 within 4x).
2. Figures. PhysicsValidator.run_all() for seeds 0..S-1 on every robot model of
   bench/validation_sweep.py, both profiles: how many seeds pass every judged scenario, and the
   min / mean / max of the estimation-error figures: scenario 1's improvement (the reference's
   wheel model), the same manoeuvre on velocity-controlled wheels, scenario 8's clean and
   miscalibrated biases, and the release-prediction error.
3. Scenario 8's correct-radius drive graded by RMS against the truth as well as by the
   validator's signed mean (seeds 0-9 of the reference robot).
4. Brake recovery: the mean velocity error against the truth over the 0.2-0.6 s after a
   4.5 -> 2 m/s brake on gripping wheels (tests/advanced/test_wheel_lag.py's drive, seeds 0-9).
5. Every other metric. For each robot, every metric of every scenario both profiles run, by its
   mean over the seeds: the ones where the profiles differ are printed, and a metric whose name
   says which way is better (an error, a latency, an improvement) is marked where ADVANCED is
   worse: "no regression elsewhere" over everything the validator measures, not a chosen list.
"""

from __future__ import annotations

import argparse
import gc
import math
import statistics
import sys
import time
from pathlib import Path

from physics_core.core.physics_core import PhysicsCore
from physics_core.models.robot import RobotModel
from physics_core.simulation.robot import REALISTIC_SENSORS, SimulatedRobot
from physics_core.simulation.validator import PhysicsValidator

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from advanced.drives import brake_errors, clean_drive_errors  # noqa: E402  (the tests' drives)
from validation_sweep import robots  # noqa: E402  (the validator's robot models, one list)

MODULES = ((0.37, 0.37), (0.37, -0.37), (-0.37, 0.37), (-0.37, -0.37))
P99_RATIO_TARGET = 4.0

FIGURES = (
    ("Fused velocity beats encoders during slip", "improvement", "slip improvement (reference wheels)"),
    ("on velocity-controlled wheels", "improvement", "slip improvement (velocity-controlled wheels)"),
    ("A wrong wheel radius shows up as sensor disagreement", "correct radius (m/s)", "scenario 8 clean bias (m/s)"),
    ("A wrong wheel radius shows up as sensor disagreement", "6% error (m/s)", "scenario 8 6% bias (m/s)"),
    ("Release-state prediction beats aiming from the present", "predicted mean error (m)", "release error (m)"),
    ("Confidence falls without vision and recovers with it", "with vision", "confidence with vision"),
    ("The robot clock going back mid-run is survived", "worst velocity error (m/s)",
     "clock going back: worst velocity error a second later (m/s)"),
)
#: a difference in a metric's mean below this is rounding, not a change
SAME_WITHIN = 1e-9


#: scenario 8's figures are the wheels-vs-IMU disagreement, not an error of the estimate: with
#: the right radius it should be small; with a 6 % wrong one it must stand out (the scenario's
#: pass judges that), so what is graded is how far it stands out above the clean figure
RADIUS = "A wrong wheel radius shows up as sensor disagreement"
SEPARATION = "6% error minus correct radius (m/s)"
DIRECTION_OF = {(RADIUS, "correct radius (m/s)"): -1, (RADIUS, "6% error (m/s)"): 0,
                (RADIUS, SEPARATION): 1}


def better_direction(scenario: str, metric: str) -> int:
    """-1 where lower is better (errors, latencies), +1 where higher is (improvements), 0 where
    the name does not say (counts, speeds, confidences: the scenario's pass judges those)."""
    if (scenario, metric) in DIRECTION_OF:
        return DIRECTION_OF[(scenario, metric)]
    name = metric.lower()
    if "improvement" in name:
        return 1
    if "error" in name or "latency" in name:
        return -1
    return 0


def every_metric(means: dict[str, dict[tuple[str, str], float]]) -> None:
    """Print each metric both profiles measured whose mean differs, and the regressions."""
    balanced, advanced = means["BALANCED"], means["ADVANCED"]
    shared = [key for key in balanced if key in advanced]
    differing = [key for key in shared if abs(advanced[key] - balanced[key]) > SAME_WITHIN]
    worse = [key for key in differing
             if better_direction(*key) * (advanced[key] - balanced[key]) < 0]
    print(f"- every metric: {len(shared)} measured by both, {len(shared) - len(differing)} equal, "
          f"{len(differing)} differ, ADVANCED worse on {len(worse)} of those with a direction")
    for scenario, metric in differing:
        b, a = balanced[(scenario, metric)], advanced[(scenario, metric)]
        direction = better_direction(scenario, metric)
        verdict = ("" if direction == 0 else
                   "  ADVANCED WORSE" if (scenario, metric) in worse else "  ADVANCED better")
        print(f"    {scenario} / {metric}: BALANCED {b:.4f} | ADVANCED {a:.4f}{verdict}")


def build_stream(count: int, seed: int = 7):
    """(sample, observation-or-None) pairs from a simulated match-like drive."""
    robot = RobotModel(54.4, 0.74, 0.74, 0.0508, 0.20, 0.9)
    sim = SimulatedRobot(robot, MODULES, seed=seed, sensors=REALISTIC_SENSORS)
    stream = []
    for i in range(count):
        t = i * 0.02
        phase = t * 0.4
        sim.command(3.0 * math.sin(phase) + 1.0 * (i // 150 % 2), 1.2 * math.sin(0.7 * phase),
                    1.0 * math.cos(0.5 * phase))
        if i % 900 == 300:
            sim.set_friction_scale(0.25)
        elif i % 900 == 340:
            sim.set_friction_scale(1.0)
        if i % 1300 == 650:
            sim.apply_push(0.0, -18.0)
        if i % 1100 == 500:
            sim.set_module_slip_bias(2, 1.5)
        elif i % 1100 == 520:
            sim.clear_module_slip_bias()
        sim.step()
        sample = sim.sample()
        stream.append((sample, sim.vision_pose() if i % 5 == 0 else None))
    return stream


def time_profile(profile: str, stream) -> list[int]:
    core = PhysicsCore(RobotModel(54.4, 0.74, 0.74, 0.0508, 0.20, 0.9), module_positions_m=MODULES,
                       profile=profile, release_delay_s=0.12)
    out = []
    clock = time.perf_counter_ns
    gc.disable()
    try:
        for sample, observation in stream:
            if observation is not None:
                core.observe(observation)
            start = clock()
            core.update(sample)
            out.append(clock() - start)
    finally:
        gc.enable()
    return out


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    index = min(len(ordered) - 1, max(0, math.ceil(q * len(ordered)) - 1))
    return ordered[index]


def cost(samples: int, passes: int) -> None:
    stream = build_stream(samples)
    best = {"BALANCED": [math.inf] * samples, "ADVANCED": [math.inf] * samples}
    for _ in range(passes):
        for profile in ("BALANCED", "ADVANCED"):
            times = time_profile(profile, stream)
            kept = best[profile]
            for i, ns in enumerate(times):
                if ns < kept[i]:
                    kept[i] = ns
    print(f"## cost per update: {samples} samples, each sample's fastest of {passes} replays")
    figures = {}
    for profile, times in best.items():
        us = [ns / 1000.0 for ns in times]
        figures[profile] = (statistics.median(us), percentile(us, 0.99))
        print(f"- {profile:<9} median {figures[profile][0]:6.1f} us, p99 {figures[profile][1]:6.1f} us")
    ratio_median = figures["ADVANCED"][0] / figures["BALANCED"][0]
    ratio_p99 = figures["ADVANCED"][1] / figures["BALANCED"][1]
    verdict = "within" if ratio_p99 <= P99_RATIO_TARGET else "OVER"
    print(f"- ADVANCED / BALANCED: median {ratio_median:.2f}x, p99 {ratio_p99:.2f}x "
          f"({verdict} the {P99_RATIO_TARGET:.0f}x target)")


def validation(seeds: int) -> None:
    print(f"\n## validator, seeds 0-{seeds - 1}, every robot model of bench/validation_sweep.py")
    for label, (robot, modules, delay) in robots().items():
        started = time.perf_counter()
        rows = {}
        means: dict[str, dict[tuple[str, str], float]] = {}
        for profile in ("BALANCED", "ADVANCED"):
            all_pass = 0
            failures: dict[str, int] = {}
            values: dict[str, list[float]] = {}
            every: dict[tuple[str, str], list[float]] = {}
            for seed in range(seeds):
                report = PhysicsValidator(robot, modules, seed=seed, release_delay_s=delay,
                                          profile=profile).run_all()
                all_pass += report.all_passed
                for result in report.failures:
                    failures[result.name] = failures.get(result.name, 0) + 1
                for result in report.results:
                    metrics = dict(result.metrics)
                    if result.name == RADIUS:
                        metrics[SEPARATION] = metrics["6% error (m/s)"] - metrics["correct radius (m/s)"]
                    for key, value in metrics.items():
                        if isinstance(value, (int, float)) and math.isfinite(value):
                            every.setdefault((result.name, key), []).append(float(value))
                    for name, key, title in FIGURES:
                        if name in result.name and key in result.metrics and math.isfinite(result.metrics[key]):
                            values.setdefault(title, []).append(result.metrics[key])
            rows[profile] = (all_pass, failures, values)
            means[profile] = {key: statistics.fmean(v) for key, v in every.items()}
        print(f"\n### {label} ({time.perf_counter() - started:.0f} s)")
        for profile, (all_pass, failures, _) in rows.items():
            failed = "; ".join(f"{name}: {count} seeds" for name, count in failures.items()) or "none"
            print(f"- {profile}: {all_pass}/{seeds} seeds pass every judged scenario (failures: {failed})")
        for _, _, title in FIGURES:
            cells = []
            for profile, (_, _, values) in rows.items():
                v = values.get(title, [])
                cells.append(f"{profile} {min(v):.4f} / {statistics.fmean(v):.4f} / {max(v):.4f}" if v else f"{profile} -")
            print(f"- {title} (min / mean / max): " + " | ".join(cells))
        every_metric(means)


def clean_radius_rms(seeds: int) -> None:
    """Scenario 8's correct-radius drive (1, 3, 4.5, 2 m/s steps), graded by RMS against the truth.

    The validator's figure is |mean signed speed error|: the wheels' lag errors in the three
    speed-ups (negative) and the brake (positive) cancel, so a filter with less lag can score
    worse on it while being nearer the truth at every step. This prints both.
    """
    label, (robot, modules, delay) = list(robots().items())[1]
    print(f"\n## scenario 8, correct radius, {label}, seeds 0-{seeds - 1}: speed error against the truth (m/s)")
    for profile in ("BALANCED", "ADVANCED"):
        signed, rms = [], []
        for seed in range(seeds):
            validator = PhysicsValidator(robot, modules, seed=seed, release_delay_s=delay, profile=profile)
            errors = clean_drive_errors(validator)
            signed.append(abs(statistics.fmean(errors)))
            rms.append(math.sqrt(statistics.fmean(e * e for e in errors)))
        print(f"- {profile:<9} |mean| {statistics.fmean(signed):.4f} (the validator's figure), "
              f"RMS {min(rms):.4f} / {statistics.fmean(rms):.4f} / {max(rms):.4f}")


def brake_recovery(seeds: int) -> None:
    """Mean |velocity - truth| over the 0.2-0.6 s after a 4.5 -> 2 m/s brake (clean sensors)."""
    label, (robot, modules, _) = list(robots().items())[1]
    print(f"\n## brake recovery, {label}, seeds 0-{seeds - 1}: mean velocity error 0.2-0.6 s after "
          "a 4.5 -> 2 m/s brake (m/s)")
    for profile in ("BALANCED", "ADVANCED"):
        means = []
        for seed in range(seeds):
            errors = brake_errors(robot, modules, profile, seed)
            means.append(statistics.fmean(errors))
        print(f"- {profile:<9} {min(means):.4f} / {statistics.fmean(means):.4f} / {max(means):.4f}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=6000)
    parser.add_argument("--passes", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--skip-validation", action="store_true")
    args = parser.parse_args()
    cost(args.samples, args.passes)
    if not args.skip_validation:
        validation(args.seeds)
        clean_radius_rms(min(args.seeds, 10))
        brake_recovery(min(args.seeds, 10))


if __name__ == "__main__":
    main()
