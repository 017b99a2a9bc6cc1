"""WPILib struct encodings as plain bytes <-> plain tuples, for NT raw topics and .wpilog entries.

Decoding ourselves (rather than trusting a struct subscriber) lets the service reject a value of
the wrong size with a one-line reason instead of crashing or guessing. Layouts are WPILib's:
little-endian float64 fields in declaration order.
"""

from __future__ import annotations

import math
import struct
from typing import Callable

from physics_core.core.types import ChassisSpeeds, ModuleState, Pose2, Vector2


class StructDecodeError(ValueError):
    """Raw bytes that are not a valid value of the struct type they were published under."""


#: type name -> (size in bytes, schema text) for every struct the product reads or writes.
SCHEMAS: dict[str, tuple[int, str]] = {
    "Rotation2d": (8, "double value"),
    "Translation2d": (16, "double x;double y"),
    "Pose2d": (24, "Translation2d translation;Rotation2d rotation"),
    "ChassisSpeeds": (24, "double vx;double vy;double omega"),
    "SwerveModuleState": (16, "double speed;Rotation2d angle"),
    "Translation3d": (24, "double x;double y;double z"),
    "Quaternion": (32, "double w;double x;double y;double z"),
    "Rotation3d": (32, "Quaternion q"),
    "Pose3d": (56, "Translation3d translation;Rotation3d rotation"),
}

#: The nested structs each type needs published alongside it (its schema closure).
SCHEMA_DEPENDENCIES: dict[str, tuple[str, ...]] = {
    "Rotation2d": (),
    "Translation2d": (),
    "Pose2d": ("Translation2d", "Rotation2d"),
    "ChassisSpeeds": (),
    "SwerveModuleState": ("Rotation2d",),
    "Translation3d": (),
    "Quaternion": (),
    "Rotation3d": ("Quaternion",),
    "Pose3d": ("Translation3d", "Quaternion", "Rotation3d"),
}

_PACK2 = struct.Struct("<2d")
_PACK3 = struct.Struct("<3d")
_PACK7 = struct.Struct("<7d")


def _expect_size(data: bytes, size: int, type_name: str) -> None:
    if len(data) != size:
        raise StructDecodeError(
            f"struct:{type_name}: expected {size} bytes, got {len(data)}"
        )


def _finite(values: tuple[float, ...], type_name: str) -> tuple[float, ...]:
    for v in values:
        if not math.isfinite(v):
            raise StructDecodeError(f"struct:{type_name}: holds a non-finite value ({v})")
    return values


def decode_pose2d(data: bytes) -> Pose2:
    _expect_size(data, 24, "Pose2d")
    return Pose2(*_finite(_PACK3.unpack(data), "Pose2d"))


def decode_chassis_speeds(data: bytes) -> ChassisSpeeds:
    _expect_size(data, 24, "ChassisSpeeds")
    return ChassisSpeeds(*_finite(_PACK3.unpack(data), "ChassisSpeeds"))


def decode_translation2d(data: bytes) -> Vector2:
    _expect_size(data, 16, "Translation2d")
    return Vector2(*_finite(_PACK2.unpack(data), "Translation2d"))


def decode_module_states(data: bytes) -> tuple[ModuleState, ...]:
    """A ``SwerveModuleState[]``: a whole number of 16-byte states."""
    if len(data) % 16 != 0:
        raise StructDecodeError(
            f"struct:SwerveModuleState[]: expected a multiple of 16 bytes, got {len(data)}"
        )
    states = []
    for offset in range(0, len(data), 16):
        speed, angle = _finite(_PACK2.unpack_from(data, offset), "SwerveModuleState")
        states.append(ModuleState(speed, angle))
    return tuple(states)


def decode_translation3d(data: bytes) -> tuple[float, float, float]:
    _expect_size(data, 24, "Translation3d")
    return _finite(_PACK3.unpack(data), "Translation3d")  # type: ignore[return-value]


def decode_pose3d(data: bytes) -> tuple[float, float, float, float, float, float, float]:
    """(x, y, z, qw, qx, qy, qz)."""
    _expect_size(data, 56, "Pose3d")
    return _finite(_PACK7.unpack(data), "Pose3d")  # type: ignore[return-value]


def encode_pose2d(pose: tuple[float, float, float]) -> bytes:
    return _PACK3.pack(*pose)


def encode_chassis_speeds(speeds: tuple[float, float, float]) -> bytes:
    return _PACK3.pack(*speeds)


def encode_translation2d(vector: tuple[float, float]) -> bytes:
    return _PACK2.pack(*vector)


def encode_module_states(states) -> bytes:
    return b"".join(_PACK2.pack(s[0], s[1]) for s in states)


def encode_translation3d(vector: tuple[float, float, float]) -> bytes:
    return _PACK3.pack(*vector)


def encode_pose3d(pose: tuple[float, float, float, float, float, float, float]) -> bytes:
    return _PACK7.pack(*pose)


#: NT / wpilog type string -> decoder, for every struct input the product reads.
DECODERS: dict[str, Callable[[bytes], object]] = {
    "struct:Pose2d": decode_pose2d,
    "struct:ChassisSpeeds": decode_chassis_speeds,
    "struct:Translation2d": decode_translation2d,
    "struct:SwerveModuleState[]": decode_module_states,
    "struct:Translation3d": decode_translation3d,
    "struct:Pose3d": decode_pose3d,
}

#: NT / wpilog type string -> encoder, for every struct output the product writes.
ENCODERS: dict[str, Callable[..., bytes]] = {
    "struct:Pose2d": encode_pose2d,
    "struct:ChassisSpeeds": encode_chassis_speeds,
    "struct:Translation2d": encode_translation2d,
    "struct:SwerveModuleState[]": encode_module_states,
    "struct:Translation3d": encode_translation3d,
    "struct:Pose3d": encode_pose3d,
}


def struct_type_name(type_string: str) -> str:
    """``struct:SwerveModuleState[]`` -> ``SwerveModuleState``."""
    name = type_string.removeprefix("struct:")
    return name.removesuffix("[]")


def schema_closure(type_name: str) -> list[tuple[str, str]]:
    """(type name, schema text) for a struct and everything it nests, innermost first."""
    ordered: list[tuple[str, str]] = []
    for dependency in SCHEMA_DEPENDENCIES[type_name]:
        ordered.append((dependency, SCHEMAS[dependency][1]))
    ordered.append((type_name, SCHEMAS[type_name][1]))
    return ordered
