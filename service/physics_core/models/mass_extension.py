"""The mass tree on the daemon's loop: config's ``[[mechanism]]`` entries bound to NT positions.

Each frame, before the core runs, the live tree sets the core's tipping limit (the worst case over
all directions, which equals the static DrivetrainModel limit while nothing has moved); after it,
the extension publishes the live centre of mass, the tip margin and wheel loads at the estimated
acceleration, and each link's field pose. Positions arrive as Catalyst publishes them: metres for
a linear mechanism, DEGREES for a rotational one (converted to radians here, once).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

from physics_core.config import MechanismConfig, PhysicsConfig
from physics_core.core.health import DegradedInput
from physics_core.core.telemetry import TelemetryValue
from physics_core.extensions import FrameContext, InputTopic, asks_for_mass_tree
from physics_core.models.mass_tree import ArticulatedRobotModel, MechanismModel, chassis_of
from physics_core.models.stability import StabilityModel, to_robot_frame

__all__ = ["MassTreeExtension", "extensions_from_config", "input_key", "mechanism_links"]

#: The limit handed to the core once the centre of mass is at or past the support edge.
MIN_TIPPING_LIMIT_MPS2 = 1e-3


def input_key(mechanism_name: str) -> str:
    """The extension-input key of a mechanism's position: the words Health/DegradedInputs shows,
    so the assembler's "no value received" entry and ours are the same line."""
    return f"{mechanism_name} position"


