"""What a config builds: the core and the sample assembler, the same for the daemon and replay.

One place decides which optional inputs a config says the robot sends (so health names the
absent ones) and which the assembler accepts, so a recording replays through exactly the seam the
daemon ran.
"""

from __future__ import annotations

from physics_core.adapters.assembly import SampleAssembler
from physics_core.config import PhysicsConfig
from physics_core.core.physics_core import PhysicsCore

__all__ = ["build_assembler", "build_core", "expected_inputs", "optional_input_keys"]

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
