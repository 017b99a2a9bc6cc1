"""The seam between the daemon's loop and the features that ride on it.

A frame extension (the mass tree, the identifiers, the constraints, the capability answer) names
the extra input topics it reads and, once per frame, turns those values plus the core's state into
telemetry. It never touches NetworkTables or a clock, so a replay can run it exactly as the daemon
did.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Mapping, Protocol, Sequence

from physics_core.core.health import DegradedInput
from physics_core.core.telemetry import TelemetryValue
from physics_core.core.types import PhysicalRobotState, PhysicsAnalysis, PhysicsSample

if TYPE_CHECKING:
    from physics_core.config import PhysicsConfig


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


# --- the parts a config asks for ------------------------------------------------------------------


def asks_for_mass_tree(config: PhysicsConfig) -> bool:
    """A config asks for the mass tree with any ``[[mechanism]]`` table."""
    return bool(config.mechanisms)


def asks_for_battery_identification(config: PhysicsConfig) -> bool:
    """The battery identifier runs when it is on (the default) and both battery topics are set."""
    return bool(
        config.power.identify_battery
        and config.input_topic("battery_voltage") is not None
        and config.input_topic("total_current") is not None
    )


def asks_for_identification(config: PhysicsConfig) -> bool:
    """A config asks for identification with an ``[[identifier]]`` table or the battery identifier."""
    return bool(config.identifiers) or asks_for_battery_identification(config)


def asks_for_planning(config: PhysicsConfig) -> bool:
    """A config asks for planning unless both ``[constraints]`` and ``[capability]`` are off."""
    return config.constraints.enabled or config.capability.enabled


@dataclass(frozen=True, slots=True)
class Part:
    """A feature a config may ask for: its name in logs and health, the module holding its
    extension factory, and the rule that says whether a config asks for it (decided without
    importing the module, so a module that cannot load is still known to be wanted)."""

    name: str
    module: str
    asked_for: Callable[[PhysicsConfig], bool]
    #: what in the config asks for it, for the error line
    because: str


#: The parts the daemon, replay and check-config load, in the order they run each frame.
PARTS: tuple[Part, ...] = (
    Part("mass tree", "physics_core.models.mass_extension", asks_for_mass_tree, "[[mechanism]] tables"),
    Part("identification", "physics_core.identification.extension", asks_for_identification,
         "[[identifier]] tables or the battery topics"),
    Part("planning", "physics_core.planning.extension", asks_for_planning,
         "[constraints] or [capability] enabled (the default)"),
)


@dataclass(frozen=True, slots=True)
class UnavailablePart:
    """A part the config asks for whose module cannot load: why, and what fixes it."""

    part: Part
    reason: str
    #: the short form health shows, e.g. "libgomp.so.1 missing"
    short_reason: str
    fix: str

    @property
    def degraded(self) -> DegradedInput:
        """The part as health names it: ``Health/DegradedInputs`` shows
        "mass tree (not loaded: libgomp.so.1 missing)", the log the whole reason and the fix."""
        return DegradedInput(self.part.name, f"not loaded: {self.short_reason}", f"{self.reason}; fix: {self.fix}")
