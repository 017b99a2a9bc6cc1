"""The TOML config file, loaded into typed, frozen objects.

Every problem in a file is collected (not just the first) and reported one line each as
``FILE: key.path: what was expected, got what``. Unknown keys are errors, so a typo never silently
falls back to a default. The schema is CONTRACT.md section 6 plus the keys documented in
``docs/configuration.md``.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from physics_core.errors import ConfigurationError

PROFILES = ("MINIMAL", "BALANCED", "ADVANCED", "SYSTEMCORE")
DEFAULT_OUTPUT_ROOT = "/Catalyst/Physics"
DEFAULT_PORT = 5810

#: Input key -> default topic (CONTRACT.md section 3). Mechanism topics are per ``[[mechanism]]``.
DEFAULT_INPUT_TOPICS: dict[str, str] = {
    "pose": "/Catalyst/Swerve/Pose",
    "chassis_speeds": "/Catalyst/Swerve/ChassisSpeeds",
    "module_states": "/Catalyst/Swerve/ModuleStates",
    "acceleration": "/Catalyst/IMU/Acceleration",
    "yaw_rate": "/Catalyst/IMU/YawRate",
    "battery_voltage": "/Catalyst/Power/BatteryVoltage",
    "total_current": "/Catalyst/Power/TotalCurrent",
}
REQUIRED_INPUTS = ("pose", "chassis_speeds")


class ConfigError(ConfigurationError):
    """A config file with problems; ``problems`` holds one line per problem."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__("\n".join(problems))
        self.problems = problems


# --- Typed sections ------------------------------------------------------------------------


@dataclass(frozen=True)
class RobotConfig:
    mass_kg: float = 54.4
    track_width_m: float = 0.74
    wheelbase_m: float = 0.74
    wheel_radius_m: float = 0.0508
    com_height_m: float = 0.20
    friction_coefficient: float = 0.9
    release_delay_s: float = 0.12
    moment_of_inertia_kg_m2: float = 0.0


@dataclass(frozen=True)
class DrivetrainConfig:
    #: (x, y) of each module in kinematics order, robot frame, metres.
    module_positions_m: tuple[tuple[float, float], ...] = (
        (0.37, 0.37),
        (0.37, -0.37),
        (-0.37, 0.37),
        (-0.37, -0.37),
    )


@dataclass(frozen=True)
class CoreConfig:
    profile: str = "BALANCED"
    pose_outlier_gate_m: float = 1.0


@dataclass(frozen=True)
class NetworkConfig:
    team: int | None = None
    server: str | None = None
    port: int = DEFAULT_PORT
    output_root: str = DEFAULT_OUTPUT_ROOT
    identity: str = "physics-core"


@dataclass(frozen=True)
class VisionConfig:
    name: str
    kind: str = "pose2d"  # or "limelight"
    topic: str = ""
    std_dev_m: float = 0.05


@dataclass(frozen=True)
class LaunchConfig:
    flight_time_s: float | None = None


@dataclass(frozen=True)
class ChassisConfig:
    com_m: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class MechanismConfig:
    name: str
    kind: str  # "linear" or "rotational"
    mass_kg: float
    mount_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    com_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    parent: str = ""
    position_topic: str = ""


@dataclass(frozen=True)
class IdentifierConfig:
    """An online feedforward identifier fed from a mechanism's topics."""

    name: str
    kind: str = "simple"  # "simple", "elevator" or "arm"
    seed: tuple[float, ...] | None = None
    voltage_topic: str = ""
    velocity_topic: str = ""
    position_topic: str = ""
    velocity_deadband: float = 0.05
    form: str = "sysid"  # WPILib SysId's discrete-time fit (what identify runs), or "voltage" (the reference's)


@dataclass(frozen=True)
class PowerConfig:
    internal_resistance_ohm: float = 0.020
    minimum_voltage_v: float = 7.5
    identify_battery: bool = True


