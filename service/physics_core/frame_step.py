"""One robot loop through the core and the frame extensions: the daemon, replay and the demo all
run this, so a replay cannot drift from what the daemon published.

Per frame, in this order: each extension's ``prepare`` (live parameters such as the mass tree's
tipping limit), ``core.update``, the frame's observations, ``core.analyze``; when publishing, the
core's telemetry, each extension's ``step`` and degraded inputs, and the launch values. Nothing
here reads a clock or touches NetworkTables: the caller stamps, merges health and publishes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from physics_core.core.health import DegradedInput
from physics_core.core.telemetry import TelemetryValue, launch_values
from physics_core.core.types import PhysicalRobotState, PhysicsAnalysis, PhysicsSample
from physics_core.extensions import FrameContext

__all__ = ["FrameResult", "FrameStep"]


@dataclass(frozen=True, slots=True)
class FrameResult:
    """What one frame produced: the state, the analysis, the telemetry (empty when the step does
    not publish) and the extensions' degraded inputs."""

    state: PhysicalRobotState
    analysis: PhysicsAnalysis
    telemetry: list[TelemetryValue]
    extension_degraded: tuple[DegradedInput, ...]


class FrameStep:
    """The core and its extensions for one run; ``publish=False`` (a replay that keeps no
    telemetry) skips the telemetry the caller would throw away: the extensions still step (they
    learn from every frame) and name their degraded inputs, but no frame's values are built."""

    def __init__(
        self, core: Any, extensions: Sequence[Any] = (), *, flight_time_s: float | None = None, publish: bool = True
    ) -> None:
        self.core = core
        self.extensions = tuple(extensions)
        self.flight_time_s = flight_time_s
        self.publish = publish
        self._preparers = tuple(e.prepare for e in self.extensions if hasattr(e, "prepare"))
        self._degraded = tuple(e.degraded_inputs for e in self.extensions if hasattr(e, "degraded_inputs"))

    def run(self, sample: PhysicsSample, observations: Sequence[Any], inputs: Mapping[str, Any]) -> FrameResult:
        core = self.core
        for prepare in self._preparers:
            prepare(core, inputs)
        state = core.update(sample)
        for observation in observations:
            core.observe(observation)
        analysis = core.analyze()
        publish = self.publish
        if not (publish or self.extensions):
            return FrameResult(state, analysis, [], ())
        telemetry = core.telemetry() if publish else []
        context = FrameContext(sample, state, analysis, inputs, core)
        for extension in self.extensions:
            values = extension.step(context)
            if publish:
                telemetry.extend(values)
        degraded = tuple(entry for degraded_inputs in self._degraded for entry in degraded_inputs())
        if telemetry and core.state().quality is not None:
            telemetry.extend(launch_values(core.predict_launch_state(), self.flight_time_s))
        return FrameResult(state, analysis, telemetry, degraded)
