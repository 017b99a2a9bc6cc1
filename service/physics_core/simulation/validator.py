"""PhysicsValidator: the guide's nine scenarios, and the guards the reference lacks, against truth.

Every scenario builds its own seeded :class:`SimulatedRobot` (realistic sensors unless stated)
and a fresh :class:`PhysicsCore` for the user's robot, drives a manoeuvre with one sample per step
(step, sample, optional perfect-vision observation, update), and judges the estimate against
what the simulator knows to be true. The nine scenarios keep the reference's names, manoeuvres,
pass criteria, metric keys and detail formats (spec-validation-and-tests.md section 2); the
report prints the reference's figures over seeds 0-199 beside ours.

Beyond the reference: the defect no reference test guards (a hard launch or uniform slip read as a
collision), the launch-from-rest false collision, the wall-rebound exit speed, the robot clock
going back mid-run, and (informational) how the profile fares on velocity-controlled wheels.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

from physics_core.core.numerics import java_format
from physics_core.core.physics_core import PhysicsCore, Profile
from physics_core.core.types import PhysicsSample, Pose2
from physics_core.models.robot import RobotModel
from physics_core.simulation.robot import (
    BUMPER_RESTITUTION,
    DEFAULT_SEED,
    POLYCARBONATE,
    REALISTIC_SENSORS,
    RectangularField,
    SensorModel,
    SimulatedRobot,
    WheelModel,
)

__all__ = ["PhysicsValidator", "ScenarioResult", "ValidationReport", "REFERENCE_FIGURES", "describe_side_by_side"]

#: The loop period the reference hard-codes when turning the release delay into loops.
_REFERENCE_LOOP_S = 0.02

#: What the Java reference reports for each scenario (seed 20260805; ranges over seeds 0-199).
REFERENCE_FIGURES: dict[str, str] = {
    "Fused velocity beats encoders during slip": "48% (seeds 0-199: 41.1-51.7%, mean 45.8%)",
    "Differential slip is detected on the right module": "peak 0.995, module 2 (always module 2)",
    "Clean driving reports no slip": "0 of 200 (peak slip 0.044-0.063)",
    "Uniform slip surfaces as disturbance, not module slip": "9.0 m/s^2, module slip 0.05 (8.46-9.20; 0.035-0.059)",
    "Impacts are reported once, promptly": "one event, 40 ms after impact (every seed)",
    "Confidence falls without vision and recovers with it": "0.97 -> 0.59 -> 0.99 (0.939-0.991, 0.586-0.593, 0.985-0.994)",
    "Release-state prediction beats aiming from the present": "1 cm vs 36 cm, 96% (0.0133-0.0134 vs 0.3553)",
    "A wrong wheel radius shows up as sensor disagreement": "0.002 vs 0.149 m/s (0.0020-0.0023 vs 0.1492-0.1497)",
    "It degrades safely with no accelerometer": "within 0.21 m/s, disturbance 0 (every seed)",
    "Uniform slip is not mistaken for a collision": "not guarded (the raw-residual mutant gives 1 event)",
    "A hard launch from rest is not a collision": "not guarded (the raw-residual mutant gives 1 event)",
    "A launch from rest raises no false collision": "1 false event at 2.5 m/s on 50/50 seeds",
    "A wall hit keeps the bumper's share of the approach speed": "1.453068 m/s off polycarbonate (not tested)",
    "The robot clock going back mid-run is survived": "not handled (stale state after a reboot)",
    "BALANCED on velocity-controlled wheels": "not measured (the reference has one wheel model)",
}

_CAVEAT = (
    "This validates the estimator against a known truth from imperfect sensors, not the model\n"
    "against carpet: run shadow mode on the robot before trusting it."
)


@dataclass(frozen=True)
class ScenarioResult:
    """One scenario: its name, the verdict, the figures behind it and a one-line detail."""

    name: str
    passed: bool
    metrics: dict[str, float]
    detail: str
    informational: bool = False

    def describe(self) -> str:
        tag = "INFO  " if self.informational else ("PASS  " if self.passed else "FAIL  ")
        return f"{tag}{self.name} - {self.detail}"

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "passed": self.passed,
            "informational": self.informational,
            "detail": self.detail,
            "metrics": {k: _json_number(v) for k, v in self.metrics.items()},
            "reference": REFERENCE_FIGURES.get(self.name, ""),
        }


def _json_number(value: float):
    return value if math.isfinite(value) else None


@dataclass(frozen=True)
class ValidationReport:
    """Every scenario's result in run order; informational ones never fail the run."""

    results: tuple[ScenarioResult, ...]
    profile: str
    seed: int
    robot: str = ""

    @property
    def judged(self) -> tuple[ScenarioResult, ...]:
        return tuple(r for r in self.results if not r.informational)

    @property
    def all_passed(self) -> bool:
        return all(r.passed for r in self.judged)

    @property
    def passed_count(self) -> int:
        return sum(1 for r in self.judged if r.passed)

    @property
    def failures(self) -> tuple[ScenarioResult, ...]:
        return tuple(r for r in self.judged if not r.passed)

    def result(self, name: str) -> ScenarioResult:
        for r in self.results:
            if r.name == name:
                return r
        raise KeyError(name)

    def describe(self, with_reference: bool = True) -> str:
        lines = [f"Physics Core simulation validation: {self.passed_count}/{len(self.judged)} passed"]
        for r in self.results:
            lines.append("  " + r.describe())
            for key, value in r.metrics.items():
                lines.append(f"        {key:<32} {java_format(value, 4)}")
            if with_reference and r.name in REFERENCE_FIGURES:
                lines.append(f"        {'reference':<32} {REFERENCE_FIGURES[r.name]}")
        lines.append("")
        lines.append(_CAVEAT)
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {
            "all_passed": self.all_passed,
            "profile": self.profile,
            "seed": self.seed,
            "robot": self.robot,
            "scenarios": [r.to_dict() for r in self.results],
        }

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)


