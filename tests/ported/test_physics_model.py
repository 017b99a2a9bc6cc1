"""PhysicsModelTest's one unported check: a DrivetrainModel needs a RobotModel."""

from __future__ import annotations

import pytest

from physics_core.models.robot import DrivetrainModel


def test_a_drivetrain_model_without_a_robot_model_is_rejected():
    with pytest.raises(ValueError, match="DrivetrainModel.robot: a RobotModel is required"):
        DrivetrainModel(None)  # type: ignore[arg-type]
