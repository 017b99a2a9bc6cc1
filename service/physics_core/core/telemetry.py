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


def launch_values(launch: Any, flight_time_s: float | None) -> list[TelemetryValue]:
    """The ``Launch/*`` topics of one frame from its ``LaunchState`` (``MissRadiusMeters`` only
    with a flight time): one list for the daemon and for replay, so a replay's launch topics are
    the daemon's."""
    pose = launch.pose
    velocity = launch.field_velocity
    values = [
        TelemetryValue("Launch/Pose", "struct:Pose2d", (pose[0], pose[1], pose[2])),
        TelemetryValue("Launch/Velocity", "struct:Translation2d", (velocity[0], velocity[1])),
        TelemetryValue("Launch/DelaySeconds", "double", launch.release_delay_s, "s"),
        TelemetryValue("Launch/Confidence", "double", launch.quality.confidence),
    ]
    if flight_time_s is not None:
        values.append(TelemetryValue("Launch/MissRadiusMeters", "double", launch.miss_radius_m(flight_time_s), "m"))
    return values
