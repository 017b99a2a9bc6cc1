"""NT wire decoding: a raw NT / .wpilog value plus its type string -> one ``InputEvent``.

The daemon's ``NtInputs`` and the recording reader both decode through ``decode_wire``, so live
and replay see the same events. Structs go through ``adapters/structs.py`` (a wrong size or a
non-finite field becomes ``Invalid`` with its reason); a Limelight ``botpose`` array becomes a
pose stamped with its capture time (value time - latency ms at [6]; tag count 0 at [7] is "no
pose", so no event).
"""

from __future__ import annotations

import math
from typing import Any

from physics_core.adapters import structs
from physics_core.adapters.events import InputEvent, Invalid, finite, show
from physics_core.core.types import Pose2, Vector2

__all__ = ["LIMELIGHT_TYPES", "WIRE_TYPES", "decode_wire", "wire_types"]

#: key -> the NT type strings accepted for it.
WIRE_TYPES: dict[str, tuple[str, ...]] = {
    "pose": ("struct:Pose2d",),
    "chassis_speeds": ("struct:ChassisSpeeds",),
    "module_states": ("struct:SwerveModuleState[]",),
    "acceleration": ("struct:Translation2d", "double[]"),
    "yaw_rate": ("double", "float"),
    "battery_voltage": ("double", "float"),
    "total_current": ("double", "float"),
}
LIMELIGHT_TYPES = ("double[]",)
_NUMERIC_TYPES = ("double", "float", "int")


def wire_types(key: str, *, camera_kind: str = "pose2d", extension_type: str | None = None) -> tuple[str, ...]:
    """The NT type strings an input accepts."""
    if key.startswith("vision:"):
        return LIMELIGHT_TYPES if camera_kind == "limelight" else ("struct:Pose2d",)
    if key in WIRE_TYPES:
        return WIRE_TYPES[key]
    if extension_type in _NUMERIC_TYPES:
        return _NUMERIC_TYPES
    return (extension_type,) if extension_type else ()


def decode_wire(
    key: str,
    timestamp_s: float,
    type_string: str,
    payload: Any,
    *,
    camera_kind: str = "pose2d",
    extension_type: str | None = None,
) -> InputEvent | None:
    """A raw NT / wpilog value as an event: structs decoded, Limelight arrays unpacked, the wrong
    type or size as ``Invalid``. None for a Limelight frame that saw no tag (no pose, not bad)."""
    accepted = wire_types(key, camera_kind=camera_kind, extension_type=extension_type)
    if type_string not in accepted:
        return InputEvent(
            key, timestamp_s, Invalid(f"wrong NT type: expected {' or '.join(accepted)}, got {type_string}", "wrong type")
        )
    try:
        if type_string.startswith("struct:"):
            if not isinstance(payload, (bytes, bytearray, memoryview)):
                # a value queued under the topic's previous type (or a huge int: bytes(n) allocates n)
                return InputEvent(key, timestamp_s, Invalid(
                    f"{type_string}: expected raw bytes, got {type(payload).__name__} {show(payload)}"))
            # (a Translation2d decodes as the Vector2 an acceleration is)
            return InputEvent(key, timestamp_s, structs.DECODERS[type_string](bytes(payload)))
        if key.startswith("vision:") and camera_kind == "limelight":
            return _limelight_event(key, timestamp_s, list(payload))
        if key == "acceleration":  # double[] of 2
            values = list(payload)
            if len(values) != 2:
                return InputEvent(key, timestamp_s, Invalid(f"expected double[] of 2, got {len(values)} values"))
            return InputEvent(key, timestamp_s, Vector2(*values))
        if isinstance(payload, (list, tuple)):
            return InputEvent(key, timestamp_s, tuple(payload))
        return InputEvent(key, timestamp_s, payload)
    except structs.StructDecodeError as error:
        return InputEvent(key, timestamp_s, Invalid(str(error)))
    except (TypeError, ValueError, KeyError) as error:
        # a payload whose shape does not fit its type string (not iterable, wrong arity ...)
        return InputEvent(key, timestamp_s, Invalid(
            f"{type_string}: cannot read {show(payload)} ({type(error).__name__}: {error})"))


def _limelight_event(key: str, timestamp_s: float, values: list[Any]) -> InputEvent | None:
    """The one Limelight rule: the pose of a botpose array received at ``timestamp_s``, stamped
    with its capture time, or ``Invalid``; None for a frame that saw no tag."""
    if len(values) < 8:
        return InputEvent(key, timestamp_s, Invalid(f"Limelight botpose: expected at least 8 values, got {len(values)}"))
    if not finite(*values[:8]):
        return InputEvent(key, timestamp_s, Invalid("Limelight botpose: holds a non-finite value"))
    if values[7] <= 0:
        return None  # no tag in view: no pose this frame
    latency_s = values[6] / 1000.0
    if latency_s < 0:
        return InputEvent(key, timestamp_s, Invalid(f"Limelight botpose: negative latency {values[6]} ms"))
    pose = Pose2(float(values[0]), float(values[1]), math.radians(values[5]))
    return InputEvent(key, timestamp_s - latency_s, pose)
