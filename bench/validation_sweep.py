"""Run the whole validation for several robot models over seeds 0-49 and print the figures.

    python bench/validation_sweep.py [--seeds 50] [--profile BALANCED]

For each robot: how many seeds pass every judged scenario, each scenario's pass count, and the
min / mean / max of its main figures, beside the reference's figures (seeds 0-199, its robot).
The output is the table in docs/validation.md.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from physics_core.config import default_config
from physics_core.models.robot import RobotModel
from physics_core.simulation.validator import REFERENCE_FIGURES, PhysicsValidator


def square(half_x: float, half_y: float) -> tuple[tuple[float, float], ...]:
    return ((half_x, half_y), (half_x, -half_y), (-half_x, half_y), (-half_x, -half_y))


def robots() -> dict[str, tuple[RobotModel, tuple, float]]:
    example = default_config()
    return {
        "guide example (54.4 kg, 0.74 m, mu 0.9)": (
            example.robot_model(), example.drivetrain.module_positions_m, example.robot.release_delay_s),
        "reference validator (55 kg, 0.70 m, mu 1.0)": (
            RobotModel(55.0, 0.7, 0.7, 0.0508, 0.22, 1.0), square(0.35, 0.35), 0.12),
        "light (32 kg, 0.60 m, mu 1.1)": (
            RobotModel(32.0, 0.6, 0.6, 0.0508, 0.16, 1.1), square(0.30, 0.30), 0.12),
        "tall (62 kg, 0.70 m, CoM 0.55 m, mu 1.0)": (
            RobotModel(62.0, 0.7, 0.7, 0.0508, 0.55, 1.0), square(0.35, 0.35), 0.12),
        "long and narrow (50 kg, 0.50 x 0.90 m, mu 1.0)": (
            RobotModel(50.0, 0.5, 0.9, 0.0508, 0.20, 1.0), square(0.45, 0.25), 0.12),
    }


MAIN_METRICS = {
    "Fused velocity beats encoders during slip": "improvement",
    "Differential slip is detected on the right module": "peak slip score",
    "Clean driving reports no slip": "peak slip score",
    "Uniform slip surfaces as disturbance, not module slip": "peak disturbance (m/s^2)",
    "Impacts are reported once, promptly": "detection latency (s)",
    "Confidence falls without vision and recovers with it": "after 5 s blind",
    "Release-state prediction beats aiming from the present": "predicted mean error (m)",
    "A wrong wheel radius shows up as sensor disagreement": "6% error (m/s)",
    "It degrades safely with no accelerometer": "worst speed error (m/s)",
    "A launch from rest raises no false collision": "events in a 2.5 m/s launch",
    "A wall hit keeps the bumper's share of the approach speed": "retained fraction",
    "The robot clock going back mid-run is survived": "worst velocity error (m/s)",
}
#: The velocity-controlled scenario is named after the profile ("ADVANCED on velocity-controlled
#: wheels"), so it is matched by this suffix rather than by its full name.
VELOCITY_CONTROLLED_SUFFIX = " on velocity-controlled wheels"


def main_metric(name: str) -> str | None:
    """The figure summarised for scenario ``name``, whatever profile the name carries."""
    if name.endswith(VELOCITY_CONTROLLED_SUFFIX):
        return "improvement"
    return MAIN_METRICS.get(name)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--profile", default="BALANCED")
    parser.add_argument("--reference-robot-only", action="store_true",
                        help="only scenario 1 and the hard-launch guard on the reference's robot (quick, for 200 seeds)")
    args = parser.parse_args()
    if args.reference_robot_only:
        robot, modules, delay = robots()["reference validator (55 kg, 0.70 m, mu 1.0)"]
        improvements, launches = [], 0
        for seed in range(args.seeds):
            validator = PhysicsValidator(robot, modules, seed=seed, release_delay_s=delay, profile=args.profile)
            improvements.append(validator.fused_velocity_beats_encoders().metrics["improvement"])
            launches += validator.hard_launch_is_not_a_collision().passed
        print(f"reference robot, seeds 0-{args.seeds - 1}: fused-velocity improvement "
              f"{min(improvements):.4f} / {statistics.fmean(improvements):.4f} / {max(improvements):.4f} "
              f"(reference 0.4106 / 0.4578 / 0.5166); hard launch guard passes on {launches}/{args.seeds}")
        return
    for label, (robot, modules, delay) in robots().items():
        started = time.perf_counter()
        all_pass = 0
        passes: dict[str, int] = {}
        figures: dict[str, list[float]] = {}
        failures: dict[str, list[int]] = {}
        informational: set[str] = set()
        for seed in range(args.seeds):
            report = PhysicsValidator(robot, modules, seed=seed, release_delay_s=delay, profile=args.profile).run_all()
            all_pass += report.all_passed
            for r in report.results:
                passes[r.name] = passes.get(r.name, 0) + r.passed
                if r.informational:
                    informational.add(r.name)
                if not r.passed and not r.informational:
                    failures.setdefault(r.name, []).append(seed)
                key = main_metric(r.name)
                if key in r.metrics and math.isfinite(r.metrics[key]):
                    figures.setdefault(r.name, []).append(r.metrics[key])
        elapsed = time.perf_counter() - started
        print(f"\n## {label}: {all_pass}/{args.seeds} seeds pass every judged scenario ({elapsed:.1f} s)")
        for name, count in passes.items():
            values = figures.get(name, [])
            spread = ""
            if values:
                spread = (f"{main_metric(name)} {min(values):.4f} / {statistics.fmean(values):.4f} / "
                          f"{max(values):.4f}")
            failed = failures.get(name)
            note = f"; fails on seeds {failed[:8]}{'...' if len(failed) > 8 else ''}" if failed else ""
            kind = " (informational: over the 30% bar)" if name in informational else ""
            print(f"- {name}: {count}/{args.seeds} pass{kind}; {spread}{note}")
            if name in REFERENCE_FIGURES:
                print(f"    reference: {REFERENCE_FIGURES[name]}")


if __name__ == "__main__":
    main()
