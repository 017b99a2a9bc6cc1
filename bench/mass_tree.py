"""Microseconds per loop to move a three-link mass tree and compute the ZMP and wheel loads.

The loop body is what the daemon does each frame: new positions from three suppliers, one
``update()`` (Pinocchio centre of mass, which places every joint), then the zero-moment point, tip
margin and the four wheel loads at the frame's acceleration. Run: ``python bench/mass_tree.py``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from physics_core.models.mass_tree import ArticulatedRobotModel, MechanismModel
from physics_core.models.robot import RobotModel
from physics_core.models.stability import StabilityModel

TARGET_MEDIAN_US = 40.0


def build() -> tuple[ArticulatedRobotModel, StabilityModel, list[float]]:
    live = [0.0, 0.0, 0.0]  # elevator m, arm rad, wrist rad
    chassis = RobotModel(48.0, 0.74, 0.74, com_height_m=0.18)
    links = [
        MechanismModel.linear("Elevator", 8.0, lambda: live[0], mount_m=(0.05, 0.0, 0.15)),
        MechanismModel.rotational(
            "Arm", 4.0, lambda: live[1], about=(0.0, -1.0, 0.0), child_of="Elevator",
            mount_m=(0.0, 0.0, 0.08), com_m=(0.35, 0.0, 0.0),
        ),
        MechanismModel.rotational(
            "Wrist", 1.5, lambda: live[2], about=(0.0, -1.0, 0.0), child_of="Arm",
            mount_m=(0.6, 0.0, 0.0), com_m=(0.1, 0.0, 0.0),
        ),
    ]
    tree = ArticulatedRobotModel(chassis, links)
    return tree, StabilityModel(tree), live


def run(loops: int) -> list[float]:
    tree, stability, live = build()
    samples_us: list[float] = []
    clock = time.perf_counter_ns
    for i in range(loops):
        phase = i * 0.01
        accel = (3.0 * math.sin(phase), 1.5 * math.cos(phase))
        height, arm, wrist = 0.6 + 0.5 * math.sin(phase), 0.8 * math.sin(0.7 * phase), 0.3 * math.cos(phase)
        start = clock()
        live[0], live[1], live[2] = height, arm, wrist
        tree.update()
        stability.zero_moment_point(accel)
        stability.tip_margin_m(accel)
        stability.wheel_loads_n(accel)
        samples_us.append((clock() - start) / 1000.0)
    return samples_us


def run_extension_step(loops: int) -> list[float]:
    """The whole daemon-side step for comparison: the same tree through MassTreeExtension,
    including the three link field poses it publishes."""
    from physics_core.config import parse_config
    from physics_core.core.types import (
        NOMINAL_ANALYSIS, UNKNOWN_QUALITY, ChassisSpeeds, PhysicalRobotState, PhysicsSample, Pose2, Vector2,
    )
    from physics_core.extensions import FrameContext
    from physics_core.models.mass_extension import MassTreeExtension

    doc = {
        "robot": {"mass_kg": 61.5, "footprint_m": [0.74, 0.74], "com_height_m": 0.18},
        "mechanism": [
            {"name": "Elevator", "kind": "linear", "mass_kg": 8.0, "mount_m": [0.05, 0.0, 0.15]},
            {"name": "Arm", "kind": "rotational", "mass_kg": 4.0, "parent": "Elevator",
             "axis": [0.0, -1.0, 0.0], "mount_m": [0.0, 0.0, 0.08], "com_m": [0.35, 0.0, 0.0]},
            {"name": "Wrist", "kind": "rotational", "mass_kg": 1.5, "parent": "Arm",
             "axis": [0.0, -1.0, 0.0], "mount_m": [0.6, 0.0, 0.0], "com_m": [0.1, 0.0, 0.0]},
        ],
    }
    ext = MassTreeExtension(parse_config(doc, "bench"))
    speeds = ChassisSpeeds(0.0, 0.0, 0.0)
    samples_us: list[float] = []
    clock = time.perf_counter_ns
    for i in range(loops):
        phase = i * 0.01
        pose = Pose2(3.0 + phase, 2.0, 0.5 * phase)
        state = PhysicalRobotState(
            phase, pose, speeds, Vector2(3.0 * math.sin(phase), 1.0), 0.0, UNKNOWN_QUALITY
        )
        inputs = {
            "Elevator position": 0.6 + 0.5 * math.sin(phase),
            "Arm position": 45.0 * math.sin(0.7 * phase),
            "Wrist position": 20.0 * math.cos(phase),
        }
        frame = FrameContext(PhysicsSample(phase, pose, speeds), state, NOMINAL_ANALYSIS, inputs, None)
        start = clock()
        ext.step(frame)
        samples_us.append((clock() - start) / 1000.0)
    return samples_us


def summary(samples: list[float]) -> tuple[float, float]:
    ordered = sorted(samples)
    return statistics.median(ordered), ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=20000)
    args = parser.parse_args()
    run(1000)  # warm up
    median, p99 = summary(run(args.loops))
    print(f"mass tree (3 links) + ZMP + wheel loads, {args.loops} loops")
    print(f"  median {median:.1f} us, p99 {p99:.1f} us, target median <= {TARGET_MEDIAN_US:.0f} us")
    print(f"  {'meets' if median <= TARGET_MEDIAN_US else 'MISSES'} the target")
    median, p99 = summary(run_extension_step(args.loops))
    print("whole MassTreeExtension.step (also tip margin and 3 link field poses), for reference")
    print(f"  median {median:.1f} us, p99 {p99:.1f} us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