@dataclass(frozen=True)
class ConstraintsConfig:
    enabled: bool = True
    max_speed_mps: float = 4.5
    usable_fraction: float = 0.85
    minimum_speed_scale: float = 0.25


@dataclass(frozen=True)
class CapabilityConfig:
    enabled: bool = True
    max_speed_mps: float = 4.5
    usable_traction_fraction: float = 0.8


@dataclass(frozen=True)
class RecordingConfig:
    """``[recording]``: how much of the disk ``run --record DIR`` may keep (docs/replay.md)."""

    max_total_mb: float = 8000.0
    min_free_mb: float = 1000.0


@dataclass(frozen=True)
class ServiceConfig:
    heartbeat_file: str = "/run/physics-core/heartbeat"
    summary_interval_s: float = 60.0
    stale_after_s: float = 0.5
    log_level: str = "info"


@dataclass(frozen=True)
class PhysicsConfig:
    robot: RobotConfig = field(default_factory=RobotConfig)
    drivetrain: DrivetrainConfig = field(default_factory=DrivetrainConfig)
    core: CoreConfig = field(default_factory=CoreConfig)
    network: NetworkConfig = field(default_factory=NetworkConfig)
    #: input key -> topic; an input set to "" in the file is not configured (not expected).
    inputs: dict[str, str] = field(default_factory=lambda: dict(DEFAULT_INPUT_TOPICS))
    #: one SwerveModuleState topic per module, kinematics order, for robots (and logs) that
    #: publish each module on its own topic instead of one array; empty = use inputs.module_states.
    module_state_topics: tuple[str, ...] = ()
    vision: tuple[VisionConfig, ...] = ()
    launch: LaunchConfig = field(default_factory=LaunchConfig)
    chassis: ChassisConfig = field(default_factory=ChassisConfig)
    mechanisms: tuple[MechanismConfig, ...] = ()
    identifiers: tuple[IdentifierConfig, ...] = ()
    power: PowerConfig = field(default_factory=PowerConfig)
    constraints: ConstraintsConfig = field(default_factory=ConstraintsConfig)
    capability: CapabilityConfig = field(default_factory=CapabilityConfig)
    service: ServiceConfig = field(default_factory=ServiceConfig)
    recording: RecordingConfig = field(default_factory=RecordingConfig)
    source: str = "<defaults>"

    def robot_model(self):
        """The core's RobotModel for this config."""
        from physics_core.models.robot import RobotModel

        r = self.robot
        return RobotModel(
            mass_kg=r.mass_kg,
            track_width_m=r.track_width_m,
            wheelbase_m=r.wheelbase_m,
            wheel_radius_m=r.wheel_radius_m,
            com_height_m=r.com_height_m,
            friction_coefficient=r.friction_coefficient,
            moment_of_inertia_kg_m2=r.moment_of_inertia_kg_m2,
        )

    def input_topic(self, key: str) -> str | None:
        """The topic of an input, or None when the config switched it off."""
        topic = self.inputs.get(key, "")
        return topic or None

    def describe(self) -> str:
        """What the file describes, in a few lines a person can check against the robot."""
        r = self.robot
        lines = [
            f"config {self.source}",
            f"  robot: {r.mass_kg:g} kg, footprint {r.track_width_m:g} x {r.wheelbase_m:g} m, "
            f"wheel radius {r.wheel_radius_m:g} m, CoM height {r.com_height_m:g} m, "
            f"mu {r.friction_coefficient:g}, release delay {r.release_delay_s:g} s",
            f"  modules ({len(self.drivetrain.module_positions_m)}, kinematics order): "
            + ", ".join(f"({x:g}, {y:g})" for x, y in self.drivetrain.module_positions_m),
            f"  profile: {self.core.profile}",
        ]
        if self.network.server:
            where = f"server {self.network.server}"
        elif self.network.team is not None:
            where = f"team {self.network.team}"
        else:
            where = "no server set (pass --server or --team)"
        lines.append(f"  network: {where}, port {self.network.port}, outputs under {self.network.output_root}")
        lines.append("  inputs:")
        for key in DEFAULT_INPUT_TOPICS:
            if key == "module_states" and self.module_state_topics:
                lines.extend(self._describe_module_state_topics())
                continue
            topic = self.input_topic(key)
            lines.append(f"    {key}: {topic if topic else '(off)'}")
        for cam in self.vision:
            lines.append(f"    vision {cam.name} ({cam.kind}): {cam.topic}")
        for mech in self.mechanisms:
            parent = mech.parent or "chassis"
            unit = "m" if mech.kind == "linear" else "deg"
            lines.append(
                f"  mechanism {mech.name}: {mech.kind}, {mech.mass_kg:g} kg on {parent}, "
                f"position from {mech.position_topic} ({unit})"
            )
        for ident in self.identifiers:
            lines.append(f"  identifier {ident.name}: {ident.kind} feedforward")
        if self.launch.flight_time_s is not None:
            lines.append(f"  launch: flight time {self.launch.flight_time_s:g} s")
        return "\n".join(lines)

    def _describe_module_state_topics(self) -> list[str]:
        """The per-module topics the daemon subscribes to in place of the array topic (which it
        then never reads, so it is not shown), one line per module in kinematics order."""
        names = module_names(len(self.module_state_topics))
        return ["    module_states: one topic per module (kinematics order)"] + [
            f"      {name}: {topic}" for name, topic in zip(names, self.module_state_topics)
        ]


