"""Fixtures for the core tests; the builders live in ``corekit``."""

import pytest

from corekit import RobotModel


@pytest.fixture
def core_robot() -> RobotModel:
    """PhysicsCoreTest: 60 kg, 0.7 x 0.7 m, CoM 0.2 m, mu 1."""
    return RobotModel(mass_kg=60.0, track_width_m=0.7, wheelbase_m=0.7, com_height_m=0.2,
                      friction_coefficient=1.0)


@pytest.fixture
def integration_robot() -> RobotModel:
    """PhysicsIntegrationTest: 60 kg, 0.8 x 0.8 m, CoM 0.25 m, mu 1."""
    return RobotModel(mass_kg=60.0, track_width_m=0.8, wheelbase_m=0.8, com_height_m=0.25,
                      friction_coefficient=1.0)
