"""Planning on the daemon's loop: the advisory constraints every frame, and capability on request.

**Constraints** (``[constraints] enabled``): ``Constraints/SpeedScale`` (double, 0..1),
``Constraints/AccelCapMpsSq`` (double, m/s^2) and ``Constraints/Explain`` (string) from
``PhysicsConstraints`` over the running core, the live centre of mass (the ``[[mechanism]]``
positions, as the mass tree reads them) and, when the battery voltage and total current are both
configured, a ``PowerPredictor`` over them. Advice only: robot code decides whether to apply it.

**Capability** (``[capability] enabled``): robot code publishes a request to
``<root>/Capability/Request`` as ``double[]`` ``[x_m, y_m, heading_rad, speed_fraction]`` with an
optional fifth element ``expected_amps`` (default 0). The answer is published in the next frame:
``Capability/Feasible`` (boolean), ``Capability/Seconds`` (double, only when a profile exists),
``Capability/Risk`` (string: LOW, MODERATE, HIGH, INFEASIBLE), ``Capability/Describe`` (string, the
``describe()`` text) and ``Capability/Answered`` (double[], the request this answer is for, so
robot code can match them). The target heading is accepted but not evaluated (the profile is a
translation); ``speed_fraction`` in (0, 1] scales ``[capability] max_speed_mps``. A malformed
request is answered ``Feasible = false``, ``Risk = INFEASIBLE`` with the reason in ``Describe``.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

from physics_core.config import PhysicsConfig
from physics_core.core.numerics import java_format
from physics_core.core.telemetry import TelemetryValue
from physics_core.extensions import FrameContext, InputTopic, asks_for_planning
from physics_core.models.mass_extension import input_key, mechanism_links
from physics_core.models.mass_tree import ArticulatedRobotModel, chassis_of
from physics_core.models.stability import StabilityModel
from physics_core.planning.capability import CapabilityEvaluator
from physics_core.planning.constraints import PhysicsConstraints
from physics_core.planning.power import PowerPredictor

__all__ = ["CAPABILITY_REQUEST_KEY", "PlanningExtension", "extensions_from_config"]

#: The request is optional by nature: the assembler never names a key starting with its
#: ``REQUEST_KEY_PREFIX`` ("request:") in Health/DegradedInputs.
CAPABILITY_REQUEST_KEY = "request:capability"


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


class _LiveInputs:
    """The latest power inputs, read by the PowerPredictor's callables (NaN until they arrive)."""

    def __init__(self) -> None:
        self.battery_v = math.nan
        self.total_current_a = math.nan

    def absorb(self, inputs: Mapping[str, Any]) -> None:
        volts = _number(inputs.get("battery_voltage"))
        amps = _number(inputs.get("total_current"))
        self.battery_v = math.nan if volts is None else volts
        self.total_current_a = math.nan if amps is None else amps