def module_names(count: int) -> list[str]:
    """The name a person reads for each module, kinematics order."""
    if count == 4:
        return ["front-left module", "front-right module", "back-left module", "back-right module"]
    return [f"module {i}" for i in range(count)]


# --- Loading -------------------------------------------------------------------------------


class _Reader:
    """Collects problems while turning a parsed TOML document into typed values."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.problems: list[str] = []

    def problem(self, path: str, message: str) -> None:
        self.problems.append(f"{self.source}: {path}: {message}")

    def table(self, doc: dict, key: str, allowed: set[str], path: str | None = None) -> dict:
        path = path or key
        value = doc.get(key, {})
        if not isinstance(value, dict):
            self.problem(path, f"must be a table, got {_kind(value)}")
            return {}
        self.unknown(value, allowed, path)
        return value

    def unknown(self, table: dict, allowed: set[str], path: str) -> None:
        for key in table:
            if key not in allowed:
                expected = ", ".join(sorted(allowed)) or "nothing"
                self.problem(f"{path}.{_key(key)}", f"unknown key (expected one of: {expected})")

    def number(
        self,
        table: dict,
        key: str,
        path: str,
        default: float | None,
        check: Callable[[float], bool] = math.isfinite,
        expected: str = "a finite number",
    ) -> float | None:
        if key not in table:
            return default
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.problem(f"{path}.{key}", f"must be {expected}, got {_show(value)}")
            return default
        number = float(value)
        if not math.isfinite(number) or not check(number):
            self.problem(f"{path}.{key}", f"must be {expected}, got {_show(value)}")
            return default
        return number

    def positive(self, table: dict, key: str, path: str, default: float | None) -> float | None:
        return self.number(table, key, path, default, lambda v: v > 0, "a positive number")

    def non_negative(self, table: dict, key: str, path: str, default: float | None) -> float | None:
        return self.number(table, key, path, default, lambda v: v >= 0, "a number >= 0")

    def string(self, table: dict, key: str, path: str, default: str, choices=None) -> str:
        if key not in table:
            return default
        value = table[key]
        if not isinstance(value, str):
            self.problem(f"{path}.{key}", f"must be a string, got {_show(value)}")
            return default
        if choices is not None and value not in choices:
            self.problem(
                f"{path}.{key}", f"must be one of {', '.join(choices)}, got {_show(value)}"
            )
            return default
        return value

    def boolean(self, table: dict, key: str, path: str, default: bool) -> bool:
        if key not in table:
            return default
        value = table[key]
        if not isinstance(value, bool):
            self.problem(f"{path}.{key}", f"must be true or false, got {_show(value)}")
            return default
        return value

    def integer(self, table: dict, key: str, path: str, default, low: int, high: int):
        if key not in table:
            return default
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, int) or not (low <= value <= high):
            self.problem(
                f"{path}.{key}", f"must be a whole number from {low} to {high}, got {_show(value)}"
            )
            return default
        return value

    def vector(self, table: dict, key: str, path: str, default, length: int):
        if key not in table:
            return default
        value = table[key]
        if (
            not isinstance(value, list)
            or len(value) != length
            or not all(_is_number(v) and math.isfinite(v) for v in value)
        ):
            self.problem(
                f"{path}.{key}", f"must be a list of {length} finite numbers, got {_show(value)}"
            )
            return default
        return tuple(float(v) for v in value)

    def array_of_tables(self, doc: dict, key: str) -> list[dict]:
        value = doc.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            self.problem(key, f"must be an array of tables ([[{key}]]), got {_kind(value)}")
            return []
        return value


def _key(key: str) -> str:
    """A key as it can be shown on one line: bare when plain, quoted (escaped) otherwise."""
    return key if _PLAIN_KEY.fullmatch(key) else repr(key)


_PLAIN_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _kind(value: Any) -> str:
    return {dict: "a table", list: "a list", str: "a string", bool: "a boolean"}.get(
        type(value), type(value).__name__
    )


def _show(value: Any) -> str:
    text = repr(value) if isinstance(value, str) else str(value).lower() if isinstance(value, bool) else str(value)
    return text if len(text) <= 60 else text[:57] + "..."


_TOP_LEVEL = {
    "robot", "drivetrain", "core", "network", "inputs", "vision", "launch", "chassis",
    "mechanism", "identifier", "power", "constraints", "capability", "service", "recording",
}


def parse_config(doc: dict, source: str = "<config>") -> PhysicsConfig:
    """Turn a parsed TOML document into a PhysicsConfig, or raise ConfigError with every problem.

    One reader per table, in this order, so the problems come in the order of the tables."""
    rd = _Reader(source)
    rd.unknown(doc, _TOP_LEVEL, "(top level)")
    robot, footprint_given = _robot(rd, doc)
    drivetrain = _drivetrain(rd, doc, robot, footprint_given)
    core = _core(rd, doc)
    network = _network(rd, doc)
    inputs, module_state_topics = _inputs(rd, doc, len(drivetrain.module_positions_m))
    vision = _vision(rd, doc)
    t = rd.table(doc, "launch", {"flight_time_s"})
    launch = LaunchConfig(flight_time_s=rd.positive(t, "flight_time_s", "launch", None))
    t = rd.table(doc, "chassis", {"com_m"})
    chassis = ChassisConfig(com_m=rd.vector(t, "com_m", "chassis", None, 3))
    mechanisms = _mechanisms(rd, doc, robot)
    identifiers = _identifiers(rd, doc)
    power = _power(rd, doc)
    constraints = _constraints(rd, doc)
    capability = _capability(rd, doc)
    service = _service(rd, doc)
    recording = _recording(rd, doc)
    if rd.problems:
        raise ConfigError(rd.problems)
    return PhysicsConfig(
        robot=robot,
        drivetrain=drivetrain,
        core=core,
        network=network,
        inputs=inputs,
        module_state_topics=module_state_topics,
        vision=vision,
        launch=launch,
        chassis=chassis,
        mechanisms=mechanisms,
        identifiers=identifiers,
        power=power,
        constraints=constraints,
        capability=capability,
        service=service,
        recording=recording,
        source=source,
    )


def _robot(rd: _Reader, doc: dict) -> tuple[RobotConfig, bool]:
    """[robot], and whether it gave a footprint (the default module positions follow it)."""
    defaults = RobotConfig()
    t = rd.table(
        doc,
        "robot",
        {"mass_kg", "footprint_m", "wheel_radius_m", "com_height_m", "friction_coefficient",
         "release_delay_s", "moment_of_inertia_kg_m2"},
    )
    footprint = rd.vector(t, "footprint_m", "robot", (defaults.track_width_m, defaults.wheelbase_m), 2)
    if footprint and not all(v > 0 for v in footprint):
        rd.problem("robot.footprint_m", f"must be two positive numbers, got {list(footprint)}")
        footprint = (defaults.track_width_m, defaults.wheelbase_m)
    robot = RobotConfig(
        mass_kg=rd.positive(t, "mass_kg", "robot", defaults.mass_kg),
        track_width_m=footprint[0],
        wheelbase_m=footprint[1],
        wheel_radius_m=rd.positive(t, "wheel_radius_m", "robot", defaults.wheel_radius_m),
        com_height_m=rd.positive(t, "com_height_m", "robot", defaults.com_height_m),
        friction_coefficient=rd.positive(
            t, "friction_coefficient", "robot", defaults.friction_coefficient
        ),
        release_delay_s=rd.non_negative(t, "release_delay_s", "robot", defaults.release_delay_s),
        moment_of_inertia_kg_m2=rd.non_negative(t, "moment_of_inertia_kg_m2", "robot", 0.0),
    )
    return robot, "footprint_m" in t


def _drivetrain(rd: _Reader, doc: dict, robot: RobotConfig, footprint_given: bool) -> DrivetrainConfig:
    """[drivetrain]: the module positions given, else the corners of the robot footprint."""
    t = rd.table(doc, "drivetrain", {"module_positions_m"})
    modules = DrivetrainConfig().module_positions_m
    if "module_positions_m" in t:
        value = t["module_positions_m"]
        ok = (
            isinstance(value, list)
            and 1 <= len(value) <= 8
            and all(
                isinstance(p, list) and len(p) == 2 and all(_is_number(c) and math.isfinite(c) for c in p)
                for p in value
            )
        )
        if ok:
            modules = tuple((float(p[0]), float(p[1])) for p in value)
        else:
            rd.problem(
                "drivetrain.module_positions_m",
                f"must be a list of 1 to 8 [x, y] pairs in metres, got {_show(value)}",
            )
    elif footprint_given:
        hx, hy = robot.wheelbase_m / 2.0, robot.track_width_m / 2.0
        modules = ((hx, hy), (hx, -hy), (-hx, hy), (-hx, -hy))
    return DrivetrainConfig(module_positions_m=modules)


def _core(rd: _Reader, doc: dict) -> CoreConfig:
    """[core]: the profile and the vision outlier gate."""
    t = rd.table(doc, "core", {"profile", "pose_outlier_gate_m"})
    profile = rd.string(t, "profile", "core", "BALANCED")
    if profile.upper() not in PROFILES:
        rd.problem("core.profile", f"must be one of {', '.join(PROFILES)}, got {profile!r}")
        profile = "BALANCED"
    core = CoreConfig(
        profile=profile.upper(),
        pose_outlier_gate_m=rd.positive(t, "pose_outlier_gate_m", "core", 1.0),
    )
    return core


def _network(rd: _Reader, doc: dict) -> NetworkConfig:
    """[network]: where the NT server is and what the service calls itself."""
    t = rd.table(doc, "network", {"team", "server", "port", "output_root", "identity"})
    output_root = rd.string(t, "output_root", "network", DEFAULT_OUTPUT_ROOT)
    if not output_root.startswith("/") or output_root.endswith("/") or len(output_root) < 2:
        rd.problem(
            "network.output_root",
            f"must start with '/' and not end with one (like /Catalyst/Physics), got {output_root!r}",
        )
        output_root = DEFAULT_OUTPUT_ROOT
    identity = rd.string(t, "identity", "network", "physics-core")
    if not identity.strip():
        rd.problem("network.identity", "must be a non-empty string")
        identity = "physics-core"
    network = NetworkConfig(
        team=rd.integer(t, "team", "network", None, 1, 25599),
        server=rd.string(t, "server", "network", "") or None,
        port=rd.integer(t, "port", "network", DEFAULT_PORT, 1, 65535),
        output_root=output_root,
        identity=identity,
    )
    if network.team is not None and network.server:
        rd.problem("network", "set team or server, not both")
    return network


def _inputs(rd: _Reader, doc: dict, module_count: int) -> tuple[dict[str, str], tuple[str, ...]]:
    """[inputs]: the topic of each input ("" for off) and the per-module state topics."""
    t = rd.table(doc, "inputs", set(DEFAULT_INPUT_TOPICS) | {"module_state_topics"})
    module_state_topics: tuple[str, ...] = ()
    if "module_state_topics" in t:
        value = t["module_state_topics"]
        if (
            isinstance(value, list)
            and len(value) == module_count
            and all(isinstance(v, str) and v.startswith("/") for v in value)
        ):
            module_state_topics = tuple(value)
        else:
            rd.problem(
                "inputs.module_state_topics",
                f"must be a list of {module_count} topics starting with '/' (one per module, "
                f"kinematics order), got {_show(value)}",
            )
    inputs = dict(DEFAULT_INPUT_TOPICS)
    for key in DEFAULT_INPUT_TOPICS:
        topic = rd.string(t, key, "inputs", inputs[key])
        if topic and not topic.startswith("/"):
            rd.problem(f"inputs.{key}", f"must be a topic starting with '/', or \"\" for off, got {topic!r}")
            continue
        if not topic and key in REQUIRED_INPUTS:
            rd.problem(f"inputs.{key}", "is required and cannot be switched off")
            continue
        inputs[key] = topic
    return inputs, module_state_topics


def _vision(rd: _Reader, doc: dict) -> tuple[VisionConfig, ...]:
    """[[vision]]: the cameras, one name each."""
    vision = []
    seen_cameras: set[str] = set()
    for i, cam in enumerate(rd.array_of_tables(doc, "vision")):
        path = f"vision[{i}]"
        rd.unknown(cam, {"name", "kind", "topic", "std_dev_m"}, path)
        name = rd.string(cam, "name", path, "")
        if not name:
            rd.problem(f"{path}.name", "is required (the camera's name)")
            continue
        if name in seen_cameras:
            rd.problem(f"{path}.name", f"camera {name!r} is listed twice")
        seen_cameras.add(name)
        kind = rd.string(cam, "kind", path, "pose2d", choices=("pose2d", "limelight"))
        default_topic = (
            f"/limelight-{name}/botpose_wpiblue" if kind == "limelight" else f"/Catalyst/Vision/{name}/Pose"
        )
        topic = rd.string(cam, "topic", path, default_topic) or default_topic
        vision.append(
            VisionConfig(name=name, kind=kind, topic=topic, std_dev_m=rd.positive(cam, "std_dev_m", path, 0.05))
        )
    return tuple(vision)


def _mechanisms(rd: _Reader, doc: dict, robot: RobotConfig) -> tuple[MechanismConfig, ...]:
    """[[mechanism]]: the mass tree's moving links; their parents must exist and leave the chassis some mass."""
    mechanisms = []
    names: set[str] = set()
    for i, mech in enumerate(rd.array_of_tables(doc, "mechanism")):
        path = f"mechanism[{i}]"
        rd.unknown(
            mech, {"name", "kind", "mass_kg", "mount_m", "axis", "com_m", "parent", "position_topic"}, path
        )
        name = rd.string(mech, "name", path, "")
        if not name:
            rd.problem(f"{path}.name", "is required (the mechanism's name, like Elevator)")
            continue
        if name in names:
            rd.problem(f"{path}.name", f"mechanism {name!r} is listed twice")
        names.add(name)
        kind = rd.string(mech, "kind", path, "linear", choices=("linear", "rotational"))
        mass = rd.positive(mech, "mass_kg", path, None)
        if mass is None and "mass_kg" not in mech:
            rd.problem(f"{path}.mass_kg", "is required (the moving mass in kg)")
        default_axis = (0.0, 0.0, 1.0) if kind == "linear" else (0.0, 1.0, 0.0)
        axis = rd.vector(mech, "axis", path, default_axis, 3)
        if math.hypot(*axis) < 1e-9:
            rd.problem(f"{path}.axis", "must not be the zero vector")
            axis = default_axis
        mechanisms.append(
            MechanismConfig(
                name=name,
                kind=kind,
                mass_kg=mass if mass is not None else 1.0,
                mount_m=rd.vector(mech, "mount_m", path, (0.0, 0.0, 0.0), 3),
                axis=axis,
                com_m=rd.vector(mech, "com_m", path, (0.0, 0.0, 0.0), 3),
                parent=rd.string(mech, "parent", path, ""),
                position_topic=rd.string(mech, "position_topic", path, f"/Catalyst/{name}/Position")
                or f"/Catalyst/{name}/Position",
            )
        )
    for i, mech in enumerate(mechanisms):
        if mech.parent and mech.parent not in names:
            rd.problem(
                f"mechanism[{i}].parent",
                f"names {mech.parent!r}, which is not a mechanism here (expected one of: "
                f"{', '.join(sorted(names - {mech.name})) or 'none'}, or \"\" for the chassis)",
            )
    moving_kg = sum(m.mass_kg for m in mechanisms)
    if mechanisms and moving_kg >= robot.mass_kg:
        rd.problem(
            "mechanism",
            f"the mechanisms weigh {moving_kg:g} kg in all, which leaves nothing for the chassis "
            f"of a {robot.mass_kg:g} kg robot (robot.mass_kg is the whole robot)",
        )
    return tuple(mechanisms)


