"""The mass tree: where the centre of mass actually is while mechanisms move.

The chassis (everything that never moves) plus linear, rotational, custom and fixed links, each
with a mass, a mount point in its parent's frame, an axis, a centre-of-mass offset in its own frame
and a live position read from a supplier. One ``pinocchio.Model`` is built at start-up; each loop
``update()`` reads the suppliers, sets the joint positions and asks Pinocchio for the centre of mass
(and with it every joint's placement; a link's frame is placed from its joint when it is read), so
every reader in that loop sees one consistent tree.

Frames: the robot frame of WPILib (+x forward, +y left, +z up, origin on the carpet under the
centre of the wheel rectangle). Poses travel as plain tuples ``(x, y, z, qw, qx, qy, qz)`` (metres,
unit quaternion), the field order of WPILib's ``Pose3d`` struct.

Rotation sign: right-handed about the link's axis, so a positive angle about the default +Y axis
takes +X toward -Z and pitches an arm's far end DOWN. An arm that counts "up" as positive needs
``about=(0, -1, 0)``. A wrong sign does not raise; it lowers the centre of mass as the arm rises.

Inertias are point masses at each link's centre of mass (zero rotational inertia): the centre of
mass and the frame placements, which are all this module asks of Pinocchio, depend on nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Callable, Sequence

import numpy as np
import pinocchio as pin

from physics_core.core.numerics import java_format
from physics_core.errors import ConfigurationError
from physics_core.models.robot import RobotModel

__all__ = [
    "LINEAR",
    "ROTATIONAL",
    "CUSTOM",
    "FIXED",
    "IDENTITY_POSE",
    "MechanismModel",
    "ArticulatedRobotModel",
    "chassis_of",
    "compose_field_pose",
]

Vector3 = tuple[float, float, float]
#: (x, y, z, qw, qx, qy, qz): metres and a unit quaternion, the order of WPILib's Pose3d struct.
Pose3 = tuple[float, float, float, float, float, float, float]

LINEAR = "linear"
ROTATIONAL = "rotational"
CUSTOM = "custom"
FIXED = "fixed"

IDENTITY_POSE: Pose3 = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
_ORIGIN: Vector3 = (0.0, 0.0, 0.0)
_ZERO_INERTIA = np.zeros((3, 3))


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _vector(where: str, value: Any) -> Vector3:
    """A finite 3-vector as a tuple of floats, or a one-line ValueError naming the argument."""
    try:
        items = tuple(value)
    except TypeError:
        raise ValueError(f"{where}: must be three finite numbers (x, y, z), got {value!r}") from None
    if len(items) != 3 or not all(_finite(v) for v in items):
        raise ValueError(f"{where}: must be three finite numbers (x, y, z), got {value!r}")
    return (float(items[0]), float(items[1]), float(items[2]))


def _unit_axis(where: str, value: Any) -> Vector3:
    x, y, z = _vector(where, value)
    norm = math.sqrt(x * x + y * y + z * z)
    if norm < 1e-12:
        raise ConfigurationError(f"{where}: the axis must not be the zero vector, got {value!r}")
    return (x / norm, y / norm, z / norm)


@dataclass(frozen=True, slots=True)
class MechanismModel:
    """One link of the mass tree, built with ``linear``, ``rotational``, ``custom`` or ``fixed``.

    ``source`` is the live supplier: metres of travel (linear), radians (rotational) or a whole
    local pose tuple (custom); fixed links have none. ``parent`` None means chassis-mounted.
    """

    name: str
    kind: str
    mass_kg: float
    parent: str | None
    mount_m: Vector3
    axis: Vector3
    com_m: Vector3
    source: Callable[[], Any] | None

    @staticmethod
    def linear(
        name: str,
        mass_kg: float,
        position_m: Callable[[], float] | None = None,
        *,
        along: Sequence[float] = (0.0, 0.0, 1.0),
        mount_m: Sequence[float] = _ORIGIN,
        com_m: Sequence[float] = _ORIGIN,
        child_of: str | None = None,
    ) -> MechanismModel:
        """A slide: local transform = translation ``mount + unit(along) * position``, no rotation.

        The travel axis is in the PARENT frame, so a slide on a rotated arm extends along the arm.
        """
        _check_mass(name, mass_kg)
        _check_source(name, "linear", "position_m", position_m)
        axis = _unit_axis(f"link {name!r}.along", along)
        return MechanismModel(
            name, LINEAR, float(mass_kg), child_of or None,
            _vector(f"link {name!r}.mount_m", mount_m), axis,
            _vector(f"link {name!r}.com_m", com_m), position_m,
        )

    @staticmethod
    def rotational(
        name: str,
        mass_kg: float,
        angle_rad: Callable[[], float] | None = None,
        *,
        about: Sequence[float] = (0.0, 1.0, 0.0),
        mount_m: Sequence[float] = _ORIGIN,
        com_m: Sequence[float] = _ORIGIN,
        child_of: str | None = None,
    ) -> MechanismModel:
        """A pivot at ``mount``: right-handed rotation by the angle about ``unit(about)``.

        With the default +Y axis a positive angle pitches the far end down; pass (0, -1, 0) when
        the arm's "up" is positive. ``com_m`` is where the mass sits along the arm (link frame).
        """
        _check_mass(name, mass_kg)
        _check_source(name, "rotational", "angle_rad", angle_rad)
        axis = _unit_axis(f"link {name!r}.about", about)
        return MechanismModel(
            name, ROTATIONAL, float(mass_kg), child_of or None,
            _vector(f"link {name!r}.mount_m", mount_m), axis,
            _vector(f"link {name!r}.com_m", com_m), angle_rad,
        )

    @staticmethod
    def custom(
        name: str,
        mass_kg: float,
        transform: Callable[[], Pose3] | None = None,
        *,
        com_m: Sequence[float] = _ORIGIN,
        child_of: str | None = None,
    ) -> MechanismModel:
        """A link whose whole local transform (parent frame -> link frame) comes from ``transform``
        as ``(x, y, z, qw, qx, qy, qz)``; there is no separate mount point."""
        _check_mass(name, mass_kg)
        _check_source(name, "custom", "transform", transform)
        return MechanismModel(
            name, CUSTOM, float(mass_kg), child_of or None, _ORIGIN, _ORIGIN,
            _vector(f"link {name!r}.com_m", com_m), transform,
        )

    @staticmethod
    def fixed(
        name: str, mass_kg: float, position_m: Sequence[float], *, child_of: str | None = None
    ) -> MechanismModel:
        """A part that never moves relative to its parent (a battery, a gripper on a wrist).

        The position is the link's frame (not a CoM offset), so ``pose_of`` reports where it is.
        """
        _check_mass(name, mass_kg)
        return MechanismModel(
            name, FIXED, float(mass_kg), child_of or None,
            _vector(f"link {name!r}.position_m", position_m), _ORIGIN, _ORIGIN, None,
        )

    def describe(self) -> str:
        where = self.parent or "chassis"
        return f"{self.name}: {self.kind}, {java_format(self.mass_kg, 2)} kg on {where}"


def _check_mass(name: str, mass_kg: Any) -> None:
    if not _finite(mass_kg) or not (mass_kg > 0.0):
        raise ValueError(f"link {name!r}.mass_kg: must be a positive, finite mass, got {mass_kg!r}")


def _check_source(name: str, kind: str, argument: str, source: Any) -> None:
    if source is None:
        raise ConfigurationError(
            f"link {name!r}: a {kind} link needs its live {argument} supplier, got none"
        )
    if not callable(source):
        raise ConfigurationError(
            f"link {name!r}.{argument}: must be a zero-argument callable, got {source!r}"
        )


def _topological_order(links: Sequence[MechanismModel]) -> list[MechanismModel]:
    """Parents before children, otherwise declaration order; raise on a cycle."""
    by_name = {link.name: link for link in links}
    for link in links:
        # Every parent exists (checked before), so a chain either reaches the chassis or repeats.
        seen = {link.name}
        parent = link.parent
        while parent is not None:
            if parent in seen:
                raise ConfigurationError(
                    f"mass tree: link {link.name!r} is its own ancestor "
                    f"(child_of chain {' -> '.join([link.name, *_chain(by_name, link)])})"
                )
            seen.add(parent)
            parent = by_name[parent].parent
    placed: set[str] = set()
    order: list[MechanismModel] = []
    while len(order) < len(links):
        for link in links:
            if link.name not in placed and (link.parent is None or link.parent in placed):
                order.append(link)
                placed.add(link.name)
    return order


def _chain(by_name: dict[str, MechanismModel], link: MechanismModel) -> list[str]:
    """The parents of a link on a cycle, up to and including the first repeated name."""
    names = [link.name]
    parent = link.parent
    while parent is not None and parent not in names:
        names.append(parent)
        parent = by_name[parent].parent
    return names[1:] + ([parent] if parent is not None else [])


def _se3(translation: Vector3) -> pin.SE3:
    return pin.SE3(np.eye(3), np.array(translation, dtype=float))


def _quat_multiply(a: tuple[float, float, float, float], b: tuple[float, float, float, float]):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def compose_field_pose(robot_pose: Sequence[float], local: Pose3) -> Pose3:
    """Lift a field pose ``(x, y, heading_rad)`` to 3D (flat on the carpet, yaw only) and compose
    it with a robot-frame pose: ``t = (x, y, 0) + Rz(yaw) t_local``, ``R = Rz(yaw) R_local``."""
    x, y, heading = robot_pose[0], robot_pose[1], robot_pose[2]
    c, s = math.cos(heading), math.sin(heading)
    lx, ly, lz = local[0], local[1], local[2]
    half_c, half_s = math.cos(heading / 2.0), math.sin(heading / 2.0)
    qw, qx, qy, qz = _quat_multiply((half_c, 0.0, 0.0, half_s), (local[3], local[4], local[5], local[6]))
    return (x + c * lx - s * ly, y + s * lx + c * ly, lz, qw, qx, qy, qz)


class ArticulatedRobotModel:
    """The live centre of mass and link poses of a chassis plus its mechanism links.

    ``chassis`` is a RobotModel whose mass is only the parts that never move; ``chassis_com_m``
    defaults to (0, 0, chassis.com_height_m). Suppliers are read only by ``update()`` (also run
    once at build), so a loop calls ``update()`` once and then reads any number of outputs.
    """

    def __init__(
        self,
        chassis: RobotModel | None,
        links: Sequence[MechanismModel] = (),
        chassis_com_m: Sequence[float] | None = None,
    ) -> None:
        if chassis is None:
            raise ConfigurationError("mass tree: a chassis RobotModel is required, got none")
        if not isinstance(chassis, RobotModel):
            raise ValueError(f"mass tree: chassis must be a RobotModel, got {type(chassis).__name__}")
        self.chassis = chassis
        self.chassis_com_m: Vector3 = (
            (0.0, 0.0, chassis.com_height_m)
            if chassis_com_m is None
            else _vector("mass tree: chassis_com_m", chassis_com_m)
        )
        by_name: dict[str, MechanismModel] = {}
        for link in links:
            if not isinstance(link, MechanismModel):
                raise ValueError(f"mass tree: every link must be a MechanismModel, got {link!r}")
            if link.name in by_name:
                raise ConfigurationError(f"mass tree: link {link.name!r} is listed twice")
            by_name[link.name] = link
        for link in links:
            if link.parent is not None and link.parent not in by_name:
                others = ", ".join(sorted(n for n in by_name if n != link.name)) or "none"
                raise ConfigurationError(
                    f"mass tree: link {link.name!r} is child_of {link.parent!r}, which is not a "
                    f"link here (expected one of: {others}, or None for the chassis)"
                )
        self._links = tuple(links)
        self._by_name = by_name
        self._build(_topological_order(self._links))
        self._total_mass_kg = chassis.mass_kg + sum(link.mass_kg for link in self._links)
        self._com: Vector3 = self.chassis_com_m
        self._rejected: tuple[str, ...] = ()
        self.update()

    @staticmethod
    def of_chassis_only(chassis: RobotModel) -> ArticulatedRobotModel:
        return ArticulatedRobotModel(chassis)

    # --- build -----------------------------------------------------------------------------

    def _build(self, order: list[MechanismModel]) -> None:
        model = pin.Model()
        model.name = "physics_core_mass_tree"
        # The chassis rides on a free-flyer root held at identity: its frame IS the robot frame.
        # (Pinocchio ignores the universe body's inertia, so the chassis needs a joint of its own.)
        root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "chassis")
        model.appendBodyToJoint(
            root, pin.Inertia(self.chassis.mass_kg, np.array(self.chassis_com_m), _ZERO_INERTIA),
            pin.SE3.Identity(),
        )
        # Each link's frame is (joint, placement in that joint's frame): a moving link owns its
        # joint (placement identity); a fixed link rides on its parent's joint at an offset.
        frame_of: dict[str, tuple[int, pin.SE3]] = {}
        # (link, supplier, first q index, custom?); custom links fill 7 entries, the others one.
        bindings: list[tuple[MechanismModel, Callable[[], Any], int, bool]] = []
        frame_ids: dict[str, int] = {}
        for link in order:
            if link.parent is None:
                parent_joint, parent_placement = root, pin.SE3.Identity()
            else:
                parent_joint, parent_placement = frame_of[link.parent]
            placement = parent_placement * _se3(link.mount_m)
            inertia = pin.Inertia(link.mass_kg, np.array(link.com_m), _ZERO_INERTIA)
            if link.kind == FIXED:
                model.appendBodyToJoint(parent_joint, inertia, placement)
                frame_of[link.name] = (parent_joint, placement)
            else:
                if link.kind == LINEAR:
                    joint = pin.JointModelPrismaticUnaligned(np.array(link.axis))
                elif link.kind == ROTATIONAL:
                    joint = pin.JointModelRevoluteUnaligned(np.array(link.axis))
                else:
                    joint = pin.JointModelFreeFlyer()
                joint_id = model.addJoint(parent_joint, joint, placement, link.name)
                model.appendBodyToJoint(joint_id, inertia, pin.SE3.Identity())
                bindings.append((link, link.source, model.joints[joint_id].idx_q, link.kind == CUSTOM))
                frame_of[link.name] = (joint_id, pin.SE3.Identity())
            joint_id, frame_placement = frame_of[link.name]
            frame_ids[link.name] = model.addFrame(
                pin.Frame(link.name, joint_id, frame_placement, pin.FrameType.OP_FRAME)
            )
        self._model = model
        self._data = model.createData()
        self._q = pin.neutral(model)
        # The same memory as a buffer: writing one float through it skips numpy's item
        # assignment machinery (about half the cost with the caches cold, as each loop's are).
        self._q_slots = memoryview(self._q)
        self._bindings = tuple(bindings)
        self._frame_ids = frame_ids

    # --- per loop ----------------------------------------------------------------------------

    def update(self) -> tuple[str, ...]:
        """Read every supplier, move the joints and recompute the centre of mass and placements.

        A non-finite value (or a custom pose that is not 7 finite numbers with a non-zero
        quaternion) is refused: that link keeps its last good position. Returns the refused links.
        """
        q = self._q
        slots = self._q_slots
        rejected: list[str] = []
        for link, source, index, custom in self._bindings:
            value = source()
            if custom:
                if not _set_custom(q, index, value):
                    rejected.append(link.name)
            elif value.__class__ is float and value - value == 0.0:
                slots[index] = value  # a finite plain float, the daemon's case
            elif _finite(value):
                slots[index] = float(value)  # an int or a float subclass (a buffer takes floats)
            else:
                rejected.append(link.name)
        if self._links:
            # centerOfMass runs the forward kinematics (every joint's placement); a link's frame
            # is placed from its joint only when asked (pose_of): a tree read for its centre of
            # mass alone (the planning constraints') never pays for the frames, and one read
            # pays for its own frame only (each Pinocchio call costs ~10 us with cold caches).
            com = pin.centerOfMass(self._model, self._data, q, False)
            self._com = tuple(com.tolist())
        # With no links the chassis CoM is the answer exactly (Pinocchio's m*c/m can be an ulp
        # off), so the stability limits equal DrivetrainModel's bit for bit.
        self._rejected = tuple(rejected)
        return self._rejected

    @property
    def rejected_links(self) -> tuple[str, ...]:
        """Links whose supplier gave an unusable value at the last ``update()``."""
        return self._rejected

    # --- outputs ----------------------------------------------------------------------------

    def links(self) -> tuple[MechanismModel, ...]:
        return self._links

    def link_names(self) -> tuple[str, ...]:
        return tuple(link.name for link in self._links)

    def total_mass_kg(self) -> float:
        return self._total_mass_kg

    def center_of_mass_m(self) -> Vector3:
        """The live centre of mass, robot frame, metres (as of the last ``update()``)."""
        return self._com

    def center_of_mass_height_m(self) -> float:
        return self._com[2]

    def center_of_mass_shift_m(self) -> float:
        """How far the live centre of mass sits from the chassis's own, metres."""
        cx, cy, cz = self.chassis_com_m
        return math.sqrt(
            (self._com[0] - cx) ** 2 + (self._com[1] - cy) ** 2 + (self._com[2] - cz) ** 2
        )

    def pose_of(self, name: str) -> Pose3 | None:
        """A link's frame in the robot frame as ``(x, y, z, qw, qx, qy, qz)``; None if unknown."""
        frame_id = self._frame_ids.get(name)
        if frame_id is None:
            return None
        placement = pin.updateFramePlacement(self._model, self._data, frame_id)
        x, y, z, qx, qy, qz, qw = pin.SE3ToXYZQUAT(placement).tolist()
        return (x, y, z, qw, qx, qy, qz)

    def rotation_of(self, name: str) -> np.ndarray | None:
        """A link's rotation matrix in the robot frame (a copy); None if unknown."""
        frame_id = self._frame_ids.get(name)
        if frame_id is None:
            return None
        return np.array(pin.updateFramePlacement(self._model, self._data, frame_id).rotation)

    def field_pose_tuple_of(self, name: str, robot_pose: Sequence[float]) -> Pose3 | None:
        """A link's field pose from the chassis's field pose ``(x, y, heading_rad)``, assuming the
        chassis is flat on the carpet; None if the link is unknown. The hot-path variant."""
        local = self.pose_of(name)
        if local is None:
            return None
        return compose_field_pose(robot_pose, local)

    def describe(self) -> str:
        x, y, z = self._com
        return (
            f"ArticulatedRobotModel[{java_format(self._total_mass_kg, 1)} kg total, "
            f"{len(self._links)} link(s), CoM ({java_format(x, 3)}, {java_format(y, 3)}, "
            f"{java_format(z, 3)}) m]"
        )

    def with_chassis(self, chassis: RobotModel) -> ArticulatedRobotModel:
        """The same links on a different chassis (for comparing a measurement's effect)."""
        return ArticulatedRobotModel(chassis, self._links, self.chassis_com_m)


def _set_custom(q: np.ndarray, index: int, pose: Any) -> bool:
    """Write a custom link's (x, y, z, qw, qx, qy, qz) into Pinocchio's free-flyer (x, y, z,
    qx, qy, qz, qw) slot, normalising the quaternion; False (and q untouched) if unusable."""
    try:
        values = tuple(pose)
    except TypeError:
        return False
    if len(values) != 7 or not all(_finite(v) for v in values):
        return False
    x, y, z, qw, qx, qy, qz = values
    norm = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    if norm < 1e-9:
        return False
    q[index : index + 7] = (x, y, z, qx / norm, qy / norm, qz / norm, qw / norm)
    return True


def chassis_of(robot: RobotModel, moving_mass_kg: float) -> RobotModel:
    """The non-moving part of a whole robot: the same geometry, its mass less the mechanisms'."""
    remaining = robot.mass_kg - moving_mass_kg
    if not (remaining > 0.0):
        raise ConfigurationError(
            f"mass tree: the mechanisms weigh {moving_mass_kg:g} kg, which leaves nothing for the "
            f"chassis of a {robot.mass_kg:g} kg robot (robot mass is the whole robot)"
        )
    return replace(robot, mass_kg=remaining)
