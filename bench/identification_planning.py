"""Per-frame cost of the identification and planning extensions, and the offline identify fit.

Prints microseconds of thread CPU per call (median and 99th percentile) for: one
RecursiveLeastSquares add (3 parameters), the identification extension's step with two identifiers and the battery, the
planning extension's step with a capability request (constraints + one drive evaluation), and the
whole offline fit of the real team 581 SysId recording. Figures only; no pass/fail.
Run: ``python bench/identification_planning.py``.

``--demo`` instead prints what the daemon's default extensions cost per frame on the demo config
(mass tree, identification with the battery, planning constraints) against the simulated demo
robot (the inputs ``bench/nt_latency.py``'s robot publishes): each extension's ``prepare`` plus
``step`` plus ``degraded_inputs`` (median wall time), and all of them in thread CPU (the same
frames with minus without the extensions), the best of ``--rounds`` rounds. Publishing the values
is not counted (that is the NT adapter's cost).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

from physics_core.config import parse_config
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, PhysicsSample, Pose2, Vector2
from physics_core.extensions import FrameContext
from physics_core.identification.extension import IdentificationExtension
from physics_core.identification.rls import RecursiveLeastSquares
from physics_core.planning.extension import CAPABILITY_REQUEST_KEY, PlanningExtension

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from shared_data import TEAM581_SYSID  # noqa: E402

REAL_SYSID = TEAM581_SYSID


def _summary(name: str, samples_us: list[float]) -> None:
    ordered = sorted(samples_us)
    p99 = ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))]
    print(f"{name:<46} median {statistics.median(ordered):8.1f} us   p99 {p99:8.1f} us   ({len(ordered)} calls)")


def bench_rls(loops: int) -> None:
    rls = RecursiveLeastSquares(3, 1.0, 1000.0, 0.01)
    times = []
    for i in range(loops):
        x = (math.sin(0.37 * i), math.cos(0.21 * i), 1.0)
        start = time.thread_time_ns()
        rls.add(x, 2.0 * x[0] - x[1] + 0.5)
        times.append((time.thread_time_ns() - start) / 1000.0)
    _summary("RecursiveLeastSquares.add (n=3)", times)


def _frames(extension, config, inputs_for, loops: int, name: str) -> None:
    core = PhysicsCore(config.robot_model())
    times = []
    for i in range(loops):
        t = 1.0 + 0.02 * i
        sample = PhysicsSample(t, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(1.0, 0.0, 0.0), None, Vector2(0.5, 0.0), 0.0)
        state = core.update(sample)
        frame = FrameContext(sample, state, core.analyze(), inputs_for(i), core)
        start = time.thread_time_ns()
        extension.step(frame)
        times.append((time.thread_time_ns() - start) / 1000.0)
    _summary(name, times)


def bench_extensions(loops: int) -> None:
    config = parse_config(
        {
            "robot": {"mass_kg": 55.0},
            "identifier": [{"name": "Flywheel"}, {"name": "Elevator", "kind": "elevator"}],
            "mechanism": [{"name": "Elevator", "kind": "linear", "mass_kg": 8.0, "mount_m": [0.0, 0.0, 0.15]}],
        },
        "bench.toml",
    )

    def inputs(i: int) -> dict:
        return {
            "Flywheel voltage": 6.0 * math.sin(0.05 * i), "Flywheel velocity": 5.0 * math.sin(0.05 * i - 0.2),
            "Elevator voltage": 3.0 * math.sin(0.03 * i), "Elevator velocity": 0.8 * math.sin(0.03 * i - 0.1),
            "Elevator position": 0.6 + 0.5 * math.sin(0.03 * i),
            "battery_voltage": 12.3 - 0.02 * (40 + 30 * math.sin(0.1 * i)), "total_current": 40 + 30 * math.sin(0.1 * i),
            CAPABILITY_REQUEST_KEY: (3.0, 1.0, 0.0, 0.8, 40.0),
        }

    _frames(IdentificationExtension.from_config(config), config, inputs, loops, "identification step (2 identifiers + battery)")
    _frames(PlanningExtension(config), config, inputs, loops, "planning step (constraints + capability)")


def bench_offline() -> None:
    from physics_core.adapters.recordings.mechanism_log import load_mechanism_recordings
    from physics_core.identification.offline import fit_drivetrain

    if not REAL_SYSID.exists():
        print("offline identify: the real SysId recording is not here; skipped")
        return
    start = time.perf_counter()
    sides = load_mechanism_recordings(REAL_SYSID)
    loaded = time.perf_counter()
    fit = fit_drivetrain(sides)
    done = time.perf_counter()
    print(
        f"{'offline identify, team 581 drivetrain':<46} load {1000 * (loaded - start):6.0f} ms   "
        f"fit {1000 * (done - loaded):6.0f} ms   ({fit.sample_count} rows, kV {fit.gains['kV']:.4f} V/(rad/s))"
    )


def _demo_frames(loops: int, with_extensions: bool, gap_s: float = 0.0) -> tuple[dict[str, list[int]], int]:
    """``loops`` demo frames through the core and (``with_extensions``) the default extensions:
    each extension's wall time per frame (perf_counter, ns) and the whole loop's thread CPU (ns).
    ``gap_s`` sleeps between frames, as the daemon does between loops: the caches go cold."""
    from physics_core.tools.wiring import build_extensions
    from physics_core.tools.demo import demo_config
    from physics_core.tools.sim_robot_publisher import DemoScenario, battery_model

    config = demo_config()
    extensions = build_extensions(config) if with_extensions else []
    core = PhysicsCore(config.robot_model())
    scenario = DemoScenario(config, repeat=True)
    linear = {m.name for m in config.mechanisms if m.kind == "linear"}
    clock = time.perf_counter_ns
    spent_ns: dict[str, list[int]] = {e.name: [] for e in extensions}
    cpu_start_ns = time.thread_time_ns()
    for _ in range(loops):
        if gap_s > 0.0:
            time.sleep(gap_s)
        step = scenario.step()
        volts, amps = battery_model(step.sample)
        wave = math.sin(0.8 * step.timestamp_s)  # what RobotPublisher.publish_mechanisms sends
        inputs = {"battery_voltage": volts, "total_current": amps}
        for mech in config.mechanisms:
            inputs[f"{mech.name} position"] = 0.4 + 0.3 * wave if mech.name in linear else 45.0 * wave
        prepared = {}
        for extension in extensions:
            prepare = getattr(extension, "prepare", None)
            start = clock()
            if prepare is not None:
                prepare(core, inputs)
            prepared[extension.name] = clock() - start
        state = core.update(step.sample)
        frame = FrameContext(step.sample, state, core.analyze(), inputs, core)
        for extension in extensions:
            degraded = getattr(extension, "degraded_inputs", None)
            start = clock()
            extension.step(frame)
            if degraded is not None:
                degraded()
            spent_ns[extension.name].append(prepared[extension.name] + clock() - start)
    return spent_ns, time.thread_time_ns() - cpu_start_ns


def bench_demo(loops: int, rounds: int, gap_ms: float) -> None:
    """The default extensions' cost per frame on the demo config, the best of ``rounds``.

    Per extension: the median wall time of its prepare + step + degraded_inputs (perf_counter
    reads cost 0.1 us; the thread CPU clock is a 2 us system call here, more than some stages).
    All together: thread CPU per frame of the same frames with the extensions minus without
    them (two thread-clock reads a run), which also counts what they cost the core's caches.
    With ``gap_ms`` (the daemon's loops are 20 ms apart, other processes run in between) every
    frame starts with cold caches, and costs several times what it does back to back."""
    best: dict[str, float] = {}
    cpu_us: list[float] = []
    for _ in range(rounds):
        spent_ns, with_ns = _demo_frames(loops, True, gap_ms / 1000.0)
        _, without_ns = _demo_frames(loops, False, gap_ms / 1000.0)
        cpu_us.append((with_ns - without_ns) / loops / 1000.0)
        for name, values in spent_ns.items():
            median_us = statistics.median(values[loops // 10:]) / 1000.0  # the first tenth warms up
            best[name] = min(best.get(name, median_us), median_us)
    gap = f", {gap_ms:g} ms between frames" if gap_ms > 0.0 else ", back to back"
    print(f"demo config, per frame, best of {rounds} rounds of {loops} frames{gap}:")
    for name, median_us in best.items():
        print(f"  {name:<14} median {median_us:6.1f} us (wall)")
    print(f"  {'all together':<14} {sum(best.values()):13.1f} us (sum of the medians); thread CPU with minus "
          f"without the extensions: best {min(cpu_us):.1f} us, median of rounds {statistics.median(cpu_us):.1f} us")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=3000)
    parser.add_argument("--demo", action="store_true", help="only the demo config's per-extension breakdown")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of --demo (the best one is printed)")
    parser.add_argument("--gap-ms", type=float, default=0.0, help="--demo: sleep between frames (cold caches)")
    args = parser.parse_args()
    if args.demo:
        bench_demo(args.loops, args.rounds, args.gap_ms)
        return
    bench_rls(args.loops * 10)
    bench_extensions(args.loops)
    bench_offline()


if __name__ == "__main__":
    main()