def _identifiers(rd: _Reader, doc: dict) -> tuple[IdentifierConfig, ...]:
    """[[identifier]]: the mechanisms to identify feedforward gains for."""
    identifiers = []
    for i, ident in enumerate(rd.array_of_tables(doc, "identifier")):
        path = f"identifier[{i}]"
        rd.unknown(
            ident,
            {"name", "kind", "seed", "voltage_topic", "velocity_topic", "position_topic", "velocity_deadband", "form"},
            path,
        )
        name = rd.string(ident, "name", path, "")
        if not name:
            rd.problem(f"{path}.name", "is required (the mechanism's name, like Elevator)")
            continue
        kind = rd.string(ident, "kind", path, "simple", choices=("simple", "elevator", "arm"))
        seed = None
        if "seed" in ident:
            want = 3 if kind == "simple" else 4
            seed = rd.vector(ident, "seed", path, None, want)
        identifiers.append(
            IdentifierConfig(
                name=name,
                kind=kind,
                seed=seed,
                voltage_topic=rd.string(ident, "voltage_topic", path, f"/Catalyst/{name}/Voltage")
                or f"/Catalyst/{name}/Voltage",
                velocity_topic=rd.string(ident, "velocity_topic", path, f"/Catalyst/{name}/Velocity")
                or f"/Catalyst/{name}/Velocity",
                position_topic=rd.string(ident, "position_topic", path, f"/Catalyst/{name}/Position")
                or f"/Catalyst/{name}/Position",
                velocity_deadband=rd.non_negative(ident, "velocity_deadband", path, 0.05),
                form=rd.string(ident, "form", path, "sysid", choices=("sysid", "voltage")),
            )
        )
    return tuple(identifiers)


