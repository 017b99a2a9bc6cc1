"""The small interfaces planning code needs from models it does not own."""

from __future__ import annotations

from typing import Protocol, Sequence

from physics_core.core.types import PhysicalRobotState, PhysicsAnalysis
from physics_core.models.robot import DrivetrainModel


class StabilityLike(Protocol):
    """What planning reads from a stability model (``physics_core.models.stability.StabilityModel``).

    Accelerations and directions are robot frame, m/s^2, as ``(x, y)``.
    """

    def worst_case_acceleration_mps2(self) -> float: ...

    def max_acceleration_mps2(self, direction: Sequence[float] | None) -> float: ...

    def tip_margin_m(self, acceleration_mps2: Sequence[float] | None = None) -> float: ...


class PhysicsSource(Protocol):
    """What the constraints read from a running core (``PhysicsCore``)."""

    def state(self) -> PhysicalRobotState: ...

    def analyze(self) -> PhysicsAnalysis: ...

    def drivetrain_model(self) -> DrivetrainModel: ...
