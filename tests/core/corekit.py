"""Robots and sample builders shared by the core tests (the reference tests' set-ups).

Imported as ``corekit`` (pytest puts this directory on ``sys.path``; there is no package)."""

from __future__ import annotations

from physics_core.core.types import ORIGIN, ChassisSpeeds, ModuleState, PhysicsSample, Pose2, Vector2
from physics_core.models.robot import RobotModel

#: Square swerve, FL FR BL BR, as in PhysicsCoreTest and the spec's acceptance seeds.
SQUARE_035 = ((0.35, 0.35), (0.35, -0.35), (-0.35, 0.35), (-0.35, -0.35))
SQUARE_040 = ((0.4, 0.4), (0.4, -0.4), (-0.4, 0.4), (-0.4, -0.4))


def core_robot() -> RobotModel:
    """PhysicsCoreTest: 60 kg, 0.7 x 0.7 m, CoM 0.2 m, mu 1."""
    return RobotModel(mass_kg=60.0, track_width_m=0.7, wheelbase_m=0.7, com_height_m=0.2,
                      friction_coefficient=1.0)


def rolling(vx: float, vy: float = 0.0, count: int = 4) -> tuple[ModuleState, ...]:
    """Module states that agree with a pure translation (vx, vy)."""
    import math

    speed = math.hypot(vx, vy)
    angle = math.atan2(vy, vx) if speed > 0 else 0.0
    return tuple(ModuleState(speed, angle) for _ in range(count))


def sample(
    t: float,
    vx: float = 0.0,
    vy: float = 0.0,
    omega: float = 0.0,
    *,
    pose: Pose2 = ORIGIN,
    modules: tuple[ModuleState, ...] | None | str = "rolling",
    accel: tuple[float, float] | None = (0.0, 0.0),
    yaw: float | None = 0.0,
) -> PhysicsSample:
    """A sample with consistent module states unless told otherwise (``modules=None`` for none)."""
    if modules == "rolling":
        modules = rolling(vx, vy)
    return PhysicsSample(
        t,
        pose,
        ChassisSpeeds(vx, vy, omega),
        modules,  # type: ignore[arg-type]
        None if accel is None else Vector2(*accel),
        yaw,
    )