def _power(rd: _Reader, doc: dict) -> PowerConfig:
    """[power]: the battery model."""
    t = rd.table(doc, "power", {"internal_resistance_ohm", "minimum_voltage_v", "identify_battery"})
    power = PowerConfig(
        internal_resistance_ohm=rd.positive(t, "internal_resistance_ohm", "power", 0.020),
        minimum_voltage_v=rd.positive(t, "minimum_voltage_v", "power", 7.5),
        identify_battery=rd.boolean(t, "identify_battery", "power", True),
    )
    return power


def _constraints(rd: _Reader, doc: dict) -> ConstraintsConfig:
    """[constraints]: the planning constraints."""
    t = rd.table(doc, "constraints", {"enabled", "max_speed_mps", "usable_fraction", "minimum_speed_scale"})
    constraints = ConstraintsConfig(
        enabled=rd.boolean(t, "enabled", "constraints", True),
        max_speed_mps=rd.positive(t, "max_speed_mps", "constraints", 4.5),
        usable_fraction=rd.number(
            t, "usable_fraction", "constraints", 0.85, lambda v: 0 < v <= 1, "a number in (0, 1]"
        ),
        minimum_speed_scale=rd.number(
            t, "minimum_speed_scale", "constraints", 0.25, lambda v: 0 <= v <= 1, "a number in [0, 1]"
        ),
    )
    return constraints