def _usable(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _all_finite(values: Sequence[float]) -> bool:
    # NaN and infinities survive a sum (inf - inf is NaN); only a sum past 1e308 of finite values
    # is refused too, and no pose, load or CoM gets there. One C loop instead of a generator.
    return math.isfinite(sum(values))


def mechanism_links(
    mechanisms: Sequence[MechanismConfig], positions: Mapping[str, float]
) -> list[MechanismModel]:
    """Links for config entries, each reading its live position (metres or radians) from
    ``positions[name]``."""
    links = []
    for mech in mechanisms:
        name = mech.name
        supplier = lambda n=name: positions[n]  # noqa: E731 - one closure per link
        parent = mech.parent or None
        if mech.kind == "linear":
            link = MechanismModel.linear(
                name, mech.mass_kg, supplier, along=mech.axis, mount_m=mech.mount_m,
                com_m=mech.com_m, child_of=parent,
            )
        else:
            link = MechanismModel.rotational(
                name, mech.mass_kg, supplier, about=mech.axis, mount_m=mech.mount_m,
                com_m=mech.com_m, child_of=parent,
            )
        links.append(link)
    return links


class MassTreeExtension:
    """A FrameExtension: live centre of mass, tipping limit, tip margin, wheel loads, link poses."""

    name = "mass_tree"

    def __init__(self, config: PhysicsConfig) -> None:
        mechanisms = config.mechanisms
        whole = config.robot_model()
        chassis = chassis_of(whole, sum(m.mass_kg for m in mechanisms))
        chassis_com = config.chassis.com_m or (0.0, 0.0, whole.com_height_m)
        self._mechanisms = tuple(mechanisms)
        self._rotational = {m.name for m in mechanisms if m.kind == "rotational"}
        #: live positions in model units (metres, radians); 0 until the topic first arrives.
        self._positions: dict[str, float] = {m.name: 0.0 for m in mechanisms}
        self._arrived: set[str] = set()
        self._invalid: set[str] = set()
        self._keys = tuple((input_key(m.name), m.name) for m in mechanisms)
        #: the value object last absorbed for each mechanism: the daemon hands prepare and step
        #: the same mapping, so step finds the very same objects and has nothing to redo.
        self._seen: dict[str, Any] = {m.name: None for m in mechanisms}
        self.tree = ArticulatedRobotModel(chassis, mechanism_links(mechanisms, self._positions), chassis_com)
        self.stability = StabilityModel(self.tree)
        self._link_suffixes = tuple((m.name, f"Mass/Links/{m.name}/FieldPose") for m in mechanisms)
        self._dirty = False

    @staticmethod
    def from_config(config: PhysicsConfig) -> MassTreeExtension | None:
        """The extension for a config, or None when it describes no mechanisms."""
        if not asks_for_mass_tree(config):
            return None
        return MassTreeExtension(config)

    def input_topics(self) -> Sequence[InputTopic]:
        return tuple(
            InputTopic(input_key(m.name), m.position_topic, "double") for m in self._mechanisms
        )

    def _absorb(self, inputs: Mapping[str, Any]) -> None:
        """Take the latest positions; an unusable value keeps the last good one and is named."""
        seen = self._seen
        for key, name in self._keys:
            value = inputs.get(key)
            if value is None or value is seen[name]:
                continue  # absent, or the object this same frame's prepare already took
            seen[name] = value
            if not _usable(value):
                self._invalid.add(name)
                continue
            self._invalid.discard(name)
            self._arrived.add(name)
            position = math.radians(value) if name in self._rotational else float(value)
            if position != self._positions[name]:
                self._positions[name] = position
                self._dirty = True

    def _refresh(self) -> None:
        if self._dirty:
            self.tree.update()
            self._dirty = False

    def prepare(self, core: Any, inputs: Mapping[str, Any]) -> None:
        """Before ``core.update``: move the tree and hand the core its live tipping limit.

        A centre of mass at or past the support edge leaves no positive limit; the core is then
        given a tiny one, so any acceleration reads as far over the tipping limit instead of
        falling back to the static (centred) figure, which would claim a margin that is gone."""
        self._absorb(inputs)
        self._refresh()
        limit = self.stability.worst_case_acceleration_mps2()
        if not math.isfinite(limit):
            core.set_tipping_limit_mps2(None)
        else:
            core.set_tipping_limit_mps2(max(limit, MIN_TIPPING_LIMIT_MPS2))

    def degraded_inputs(self) -> tuple[DegradedInput, ...]:
        """The mechanism positions configured but never arrived, or whose last value was unusable."""
        entries = []
        for mech in self._mechanisms:
            if mech.name in self._invalid:
                entries.append(DegradedInput(input_key(mech.name), "invalid", "the last position was not a finite number"))
            elif mech.name not in self._arrived:
                entries.append(DegradedInput(input_key(mech.name), None, "no position received"))
        return tuple(entries)

    def step(self, frame: FrameContext) -> Sequence[TelemetryValue]:
        self._absorb(frame.inputs)
        self._refresh()
        state = frame.state
        pose = state.pose
        out: list[TelemetryValue] = []
        com = self.tree.center_of_mass_m()
        if _all_finite(com):
            out.append(TelemetryValue("Mass/CenterOfMass", "struct:Translation3d", com))
        acceleration = to_robot_frame(state.field_acceleration_mps2, pose.heading_rad)
        if _all_finite(acceleration):
            margin, loads = self.stability.tip_margin_and_wheel_loads(acceleration)
            if math.isfinite(margin):
                out.append(TelemetryValue("Stability/TipMarginMeters", "double", margin, "m"))
            if _all_finite(loads):
                out.append(TelemetryValue("Stability/WheelLoadsNewtons", "double[]", loads))
        robot_pose = (pose.x_m, pose.y_m, pose.heading_rad)
        if _all_finite(robot_pose):
            for name, suffix in self._link_suffixes:
                link_pose = self.tree.field_pose_tuple_of(name, robot_pose)
                if _all_finite(link_pose):
                    out.append(TelemetryValue(suffix, "struct:Pose3d", link_pose))
        return out


def extensions_from_config(config: PhysicsConfig) -> list[MassTreeExtension]:
    """The daemon's factory: one mass-tree extension when the config has mechanisms, else none."""
    extension = MassTreeExtension.from_config(config)
    return [extension] if extension is not None else []
