"""What a config builds: the core, the sample assembler and the frame extensions, the same for
the daemon, replay and check-config.

One place decides which optional inputs a config says the robot sends (so health names the
absent ones) and which the assembler accepts, so a recording replays through exactly the seam the
daemon ran.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

from physics_core.adapters.assembly import SampleAssembler
from physics_core.config import PhysicsConfig
from physics_core.core.physics_core import PhysicsCore
from physics_core.extensions import PARTS, InputTopic, UnavailablePart

__all__ = [
    "EXTENSION_FACTORIES",
    "LoadedParts",
    "build_assembler",
    "build_core",
    "build_extensions",
    "expected_inputs",
    "extension_input_topics",
    "load_parts",
    "optional_input_keys",
]


class _WiringLog:
    """The wiring's structlog logger, made on first use: a replay logs nothing here and need not
    import structlog."""

    def __getattr__(self, name: str):
        import structlog

        return getattr(structlog.get_logger(component="wiring"), name)


log = _WiringLog()

#: The function names a part's module (extensions.PARTS) may expose: ``f(config) -> list[FrameExtension]``.
EXTENSION_FACTORIES = ("extensions_from_config", "build_extensions", "from_config")


_OPTIONAL_KEYS = ("module_states", "acceleration", "yaw_rate", "battery_voltage", "total_current")


def _sends(config: PhysicsConfig, key: str) -> bool:
    if key == "module_states" and config.module_state_topics:
        return True  # per-module topics stand in for the array topic
    return bool(config.input_topic(key))


def optional_input_keys(config: PhysicsConfig) -> list[str]:
    """The optional core inputs (assembler keys) this config subscribes to."""
    return [key for key in _OPTIONAL_KEYS if _sends(config, key)]


def expected_inputs(config: PhysicsConfig) -> frozenset[str]:
    """The optional core inputs, by health's names, that this config says the robot sends."""
    names = set()
    if _sends(config, "module_states"):
        names.add("module states")
    if _sends(config, "acceleration"):
        names.add("accelerometer")
    if _sends(config, "yaw_rate"):
        names.add("yaw rate")
    if config.vision:
        names.add("vision")
    return frozenset(names)


def build_core(config: PhysicsConfig, expected: frozenset[str] | None = None) -> PhysicsCore:
    """The core a config describes; ``expected`` overrides the inputs health expects."""
    return PhysicsCore(
        config.robot_model(),
        module_positions_m=config.drivetrain.module_positions_m,
        profile=config.core.profile,
        release_delay_s=config.robot.release_delay_s,
        pose_outlier_gate_m=config.core.pose_outlier_gate_m,
        expected_inputs=expected_inputs(config) if expected is None else expected,
    )


def build_assembler(
    config: PhysicsConfig, extension_inputs: dict[str, str] | None = None, *, max_pending: int | None = None
) -> SampleAssembler:
    """The assembler a config describes. ``max_pending`` bounds the events held for a loop not yet
    complete (the daemon's default protects a live service; a replay of a recording without the
    daemon's batch markers passes one that holds every event)."""
    options = {} if max_pending is None else {"max_pending": max_pending}
    return SampleAssembler(
        module_count=len(config.drivetrain.module_positions_m),
        cameras={camera.name: camera.std_dev_m for camera in config.vision},
        optional_keys=optional_input_keys(config),
        extension_inputs=extension_inputs or {},
        hold_s=config.service.stale_after_s,
        **options,
    )


@dataclass
class LoadedParts:
    """The frame extensions a config's parts built, and the parts it asks for that cannot load."""

    extensions: list = field(default_factory=list)
    #: the names of the parts that loaded, in order
    loaded: list[str] = field(default_factory=list)
    unavailable: list[UnavailablePart] = field(default_factory=list)


def load_parts(config: PhysicsConfig, logger=None, parts=PARTS) -> LoadedParts:
    """Import and build every part ``config`` asks for (a part it does not ask for is not even
    imported). A module that cannot load is logged as an ``error`` naming the part, the reason and
    the fix, and returned in ``unavailable`` for health to name; it never stops the others."""
    loaded = LoadedParts()
    for part in parts:
        if not part.asked_for(config):
            continue
        try:
            module = importlib.import_module(part.module)
        except Exception as error:  # ImportError, or OSError from a library loaded by ctypes
            from physics_core.tools.platform_check import explain_import_failure

            short, fix = explain_import_failure(error)
            missing = UnavailablePart(part, f"{type(error).__name__}: {error}", short, fix)
        else:
            factory = next((getattr(module, n) for n in EXTENSION_FACTORIES if hasattr(module, n)), None)
            if factory is not None:
                loaded.extensions.extend(factory(config) or ())
                loaded.loaded.append(part.name)
                continue
            missing = UnavailablePart(part, f"{part.module} defines none of {', '.join(EXTENSION_FACTORIES)}",
                                      "no extension factory", "reinstall Physics Core")
        loaded.unavailable.append(missing)
        if logger is not None:
            logger.error("part_unavailable", part=part.name, module=part.module, reason=missing.reason,
                         fix=missing.fix, asked_for_by=part.because,
                         detail=f"runs without the {part.name}; Health/DegradedInputs names it")
    return loaded


def build_extensions(config, logger=None) -> list:
    """The frame extensions this config asks for (replay, tests, the bench); a part that cannot
    load is logged as an error (``load_parts``), never a crash."""
    return load_parts(config, logger or log).extensions


def extension_input_topics(extensions, logger=None) -> list[InputTopic]:
    """The extra input topics the extensions read, one per key (the first declaration wins; a key
    declared again with another NT type is logged and ignored)."""
    logger = logger or log
    types: dict[str, str] = {}
    topics: list[InputTopic] = []
    for extension in extensions:
        for topic in extension.input_topics():
            known = types.get(topic.key)
            if known is None:
                types[topic.key] = topic.nt_type
                topics.append(topic)
            elif known != topic.nt_type:
                logger.warning("extension_input_clash", extension=extension.name, key=topic.key,
                               reason=f"declared as {topic.nt_type} here and {known} elsewhere")
    return topics