def _capability(rd: _Reader, doc: dict) -> CapabilityConfig:
    """[capability]: the capability answer."""
    t = rd.table(doc, "capability", {"enabled", "max_speed_mps", "usable_traction_fraction"})
    capability = CapabilityConfig(
        enabled=rd.boolean(t, "enabled", "capability", True),
        max_speed_mps=rd.positive(t, "max_speed_mps", "capability", 4.5),
        usable_traction_fraction=rd.number(
            t, "usable_traction_fraction", "capability", 0.8, lambda v: 0 < v <= 1, "a number in (0, 1]"
        ),
    )
    return capability


def _service(rd: _Reader, doc: dict) -> ServiceConfig:
    """[service]: heartbeat, summary, staleness and logging."""
    t = rd.table(doc, "service", {"heartbeat_file", "summary_interval_s", "stale_after_s", "log_level"})
    service = ServiceConfig(
        heartbeat_file=rd.string(t, "heartbeat_file", "service", ServiceConfig.heartbeat_file),
        summary_interval_s=rd.positive(t, "summary_interval_s", "service", 60.0),
        stale_after_s=rd.positive(t, "stale_after_s", "service", 0.5),
        log_level=rd.string(
            t, "log_level", "service", "info", choices=("debug", "info", "warning", "error")
        ),
    )
    return service


def _recording(rd: _Reader, doc: dict) -> RecordingConfig:
    """[recording]: how much the recordings may take of the disk."""
    t = rd.table(doc, "recording", {"max_total_mb", "min_free_mb"})
    return RecordingConfig(
        max_total_mb=rd.positive(t, "max_total_mb", "recording", RecordingConfig.max_total_mb),
        min_free_mb=rd.non_negative(t, "min_free_mb", "recording", RecordingConfig.min_free_mb),
    )


def load_config(path: str | Path) -> PhysicsConfig:
    """Read and check a TOML config file; raise ConfigError naming every problem."""
    source = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise ConfigError([f"{source}: cannot read the file ({exc.strerror or exc})"]) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError([f"{source}: not UTF-8 text (byte {exc.start})"]) from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError([f"{source}: not valid TOML ({exc})"]) from None
    return parse_config(doc, source)


def default_config() -> PhysicsConfig:
    """The guide's example robot, used when no config file is given (demo, validate)."""
    return PhysicsConfig(source="<built-in example robot>")
