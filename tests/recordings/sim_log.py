"""Write a DataLogManager-style .wpilog of a seeded simulated drive, for reader and replay tests."""

from __future__ import annotations

from pathlib import Path

from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder, seconds_to_us
from physics_core.config import default_config
from physics_core.simulation.robot import REALISTIC_SENSORS, SimulatedRobot


def write_sim_log(path: Path, prefix: str = "NT:", loops: int = 150, seed: int = 7) -> Path:
    """A drive with a slip and a hit, every input on its default topic under ``prefix``."""
    config = default_config()
    sim = SimulatedRobot(config.robot_model(), config.drivetrain.module_positions_m, seed=seed,
                         sensors=REALISTIC_SENSORS)
    with WpilogRecorder(path) as log:
        for i in range(loops):
            sim.command(2.5 if i < 60 else 4.0, 0.3, 0.2)
            if i == 60:
                sim.set_friction_scale(0.3)
            if i == 90:
                sim.set_friction_scale(1.0)
            if 110 <= i < 116:
                sim.apply_push(0.0, -18.0)
            sim.step()
            s = sim.sample()
            t = seconds_to_us(s.timestamp_s + 10.0)
            log.append_struct(f"{prefix}/Catalyst/Swerve/Pose", t, "struct:Pose2d", s.pose)
            log.append_struct(f"{prefix}/Catalyst/Swerve/ChassisSpeeds", t + 150, "struct:ChassisSpeeds", s.robot_speeds)
            log.append_struct(f"{prefix}/Catalyst/Swerve/ModuleStates", t + 300, "struct:SwerveModuleState[]",
                              s.module_states)
            log.append_struct(f"{prefix}/Catalyst/IMU/Acceleration", t + 900, "struct:Translation2d",
                              s.robot_acceleration_mps2)
            log.append_double(f"{prefix}/Catalyst/IMU/YawRate", t + 950, s.yaw_rate_rad_per_s)
            if i % 5 == 0:
                log.append_struct(f"{prefix}/Catalyst/Vision/front/Pose", t - 30_000, "struct:Pose2d",
                                  sim.true_pose)
    return path
