"""The identifiers on the daemon's loop: ``[[identifier]]`` entries fed from their mechanism topics.

Each frame takes the latest voltage and velocity of each configured mechanism (and, for an arm, its
position in degrees, as Catalyst publishes it) and feeds a ``SysIdIdentifier`` (``form = "sysid"``,
the default: WPILib SysId's discrete-time fit over consecutive frames, what ``identify`` runs) or a
``FeedforwardIdentifier`` (``form = "voltage"``, the reference's fit, with the acceleration by a
central difference over the neighbouring frames, so the sample fed is one frame old). A frame whose
values all equal the previous ones is a held value: the voltage form skips it; SysId's form feeds it
for up to ``HELD_VALUE_LIMIT_S`` (0.5 s: a sensor that updates every few frames repeats, and SysId
fits such rows as they are), then takes it for a stopped publisher and breaks the sequence. A gap (a
missing or non-finite value, the clock going back) is never bridged. The battery identifier is fed
from the core's power inputs (``battery_voltage``, ``total_current``) when both are configured and
``[power] identify_battery`` is on. Published under the output root:

``Identify/<Name>/kS``, ``kV``, ``kA`` (double; ``kG`` too for an elevator or arm),
``Identify/<Name>/PinnedDown`` (boolean: the covariance says the fit has converged),
``Identify/<Name>/Describe`` (string), ``Identify/<Name>/Samples`` (int), and for the battery
``Identify/Battery/ResistanceOhms``, ``OpenCircuitVolts``, ``PinnedDown``, ``Describe``,
``Samples``.

Nothing here applies a gain: these are readings for a person to review.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any, Mapping, Sequence

from physics_core.config import IdentifierConfig, PhysicsConfig
from physics_core.core.telemetry import TelemetryValue
from physics_core.extensions import (
    FrameContext,
    InputTopic,
    asks_for_battery_identification,
    asks_for_identification,
)
from physics_core.identification.battery import BatteryResistanceIdentifier
from physics_core.identification.feedforward import FeedforwardIdentifier, GravityType
from physics_core.identification.sysid_online import SysIdIdentifier

__all__ = ["BatteryChannel", "IdentificationExtension", "MechanismChannel", "extensions_from_config"]

#: SysId's form feeds a repeated value (a slow-updating sensor) for at most this long.
HELD_VALUE_LIMIT_S = 0.5

_GRAVITY = {"simple": GravityType.NONE, "elevator": GravityType.ELEVATOR, "arm": GravityType.ARM}


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


class MechanismChannel:
    """One identifier and the frames of history it needs (three for a central difference)."""

    def __init__(self, config: IdentifierConfig) -> None:
        self.config = config
        self.name = config.name
        self.discrete = config.form == "sysid"
        form = SysIdIdentifier if self.discrete else FeedforwardIdentifier
        self.identifier = form(
            config.name,
            _GRAVITY[config.kind],
            velocity_deadband=config.velocity_deadband,
            seed=config.seed,
        )
        self.voltage_key = f"{config.name} voltage"
        self.velocity_key = f"{config.name} velocity"
        self.angle_key = f"{config.name} angle" if config.kind == "arm" else None
        self._history: deque[tuple[float, float, float, float]] = deque(maxlen=3)
        self._changed_t_s = -math.inf  # when the values last changed
        self._prefix = f"Identify/{config.name}/"
        #: this frame's values, rebuilt only after a sample changed the fit (the describe text
        #: formats a dozen numbers): (sample count it was built at, values)
        self._telemetry: tuple[int, list[TelemetryValue]] | None = None

    def input_topics(self) -> list[InputTopic]:
        topics = [
            InputTopic(self.voltage_key, self.config.voltage_topic, "double"),
            InputTopic(self.velocity_key, self.config.velocity_topic, "double"),
        ]
        if self.angle_key is not None:
            topics.append(InputTopic(self.angle_key, self.config.position_topic, "double"))
        return topics

    def feed(self, t_s: float, inputs: Mapping[str, Any]) -> None:
        """One frame at robot time ``t_s``: the latest voltage, velocity (and arm angle, degrees)."""
        volts = _number(inputs.get(self.voltage_key))
        velocity = _number(inputs.get(self.velocity_key))
        angle_rad = 0.0
        if self.angle_key is not None:
            degrees = _number(inputs.get(self.angle_key))
            angle_rad = math.nan if degrees is None else math.radians(degrees)
        if volts is None or velocity is None or math.isnan(angle_rad) or not math.isfinite(t_s):
            self._break()  # a gap: never difference across it
            return
        if self._history and t_s <= self._history[-1][0]:
            self._break()  # the robot clock went back, or a repeated frame
        if self._history and self._history[-1][1:] == (volts, velocity, angle_rad):
            # Exactly the previous values. For the voltage form it is not a new measurement and is
            # not fed (a held mid-spin-up value with zero acceleration would bias the fit). SysId's
            # form fits the rows as the sensor gave them: a motor controller's velocity that
            # updates every few frames repeats, and leaving the repeats out keeps only the pairs
            # whose velocity changed (the shooter's kS came out 0.098 V for 0.50). A value held
            # longer than HELD_VALUE_LIMIT_S is a publisher that stopped: the sequence breaks.
            if not self.discrete or t_s - self._changed_t_s > HELD_VALUE_LIMIT_S:
                if self.discrete:
                    self.identifier.break_sequence()
                return
        else:
            self._changed_t_s = t_s
        self._history.append((t_s, volts, velocity, angle_rad))
        if self.discrete:
            angle = angle_rad if self.angle_key is not None else None
            if self.identifier.add_measurement(t_s, volts, velocity, angle):
                self._telemetry = None
            return
        if len(self._history) < 3:
            return
        (t0, _, v0, _), (_, volts1, v1, angle1), (t2, _, v2, _) = self._history
        acceleration = (v2 - v0) / (t2 - t0)
        self.identifier.add_sample(
            volts1, v1, acceleration, angle1 if self.angle_key is not None else None
        )
        self._telemetry = None

    def _break(self) -> None:
        self._history.clear()
        if self.discrete:
            self.identifier.break_sequence()

    def telemetry(self) -> list[TelemetryValue]:
        """The fit's values; the same as last frame's unless a sample went in since (or the
        identifier was reset from outside, which changes its sample count)."""
        ident = self.identifier
        cached = self._telemetry
        if cached is not None and cached[0] == ident.sample_count:
            return cached[1]
        p = self._prefix
        rec = ident.recommendation()  # once a frame: describe() would build it again
        out = [
            TelemetryValue(p + "kS", "double", ident.kS()),
            TelemetryValue(p + "kV", "double", ident.kV()),
            TelemetryValue(p + "kA", "double", ident.kA()),
        ]
        if ident.gravity is not GravityType.NONE:
            out.append(TelemetryValue(p + "kG", "double", ident.kG()))
        out += [
            TelemetryValue(p + "PinnedDown", "boolean", rec is not None),
            TelemetryValue(p + "Describe", "string", rec.describe() if rec is not None else ident.describe()),
            TelemetryValue(p + "Samples", "int", ident.sample_count),
        ]
        self._telemetry = (ident.sample_count, out)
        return out


class BatteryChannel:
    """The battery identifier, fed from the core's power inputs each frame both are present."""

    prefix = "Identify/Battery/"

    def __init__(self) -> None:
        self.identifier = BatteryResistanceIdentifier()
        self._last: tuple[float, float] | None = None
        self._telemetry: tuple[int, list[TelemetryValue]] | None = None

    def feed(self, inputs: Mapping[str, Any]) -> None:
        """The latest bus voltage and total current; an exact repeat is a held value and skipped."""
        volts = _number(inputs.get("battery_voltage"))
        amps = _number(inputs.get("total_current"))
        if volts is None or amps is None or (volts, amps) == self._last:
            return
        self._last = (volts, amps)
        self.identifier.add_sample(volts, amps)
        self._telemetry = None

    def telemetry(self) -> list[TelemetryValue]:
        """The fit's values, rebuilt only after a sample went in (as for a mechanism)."""
        ident = self.identifier
        cached = self._telemetry
        if cached is not None and cached[0] == ident.sample_count:
            return cached[1]
        p = self.prefix
        rec = ident.recommendation()
        out = [
            TelemetryValue(p + "ResistanceOhms", "double", ident.resistance_ohm()),
            TelemetryValue(p + "OpenCircuitVolts", "double", ident.open_circuit_v(), "v"),
            TelemetryValue(p + "PinnedDown", "boolean", rec is not None),
            TelemetryValue(p + "Describe", "string", rec.describe() if rec is not None else ident.describe()),
            TelemetryValue(p + "Samples", "int", ident.sample_count),
        ]
        self._telemetry = (ident.sample_count, out)
        return out


