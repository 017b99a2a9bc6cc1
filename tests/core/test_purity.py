"""The core is pure: importing and running it loads no NetworkTables, wpimath, structlog or adapter."""

import subprocess
import sys

CODE = """
import sys
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ORIGIN, ChassisSpeeds, PhysicsSample
from physics_core.models.robot import RobotModel
core = PhysicsCore(RobotModel(mass_kg=50.0), ((0.3, 0.3), (0.3, -0.3), (-0.3, 0.3), (-0.3, -0.3)))
core.update(PhysicsSample(0.0, ORIGIN, ChassisSpeeds(1.0, 0.0, 0.0)))
core.telemetry(); core.health(0.0); core.predict_launch_state()
bad = sorted(m for m in sys.modules if m.split(".")[0] in ("ntcore", "wpimath", "wpiutil", "structlog",
             "pinocchio") or m.startswith("physics_core.adapters") or m.startswith("physics_core.tools"))
print(",".join(bad))
"""


def test_the_core_imports_no_adapter_and_no_robot_library():
    out = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