def describe_side_by_side(reports: Sequence[ValidationReport]) -> str:
    """Several profiles' reports of the same run, one column of figures per profile.

    Scenarios are matched by position (the run order is fixed); a scenario whose name carries the
    profile (the velocity-controlled one) is named after the first report's.
    """
    first = reports[0]
    width = 14
    header = " ".join(f"{r.profile:>{width}}" for r in reports)
    lines = [
        "Physics Core simulation validation, side by side: "
        + ", ".join(f"{r.profile} {r.passed_count}/{len(r.judged)} passed" for r in reports),
        f"  {'':<50}{header}",
    ]
    for index, result in enumerate(first.results):
        row = [r.results[index] for r in reports if index < len(r.results)]
        verdicts = " ".join(
            f"{('INFO' if x.informational else ('PASS' if x.passed else 'FAIL')):>{width}}" for x in row
        )
        lines.append(f"  {result.name[:50]:<50}{verdicts}")
        for key in result.metrics:
            values = " ".join(
                f"{java_format(x.metrics[key], 4) if key in x.metrics else '-':>{width}}" for x in row
            )
            lines.append(f"      {key[:46]:<46}{values}")
        if result.name in REFERENCE_FIGURES:
            lines.append(f"      {'reference':<46}{REFERENCE_FIGURES[result.name]}")
    lines.append("")
    lines.append(_CAVEAT)
    return "\n".join(lines)


def _events_counter():
    """Counts collision events once each: a new one has a strictly later timestamp."""
    state = {"last": -math.inf, "count": 0, "first": None}

    def see(core: PhysicsCore) -> None:
        event = core.analyze().last_collision
        if event is not None and event.timestamp_s > state["last"]:
            state["last"] = event.timestamp_s
            state["count"] += 1
            if state["first"] is None:
                state["first"] = event.timestamp_s

    return state, see


