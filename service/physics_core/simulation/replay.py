"""PhysicsReplay: run recorded samples through a fresh core, to ask what a change would have done.

Replay is exact: the core takes every measurement as an argument and reads no clock, so the same
frames in the same order give the same numbers, bit for bit. A factory builds a fresh core for
each run (two runs never share state) and an optional transform rewrites each frame first, which
is how ``--without accelerometer`` asks what a sensor was worth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Iterable, Mapping, Sequence

from physics_core.core.health import merge_degraded
from physics_core.core.numerics import java_format
from physics_core.core.telemetry import TelemetryValue
from physics_core.frame_step import FrameStep
from physics_core.gc_pause import without_gc_passes
from physics_core.core.types import (
    PhysicalRobotState,
    PhysicsAnalysis,
    PhysicsSample,
    PoseObservation,
)

__all__ = ["PhysicsReplay", "ReplayFrame", "ReplayResult", "WITHOUT_INPUTS", "without"]


@dataclass(frozen=True, slots=True)
class ReplayFrame:
    """One robot loop to replay: the sample, the observations that arrived with it, and the
    latest values of the other inputs (power, extension topics) keyed as the assembler keys them."""

    sample: PhysicsSample
    observations: tuple[Any, ...] = ()
    inputs: Mapping[str, Any] = field(default_factory=dict)


def _strip(sample: PhysicsSample, **changes: Any) -> PhysicsSample:
    fields = {
        "timestamp_s": sample.timestamp_s,
        "pose": sample.pose,
        "robot_speeds": sample.robot_speeds,
        "module_states": sample.module_states,
        "robot_acceleration_mps2": sample.robot_acceleration_mps2,
        "yaw_rate_rad_per_s": sample.yaw_rate_rad_per_s,
    }
    fields.update(changes)
    return PhysicsSample(**fields)


#: ``--without`` names -> the transform that removes that sensor from every frame.
WITHOUT_INPUTS: dict[str, Callable[[ReplayFrame], ReplayFrame]] = {
    "accelerometer": lambda f: ReplayFrame(
        _strip(f.sample, robot_acceleration_mps2=None), f.observations, f.inputs
    ),
    "module-states": lambda f: ReplayFrame(_strip(f.sample, module_states=None), f.observations, f.inputs),
    "yaw-rate": lambda f: ReplayFrame(_strip(f.sample, yaw_rate_rad_per_s=None), f.observations, f.inputs),
    "vision": lambda f: ReplayFrame(
        f.sample, tuple(o for o in f.observations if not isinstance(o, PoseObservation)), f.inputs
    ),
}


def without(*names: str) -> Callable[[ReplayFrame], ReplayFrame]:
    """One transform removing every named input (``accelerometer``, ``module-states``, ...)."""
    unknown = [n for n in names if n not in WITHOUT_INPUTS]
    if unknown:
        raise ValueError(
            f"without: unknown input {unknown[0]!r}; expected one of {', '.join(WITHOUT_INPUTS)}"
        )
    transforms = [WITHOUT_INPUTS[n] for n in names]

    def apply(frame: ReplayFrame) -> ReplayFrame:
        for transform in transforms:
            frame = transform(frame)
        return frame

    return apply


@dataclass(frozen=True)
class ReplayResult:
    """Everything one run produced, frame by frame, and the summary figures over it."""

    states: tuple[PhysicalRobotState, ...]
    analyses: tuple[PhysicsAnalysis, ...]
    collisions: int
    #: the core's telemetry of every frame (empty unless the run asked for it)
    telemetry: tuple[tuple[TelemetryValue, ...], ...] = ()
    #: the health line and degraded inputs after the last frame: the core's, with the extensions'
    #: merged in as the daemon merges them
    health_status: str = ""
    degraded_inputs: tuple[str, ...] = ()

    @property
    def sample_count(self) -> int:
        return len(self.states)

    def peak_slip_factor(self) -> float:
        """The highest per-module peak slip score over the run."""
        return max((a.peak_slip for a in self.analyses), default=0.0)

    def mean_confidence(self) -> float:
        if not self.states:
            return 0.0
        return math.fsum(s.quality.confidence for s in self.states) / len(self.states)

    def minimum_confidence(self) -> float:
        return min((s.quality.confidence for s in self.states), default=0.0)

    def peak_traction_usage(self) -> float:
        return max((a.traction_usage for a in self.analyses), default=0.0)

    def peak_speed_mps(self) -> float:
        return max((s.speed_mps for s in self.states), default=0.0)

    def final_state(self) -> PhysicalRobotState | None:
        return self.states[-1] if self.states else None

    def describe(self) -> str:
        return (
            f"{self.sample_count} samples: peak slip {java_format(self.peak_slip_factor(), 2)}, "
            f"{self.collisions} collision(s), confidence mean {java_format(self.mean_confidence(), 2)} / "
            f"min {java_format(self.minimum_confidence(), 2)}, "
            f"peak traction {java_format(self.peak_traction_usage(), 2)}"
        )

    def compare_to(self, other: ReplayResult) -> str:
        return (
            f"peak slip {java_format(self.peak_slip_factor(), 2)} vs {java_format(other.peak_slip_factor(), 2)}; "
            f"{self.collisions} vs {other.collisions} collision(s); "
            f"mean confidence {java_format(self.mean_confidence(), 2)} vs {java_format(other.mean_confidence(), 2)}"
        )


class PhysicsReplay:
    """An immutable list of frames to run through cores; see the module docstring."""

    def __init__(self, frames: Iterable[ReplayFrame | Any]) -> None:
        converted = []
        for frame in frames:
            if isinstance(frame, PhysicsSample):
                converted.append(ReplayFrame(frame))
            elif isinstance(frame, ReplayFrame):
                converted.append(frame)
            else:  # an assembler frame: anything with .sample, .observations and .inputs
                converted.append(ReplayFrame(frame.sample, tuple(frame.observations), dict(getattr(frame, "inputs", {}))))
        if not converted:
            raise ValueError("PhysicsReplay: there is nothing to replay (no samples)")
        self.frames: tuple[ReplayFrame, ...] = tuple(converted)

    @classmethod
    def of(cls, samples: Sequence[PhysicsSample]) -> PhysicsReplay:
        if samples is None:
            raise ValueError("PhysicsReplay.of: samples are required, got None")
        return cls(samples)

    @property
    def sample_count(self) -> int:
        return len(self.frames)

    def duration_s(self) -> float:
        return self.frames[-1].sample.timestamp_s - self.frames[0].sample.timestamp_s

    def run(
        self,
        factory: Callable[[], Any],
        transform: Callable[[ReplayFrame], ReplayFrame] | None = None,
        *,
        keep_telemetry: bool = False,
        extensions: Sequence[Any] = (),
        flight_time_s: float | None = None,
        progress: Callable[[int, int], None] | None = None,
    ) -> ReplayResult:
        """Run every frame through ``factory()``'s fresh core, in the daemon's order (see ``_run``),
        with the cycle collector paused (``without_gc_passes``)."""
        with without_gc_passes():
            return self._run(factory, transform, keep_telemetry=keep_telemetry, extensions=extensions,
                             flight_time_s=flight_time_s, progress=progress)

    def _run(
        self,
        factory: Callable[[], Any],
        transform: Callable[[ReplayFrame], ReplayFrame] | None,
        *,
        keep_telemetry: bool,
        extensions: Sequence[Any],
        flight_time_s: float | None,
        progress: Callable[[int, int], None] | None,
    ) -> ReplayResult:
        """Run every frame through ``factory()``'s fresh core, in the daemon's order.

        Each frame goes through ``FrameStep``, the daemon's own step; with ``keep_telemetry`` its
        telemetry is kept, exactly as the daemon publishes it. ``extensions`` must be fresh for
        this run, as the core is.
        """
        core = factory()
        states: list[PhysicalRobotState] = []
        analyses: list[PhysicsAnalysis] = []
        telemetry: list[tuple[TelemetryValue, ...]] = []
        collisions = 0
        last_collision_s = -math.inf
        total = len(self.frames)
        every = max(1, total // 200)
        step = FrameStep(core, extensions, flight_time_s=flight_time_s, publish=keep_telemetry)
        extension_degraded: tuple = ()
        for index, frame in enumerate(self.frames):
            if transform is not None:
                frame = transform(frame)
            result = step.run(frame.sample, frame.observations, frame.inputs)
            analysis = result.analysis
            states.append(result.state)
            analyses.append(analysis)
            event = analysis.last_collision
            if event is not None and event.timestamp_s > last_collision_s:
                last_collision_s = event.timestamp_s
                collisions += 1
            if keep_telemetry:
                telemetry.append(tuple(result.telemetry))
            extension_degraded = result.extension_degraded
            if progress is not None and index % every == 0:
                progress(index, total)
        if progress is not None:
            progress(total, total)
        last_t = self.frames[-1].sample.timestamp_s
        health = core.health(last_t)
        merged = merge_degraded(health.degraded, extension_degraded)
        if merged != health.degraded:
            health = replace(health, degraded=merged)
        return ReplayResult(
            tuple(states),
            tuple(analyses),
            collisions,
            tuple(telemetry),
            health.describe(),
            tuple(health.degraded_inputs),
        )
