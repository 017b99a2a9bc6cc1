"""One frame of telemetry as data: topic suffix, NT type, value and unit.

The core and the models describe what they would publish; an adapter (NT, a recording) decides
how. Struct values travel as plain tuples in the field order of the WPILib struct
(``Pose2d`` = (x, y, heading), ``Translation2d`` = (x, y), ``Translation3d`` = (x, y, z),
``Pose3d`` = (x, y, z, qw, qx, qy, qz)), so nothing here imports wpimath.
"""

from __future__ import annotations

from typing import Any, NamedTuple

#: The NT4 type strings the service publishes.
NT_TYPES = (
    "double",
    "int",
    "boolean",
    "string",
    "double[]",
    "string[]",
    "struct:Pose2d",
    "struct:Translation2d",
    "struct:Translation3d",
    "struct:Pose3d",
)


class TelemetryValue(NamedTuple):
    """One value for one topic, named relative to the output root (``Quality/Confidence``)."""

    suffix: str
    nt_type: str
    value: Any
    unit: str | None = None
