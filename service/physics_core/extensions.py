"""The seam between the daemon's loop and the features that ride on it.

A frame extension (the mass tree, the identifiers, the constraints, the capability answer) names
the extra input topics it reads and, once per frame, turns those values plus the core's state into
telemetry. It never touches NetworkTables or a clock, so a replay can run it exactly as the daemon
did.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Protocol, Sequence

from physics_core.core.telemetry import TelemetryValue
from physics_core.core.types import PhysicalRobotState, PhysicsAnalysis, PhysicsSample


@dataclass(frozen=True, slots=True)
class InputTopic:
    """An extra input an extension needs: a key for its own use, the topic and the NT type."""

    key: str
    topic: str
    nt_type: str  # "double", "double[]", "string", ...


@dataclass(frozen=True, slots=True)
class FrameContext:
    """Everything an extension may read for one frame; ``inputs`` holds the latest good values
    (``None`` for an input that has not arrived) keyed by ``InputTopic.key``."""

    sample: PhysicsSample
    state: PhysicalRobotState
    analysis: PhysicsAnalysis
    inputs: Mapping[str, Any]
    core: Any  # the PhysicsCore, for drivetrain_model() and the like


class FrameExtension(Protocol):
    """A feature on the per-frame loop: ``input_topics()`` once at start-up, ``step()`` each frame
    after ``core.update``.

    Two optional methods, called only when an extension defines them (look them up with
    ``getattr``):

    - ``prepare(core, inputs)``: called each frame BEFORE ``core.update`` with the latest extension
      inputs (the same mapping ``FrameContext.inputs`` carries), so an extension can set live
      parameters on the core first (the mass tree sets ``core.set_tipping_limit_mps2``).
    - ``degraded_inputs() -> tuple[DegradedInput, ...]``: the extension's inputs that are
      configured but absent or unusable (``DegradedInput("Elevator position", "invalid", why)``).
    """

    name: str

    def input_topics(self) -> Sequence[InputTopic]: ...

    def step(self, frame: FrameContext) -> Sequence[TelemetryValue]: ...