class PhysicsValidator:
    """Runs the validation scenarios for one robot model and one core profile.

    ``module_positions_m`` is the kinematics (robot frame, metres, kinematics order).
    """

    def __init__(
        self,
        robot: RobotModel,
        module_positions_m: Sequence[tuple[float, float]],
        *,
        seed: int = DEFAULT_SEED,
        release_delay_s: float = 0.12,
        profile: Profile | str = Profile.BALANCED,
        pose_outlier_gate_m: float = 1.0,
    ) -> None:
        if robot is None:
            raise ValueError("PhysicsValidator.robot: a RobotModel is required, got None")
        self.robot = robot
        self.module_positions_m = tuple((float(x), float(y)) for x, y in module_positions_m)
        if not self.module_positions_m:
            raise ValueError("PhysicsValidator.module_positions_m: at least one module is required")
        if not (release_delay_s >= 0.0) or math.isinf(release_delay_s):
            raise ValueError(f"PhysicsValidator.release_delay_s: must be >= 0 s, got {release_delay_s!r}")
        self.seed = int(seed)
        self.release_delay_s = float(release_delay_s)
        self.profile = Profile.parse(profile)
        self.pose_outlier_gate_m = float(pose_outlier_gate_m)

    @classmethod
    def from_config(cls, config, *, seed: int = DEFAULT_SEED, profile: str | None = None) -> PhysicsValidator:
        return cls(
            config.robot_model(),
            config.drivetrain.module_positions_m,
            seed=seed,
            release_delay_s=config.robot.release_delay_s,
            profile=profile or config.core.profile,
            pose_outlier_gate_m=config.core.pose_outlier_gate_m,
        )

    # --- building blocks ---------------------------------------------------------------------

    def _sim(self, sensors: SensorModel = REALISTIC_SENSORS, **kwargs) -> SimulatedRobot:
        return SimulatedRobot(self.robot, self.module_positions_m, seed=self.seed, sensors=sensors, **kwargs)

    def _core(self) -> PhysicsCore:
        return PhysicsCore(
            self.robot,
            module_positions_m=self.module_positions_m,
            profile=self.profile,
            release_delay_s=self.release_delay_s,
            pose_outlier_gate_m=self.pose_outlier_gate_m,
        )

    @staticmethod
    def _loop(sim: SimulatedRobot, core: PhysicsCore, vision: bool = False,
              transform: Callable[[PhysicsSample], PhysicsSample] | None = None) -> PhysicsSample:
        sim.step()
        sample = sim.sample()
        if transform is not None:
            sample = transform(sample)
        if vision:
            core.observe(sim.vision_pose())
        core.update(sample)
        return sample

    def _settle(self, sim, core, speeds: tuple[float, float, float], loops: int) -> None:
        sim.command(*speeds)
        for _ in range(loops):
            self._loop(sim, core, vision=True)

    def _settle_gently(self, sim, core, speeds: tuple[float, float, float]) -> None:
        for i in range(1, 26):
            sim.command(*(s * i / 25.0 for s in speeds))
            self._loop(sim, core, vision=True)
        self._settle(sim, core, speeds, 30)

    # --- the reference's nine ----------------------------------------------------------------

    def _slip_velocity_errors(self, wheel_model: WheelModel) -> tuple[float, float]:
        sim = self._sim(wheel_model=wheel_model)
        core = self._core()
        self._settle(sim, core, (2.0, 0.0, 0.0), 40)
        sim.set_friction_scale(0.25)
        sim.command(4.5)
        fused_sq = wheel_sq = 0.0
        loops = 30
        for _ in range(loops):
            self._loop(sim, core)
            truth = sim.true_velocity_mps
            v = core.state().field_velocity
            fused_sq += (v.vx_mps - truth.x) ** 2 + (v.vy_mps - truth.y) ** 2
            wheels = sim.wheel_velocity_mps
            wheel_sq += (wheels.x - truth.x) ** 2 + (wheels.y - truth.y) ** 2
        return math.sqrt(fused_sq / loops), math.sqrt(wheel_sq / loops)

    def fused_velocity_beats_encoders(self) -> ScenarioResult:
        fused, wheels = self._slip_velocity_errors(WheelModel.REFERENCE)
        improvement = 0.0 if wheels == 0.0 else 1.0 - fused / wheels
        return ScenarioResult(
            "Fused velocity beats encoders during slip",
            improvement > 0.30,
            {"fused RMS error (m/s)": fused, "encoder-only RMS error (m/s)": wheels, "improvement": improvement},
            f"{java_format(improvement * 100.0, 0)}% less velocity error than the wheels alone",
        )

    def differential_slip_names_the_module(self) -> ScenarioResult:
        sim = self._sim()
        core = self._core()
        self._settle(sim, core, (3.0, 0.0, 0.0), 40)
        sim.set_module_slip_bias(2, 2.0)
        peak, module = 0.0, -1
        for _ in range(15):
            self._loop(sim, core)
            analysis = core.analyze()
            if analysis.peak_slip > peak:
                peak, module = analysis.peak_slip, analysis.worst_module
        passed = peak > 0.5 and module == 2
        detail = "module 2 identified" if passed else f"expected module 2, got {module} at peak {java_format(peak, 3)}"
        return ScenarioResult(
            "Differential slip is detected on the right module",
            passed,
            {"peak slip score": peak, "module named": float(module)},
            detail,
        )

    def clean_driving_reports_no_slip(self) -> ScenarioResult:
        sim = self._sim()
        core = self._core()
        flagged = loops = 0
        peak = 0.0
        for speed in (1.0, 3.0, 4.0, 2.0, 0.5):
            sim.command(speed)
            for _ in range(40):
                self._loop(sim, core)
                analysis = core.analyze()
                loops += 1
                flagged += analysis.is_slipping
                peak = max(peak, analysis.peak_slip)
        rate = flagged / loops
        return ScenarioResult(
            "Clean driving reports no slip",
            rate < 0.01,
            {"peak slip score": peak, "false-positive rate": rate},
            f"{flagged} of {loops} loops flagged",
        )

    def _uniform_slip_run(self):
        sim = self._sim()
        core = self._core()
        self._settle(sim, core, (2.0, 0.0, 0.0), 40)
        events, see = _events_counter()
        see(core)
        before = events["count"]
        sim.set_friction_scale(0.2)
        sim.command(5.0)
        peak_disturbance = peak_slip = 0.0
        for _ in range(25):
            self._loop(sim, core)
            analysis = core.analyze()
            peak_disturbance = max(peak_disturbance, analysis.disturbance_mps2)
            peak_slip = max(peak_slip, analysis.peak_slip)
            see(core)
        return peak_disturbance, peak_slip, events["count"] - before

    def uniform_slip_is_disturbance(self) -> ScenarioResult:
        disturbance, slip, _ = self._uniform_slip_run()
        return ScenarioResult(
            "Uniform slip surfaces as disturbance, not module slip",
            disturbance > 2.0,
            {"peak disturbance (m/s^2)": disturbance, "peak module slip score": slip},
            f"disturbance reached {java_format(disturbance, 1)} m/s^2 while module scoring stayed at "
            f"{java_format(slip, 2)}, as documented",
        )

    def _impact_run(self, gentle: bool) -> tuple[int, float, int]:
        """(events during the hit, latency s, events before the hit)."""
        sim = self._sim()
        core = self._core()
        events, see = _events_counter()
        if gentle:
            for i in range(1, 26):
                sim.command(2.5 * i / 25.0)
                self._loop(sim, core, vision=True)
                see(core)
            loops = 30
        else:
            loops = 55
        sim.command(2.5)
        for _ in range(loops):
            self._loop(sim, core, vision=True)
            see(core)
        before = events["count"]
        events["first"] = None
        impact_started = sim.timestamp_s
        for i in range(40):
            if i < 6:
                sim.apply_push(0.0, -18.0)
            self._loop(sim, core)
            see(core)
        latency = events["first"] - impact_started if events["first"] is not None else math.nan
        return events["count"] - before, latency, before

    def impacts_are_reported_once(self) -> ScenarioResult:
        count, latency, _ = self._impact_run(gentle=True)
        passed = count == 1 and latency < 0.15
        if passed:
            detail = f"one event, {java_format(latency * 1000.0, 0)} ms after impact"
        else:
            detail = f"{count} event(s), latency {java_format(latency, 3)} s"
        return ScenarioResult(
            "Impacts are reported once, promptly",
            passed,
            {"events": float(count), "detection latency (s)": latency},
            detail,
        )

    def confidence_falls_and_recovers(self) -> ScenarioResult:
        sim = self._sim()
        core = self._core()
        sim.command(1.5)
        for _ in range(25):
            self._loop(sim, core, vision=True)
        with_vision = core.state().quality.confidence
        for _ in range(250):
            self._loop(sim, core)
        blind = core.state().quality.confidence
        for _ in range(10):
            sim.step()
            sample = sim.sample()
            sim.apply_perfect_vision_correction()
            core.observe(sim.vision_pose())
            core.update(sample)
        recovered = core.state().quality.confidence
        passed = with_vision > 0.75 and blind < with_vision - 0.2 and recovered > blind + 0.2
        return ScenarioResult(
            "Confidence falls without vision and recovers with it",
            passed,
            {"with vision": with_vision, "after 5 s blind": blind, "recovered": recovered},
            f"{java_format(with_vision, 2)} -> {java_format(blind, 2)} -> {java_format(recovered, 2)}",
        )

    def release_prediction_beats_the_present(self) -> ScenarioResult:
        sim = self._sim()
        core = self._core()
        self._settle(sim, core, (3.5, 0.8, 0.0), 40)
        delay_loops = round(self.release_delay_s / _REFERENCE_LOOP_S)
        predicted_sum = naive_sum = 0.0
        shots = 12
        for k in range(shots):
            sim.command(3.5 - 0.15 * k, 0.8, 0.3)
            self._loop(sim, core)
            predicted = core.predict_launch_state().pose
            naive = core.state().pose
            for _ in range(delay_loops):
                self._loop(sim, core)
            actual = sim.odometry_pose
            predicted_sum += math.hypot(predicted.x_m - actual.x_m, predicted.y_m - actual.y_m)
            naive_sum += math.hypot(naive.x_m - actual.x_m, naive.y_m - actual.y_m)
        predicted_mean = predicted_sum / shots
        naive_mean = naive_sum / shots
        improvement = 0.0 if naive_mean == 0.0 else 1.0 - predicted_mean / naive_mean
        return ScenarioResult(
            "Release-state prediction beats aiming from the present",
            predicted_mean < naive_mean,
            {
                "predicted mean error (m)": predicted_mean,
                "naive mean error (m)": naive_mean,
                "improvement": improvement,
            },
            f"{java_format(predicted_mean * 100.0, 0)} cm vs {java_format(naive_mean * 100.0, 0)} cm of lead "
            f"error ({java_format(improvement * 100.0, 0)}% better)",
        )

    def _radius_bias(self, radius_error: float) -> float:
        sensors = SensorModel(
            wheel_radius_error=radius_error, accelerometer_noise_mps2=0.25, module_speed_noise_mps=0.015
        )
        sim = self._sim(sensors)
        core = self._core()
        total = 0.0
        count = 0
        for speed in (1.0, 3.0, 4.5, 2.0):
            sim.command(speed)
            for _ in range(60):
                self._loop(sim, core)
                residual = core.state().speed_mps - sim.true_speed_mps
                if math.isfinite(residual):
                    total += residual
                    count += 1
        return abs(total / count) if count else math.nan

    def wrong_wheel_radius_shows_up(self) -> ScenarioResult:
        clean = self._radius_bias(1.0)
        miscalibrated = self._radius_bias(1.06)
        return ScenarioResult(
            "A wrong wheel radius shows up as sensor disagreement",
            miscalibrated > 2.0 * clean and miscalibrated > 0.05,
            {"correct radius (m/s)": clean, "6% error (m/s)": miscalibrated},
            f"{java_format(clean, 3)} m/s clean vs {java_format(miscalibrated, 3)} m/s miscalibrated",
        )

    def degrades_without_accelerometer(self) -> ScenarioResult:
        sim = self._sim()
        core = self._core()
        sim.command(3.0)
        worst = 0.0

        def strip(sample: PhysicsSample) -> PhysicsSample:
            return PhysicsSample(
                sample.timestamp_s, sample.pose, sample.robot_speeds, sample.module_states, None,
                sample.yaw_rate_rad_per_s,
            )

        for _ in range(100):
            self._loop(sim, core, transform=strip)
            error = abs(core.state().speed_mps - sim.true_speed_mps)
            worst = error if not (error <= worst) else worst  # NaN counts as the worst
        disturbance = core.analyze().disturbance_mps2
        return ScenarioResult(
            "It degrades safely with no accelerometer",
            worst < 0.5 and disturbance == 0.0,
            {"worst speed error (m/s)": worst, "disturbance reported": disturbance},
            f"estimate stayed within {java_format(worst, 2)} m/s and diagnostics stayed quiet",
        )

    # --- the guards the reference lacks ------------------------------------------------------

    def uniform_slip_is_not_a_collision(self) -> ScenarioResult:
        _, _, events = self._uniform_slip_run()
        return ScenarioResult(
            "Uniform slip is not mistaken for a collision",
            events == 0,
            {"collision events": float(events)},
            f"{events} collision event(s) while every wheel spun on a slick patch",
        )

    def _launch_events(self, speed_mps: float, loops: int = 50) -> int:
        sim = self._sim()
        core = self._core()
        events, see = _events_counter()
        sim.command(speed_mps)
        for _ in range(loops):
            self._loop(sim, core)
            see(core)
        return events["count"]

    def hard_launch_is_not_a_collision(self) -> ScenarioResult:
        events = self._launch_events(6.0)
        return ScenarioResult(
            "A hard launch from rest is not a collision",
            events == 0,
            {"collision events": float(events)},
            f"{events} collision event(s) in a full-traction launch to 6.0 m/s",
        )

    def launch_from_rest_raises_no_false_collision(self) -> ScenarioResult:
        launch_events = self._launch_events(2.5)
        hit_events, latency, before = self._impact_run(gentle=False)
        passed = launch_events == 0 and before == 0 and hit_events == 1 and latency < 0.15
        return ScenarioResult(
            "A launch from rest raises no false collision",
            passed,
            {
                "events in a 2.5 m/s launch": float(launch_events),
                "events before the hit": float(before),
                "events during the hit": float(hit_events),
                "detection latency (s)": latency,
            },
            f"{launch_events + before} false event(s) launching; the hit after a plain launch gave "
            f"{hit_events} event(s), {java_format(latency * 1000.0, 0)} ms after impact",
        )

    def wall_hit_exit_speed(self) -> ScenarioResult:
        field = RectangularField()
        start = Pose2(self.robot.wheelbase_m / 2.0 + 7.5, field.width_m / 2.0, 0.0)
        sim = self._sim(field=field, starting_pose=start)
        core = self._core()
        events, see = _events_counter()
        sim.command(-4.0)
        for _ in range(600):
            self._loop(sim, core)
            see(core)
            if sim.collision_count:
                break
        hit_s = sim.timestamp_s - sim.loop_period_s
        approach, exit_speed = sim.last_impulse_speeds_mps or (math.nan, math.nan)
        ratio = exit_speed / approach if approach > 0.0 else math.nan
        expected = math.sqrt(BUMPER_RESTITUTION * POLYCARBONATE[0])
        before = events["count"]
        events["first"] = None
        sim.stop()
        for _ in range(50):
            self._loop(sim, core)
            see(core)
        count = events["count"] - before
        latency = events["first"] - hit_s if events["first"] is not None else math.nan
        passed = abs(ratio - expected) < 1e-6 and before == 0 and count == 1 and latency < 0.15
        return ScenarioResult(
            "A wall hit keeps the bumper's share of the approach speed",
            passed,
            {
                "approach speed (m/s)": approach,
                "exit speed (m/s)": exit_speed,
                "retained fraction": ratio,
                "expected fraction": expected,
                "collision events": float(count),
                "detection latency (s)": latency,
            },
            f"{java_format(ratio * 100.0, 2)}% of {java_format(approach, 2)} m/s kept "
            f"(expected {java_format(expected * 100.0, 2)}%); {count} event(s), "
            f"{java_format(latency * 1000.0, 0)} ms after the hit",
        )

    def clock_going_back_is_survived(self) -> ScenarioResult:
        sim = self._sim()
        core = self._core()
        self._settle(sim, core, (2.0, 0.0, 0.0), 50)
        reboot_to_s = 0.5
        back_by_s = sim.timestamp_s - reboot_to_s
        sim.set_time(reboot_to_s)
        sim.command(2.5, 0.3, 0.0)
        events, see = _events_counter()
        see(core)
        before = events["count"]
        finite = True
        worst_late = 0.0
        notice_seen = False
        for i in range(100):
            self._loop(sim, core, vision=i % 5 == 0)
            see(core)
            state = core.state()
            values = (
                state.timestamp_s, state.pose.x_m, state.pose.y_m, state.field_velocity.vx_mps,
                state.field_velocity.vy_mps, state.quality.confidence, core.analyze().disturbance_mps2,
            )
            finite = finite and all(math.isfinite(v) for v in values)
            if i < 10:
                notice_seen = notice_seen or bool(core.health(sim.timestamp_s).notice)
            if i >= 50:
                error = math.hypot(state.field_velocity.vx_mps - sim.true_velocity_mps.x,
                                   state.field_velocity.vy_mps - sim.true_velocity_mps.y)
                worst_late = error if not (error <= worst_late) else worst_late
        state_time = core.state().timestamp_s
        follows_clock = abs(state_time - sim.timestamp_s) < 1e-9
        false_events = events["count"] - before
        passed = finite and follows_clock and notice_seen and worst_late < 0.3 and false_events == 0
        return ScenarioResult(
            "The robot clock going back mid-run is survived",
            passed,
            {
                "states finite": float(finite),
                "reset announced": float(notice_seen),
                "estimate on the new clock": float(follows_clock),
                "worst velocity error (m/s)": worst_late,
                "collision events": float(false_events),
            },
            f"clock back {java_format(back_by_s, 1)} s: "
            + ("reset announced, " if notice_seen else "no reset announced, ")
            + f"velocity within {java_format(worst_late, 2)} m/s a second later, {false_events} false event(s)",
        )

    def velocity_controlled_wheels(self) -> ScenarioResult:
        fused, wheels = self._slip_velocity_errors(WheelModel.VELOCITY_CONTROLLED)
        improvement = 0.0 if wheels == 0.0 else 1.0 - fused / wheels
        # ADVANCED exists to handle this case, so it is judged on it (issue 9: at least 50 %).
        judged = self.profile is Profile.ADVANCED
        return ScenarioResult(
            f"{self.profile.value} on velocity-controlled wheels",
            improvement > (0.50 if judged else 0.30),
            {"fused RMS error (m/s)": fused, "encoder-only RMS error (m/s)": wheels, "improvement": improvement},
            f"{java_format(improvement * 100.0, 0)}% less velocity error than the wheels alone "
            + ("(judged for ADVANCED: > 50%" if judged else "(informational")
            + ": scenario 1's slip on wheels that hold their commanded speed)",
            informational=not judged,
        )

    # --- running -----------------------------------------------------------------------------

    REFERENCE_SCENARIOS = (
        "fused_velocity_beats_encoders",
        "differential_slip_names_the_module",
        "clean_driving_reports_no_slip",
        "uniform_slip_is_disturbance",
        "impacts_are_reported_once",
        "confidence_falls_and_recovers",
        "release_prediction_beats_the_present",
        "wrong_wheel_radius_shows_up",
        "degrades_without_accelerometer",
    )
    GUARD_SCENARIOS = (
        "uniform_slip_is_not_a_collision",
        "hard_launch_is_not_a_collision",
        "launch_from_rest_raises_no_false_collision",
        "wall_hit_exit_speed",
        "clock_going_back_is_survived",
        "velocity_controlled_wheels",
    )

    def run_reference(self) -> ValidationReport:
        """The reference's nine scenarios only, in its order."""
        return self._run(self.REFERENCE_SCENARIOS)

    def run_all(self) -> ValidationReport:
        """The nine, then the guards the reference lacks, then the informational scenario."""
        return self._run(self.REFERENCE_SCENARIOS + self.GUARD_SCENARIOS)

    def _run(self, names: Sequence[str]) -> ValidationReport:
        results = tuple(getattr(self, name)() for name in names)
        return ValidationReport(results, self.profile.value, self.seed, self.robot.describe())