class IdentificationExtension:
    """A FrameExtension: the configured feedforward identifiers and the battery identifier."""

    name = "identification"

    def __init__(self, identifiers: Sequence[IdentifierConfig], battery: bool) -> None:
        self.channels = [MechanismChannel(c) for c in identifiers]
        self.battery = BatteryChannel() if battery else None

    @staticmethod
    def from_config(config: PhysicsConfig) -> IdentificationExtension | None:
        """The extension for a config, or None when it asks for no identification at all."""
        if not asks_for_identification(config):
            return None
        return IdentificationExtension(config.identifiers, asks_for_battery_identification(config))

    def input_topics(self) -> Sequence[InputTopic]:
        return tuple(topic for channel in self.channels for topic in channel.input_topics())

    def step(self, frame: FrameContext) -> Sequence[TelemetryValue]:
        t_s = frame.sample.timestamp_s
        out: list[TelemetryValue] = []
        for channel in self.channels:
            channel.feed(t_s, frame.inputs)
            out.extend(channel.telemetry())
        if self.battery is not None:
            self.battery.feed(frame.inputs)
            out.extend(self.battery.telemetry())
        return out


def extensions_from_config(config: PhysicsConfig) -> list[IdentificationExtension]:
    """The daemon's factory: one identification extension when the config asks for any."""
    extension = IdentificationExtension.from_config(config)
    return [extension] if extension is not None else []