class PlanningExtension:
    """A FrameExtension: constraints each frame, capability answers to requests."""

    name = "planning"

    def __init__(self, config: PhysicsConfig) -> None:
        self._config = config
        self._root = config.network.output_root.rstrip("/")
        self._constraints_on = config.constraints.enabled
        self._capability_on = config.capability.enabled
        mechanisms = config.mechanisms
        whole = config.robot_model()
        self._rotational = {m.name for m in mechanisms if m.kind == "rotational"}
        self._positions: dict[str, float] = {m.name: 0.0 for m in mechanisms}
        self._position_keys = tuple((input_key(m.name), m.name, m.position_topic) for m in mechanisms)
        if mechanisms:
            chassis = chassis_of(whole, sum(m.mass_kg for m in mechanisms))
            chassis_com = config.chassis.com_m or (0.0, 0.0, whole.com_height_m)
            self._tree = ArticulatedRobotModel(chassis, mechanism_links(mechanisms, self._positions), chassis_com)
        else:
            self._tree = ArticulatedRobotModel.of_chassis_only(whole)
        self.stability = StabilityModel(self._tree)
        self._live = _LiveInputs()
        has_power = config.input_topic("battery_voltage") is not None and config.input_topic("total_current") is not None
        self.power = (
            PowerPredictor(
                lambda: self._live.total_current_a,
                lambda: self._live.battery_v,
                config.power.internal_resistance_ohm,
                config.power.minimum_voltage_v,
            )
            if has_power
            else None
        )
        self._constraints: PhysicsConstraints | None = None
        self._evaluators: dict[float, CapabilityEvaluator] = {}
        self._drivetrain = None

    @staticmethod
    def from_config(config: PhysicsConfig) -> PlanningExtension | None:
        if not asks_for_planning(config):
            return None
        return PlanningExtension(config)

    def input_topics(self) -> Sequence[InputTopic]:
        topics = [InputTopic(key, topic, "double") for key, _, topic in self._position_keys]
        if self._capability_on:
            topics.append(InputTopic(CAPABILITY_REQUEST_KEY, f"{self._root}/Capability/Request", "double[]"))
        return topics

    def _absorb(self, inputs: Mapping[str, Any]) -> None:
        self._live.absorb(inputs)
        moved = False
        for key, name, _ in self._position_keys:
            value = _number(inputs.get(key))
            if value is None:
                continue
            position = math.radians(value) if name in self._rotational else value
            if position != self._positions[name]:
                self._positions[name] = position
                moved = True
        if moved:
            self._tree.update()

    def step(self, frame: FrameContext) -> Sequence[TelemetryValue]:
        self._absorb(frame.inputs)
        out: list[TelemetryValue] = []
        if self._constraints_on:
            out.extend(self._constraint_values(frame.core))
        if self._capability_on:
            request = frame.inputs.get(CAPABILITY_REQUEST_KEY)
            if request is not None:
                out.extend(self._answer(frame, request))
        return out

    def _constraint_values(self, core: Any) -> list[TelemetryValue]:
        if self._constraints is None:
            c = self._config.constraints
            self._constraints = PhysicsConstraints(
                core,
                self.stability,
                self.power,
                max_speed_mps=c.max_speed_mps,
                usable_fraction=c.usable_fraction,
                minimum_speed_scale=c.minimum_speed_scale,
            )
        scale, cap, sentence = self._constraints.evaluate()
        return [
            TelemetryValue("Constraints/SpeedScale", "double", scale),
            TelemetryValue("Constraints/AccelCapMpsSq", "double", cap, "mps2"),
            TelemetryValue("Constraints/Explain", "string", sentence),
        ]

    def _evaluator(self, core: Any, speed_fraction: float) -> CapabilityEvaluator:
        evaluator = self._evaluators.get(speed_fraction)
        if evaluator is None:
            if len(self._evaluators) > 16:
                self._evaluators.clear()  # robot code sweeping fractions must not grow memory
            c = self._config.capability
            evaluator = CapabilityEvaluator(
                core.drivetrain_model(),
                self.stability,
                self.power,
                max_speed_mps=c.max_speed_mps * speed_fraction,
                usable_traction_fraction=c.usable_traction_fraction,
            )
            self._evaluators[speed_fraction] = evaluator
        return evaluator

    def _answer(self, frame: FrameContext, request: Any) -> list[TelemetryValue]:
        values = tuple(request) if isinstance(request, (tuple, list)) else ()
        problem = None
        if len(values) not in (4, 5) or not all(_number(v) is not None for v in values):
            problem = (
                "expected [x_m, y_m, heading_rad, speed_fraction] (optionally + expected_amps), "
                f"got {len(values)} values"
            )
        else:
            fraction = float(values[3])
            amps = float(values[4]) if len(values) == 5 else 0.0
            if not (0.0 < fraction <= 1.0):
                problem = f"speed_fraction must be in (0, 1], got {java_format(fraction, 3)}"
            elif amps < 0.0:
                problem = f"expected_amps must be >= 0, got {java_format(amps, 1)}"
        answered = TelemetryValue("Capability/Answered", "double[]", tuple(float(v) for v in values) if problem is None else ())
        if problem is not None:
            return [
                TelemetryValue("Capability/Feasible", "boolean", False),
                TelemetryValue("Capability/Risk", "string", "INFEASIBLE"),
                TelemetryValue("Capability/Describe", "string", f"invalid capability request: {problem}"),
                answered,
            ]
        result = self._evaluator(frame.core, fraction).evaluate_drive_to(
            frame.state, (float(values[0]), float(values[1])), amps
        )
        out = [
            TelemetryValue("Capability/Feasible", "boolean", result.feasible),
            TelemetryValue("Capability/Risk", "string", result.risk.value),
            TelemetryValue("Capability/Describe", "string", result.describe()),
            answered,
        ]
        if result.seconds is not None and math.isfinite(result.seconds):
            out.insert(1, TelemetryValue("Capability/Seconds", "double", result.seconds, "s"))
        return out


def extensions_from_config(config: PhysicsConfig) -> list[PlanningExtension]:
    """The daemon's factory: one planning extension unless both constraints and capability are off."""
    extension = PlanningExtension.from_config(config)
    return [extension] if extension is not None else []
