"""The ADVANCED filter's arithmetic against a textbook EKF, and what it learns from a simulated robot."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from physics_core.core.advanced import DEWEIGHT_POWER, NIS_GATE_2DOF, AdvancedStateEstimator, FilterTuning
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, Pose2, Vector2
from physics_core.models.robot import RobotModel
from physics_core.simulation.robot import SensorModel, SimulatedRobot, WheelModel

MODULES = ((0.37, 0.37), (0.37, -0.37), (-0.37, 0.37), (-0.37, -0.37))
ROBOT = RobotModel(54.4, 0.74, 0.74, 0.0508, 0.20, 0.9)


def _random_filter(rng: np.random.Generator) -> AdvancedStateEstimator:
    # No warm-up: a warming filter learns neither bias nor scale (tested in test_warmup.py).
    est = AdvancedStateEstimator(FilterTuning(warmup_readings=0))
    a = rng.normal(size=(5, 5)) * 0.05
    p = a @ a.T + np.diag([0.01, 0.01, 0.02, 0.02, 0.002])
    est._p[:] = p
    est._x[:] = [1.5, -0.7, 0.05, -0.03, 1.02]
    return est


def _numpy_predict(x, p, dt, accel_robot, heading, tuning):
    c, s = math.cos(heading), math.sin(heading)
    rot = np.array([[c, -s], [s, c]])
    u = np.asarray(accel_robot) - x[2:4]
    a_field = rot @ u
    x = x.copy()
    x[0:2] += a_field * dt
    f = np.eye(5)
    f[0:2, 2:4] = -rot * dt
    q = np.zeros((5, 5))
    q_v = (tuning.accel_noise_mps2 ** 2 + (tuning.accel_scale_error * np.linalg.norm(a_field)) ** 2) * dt * dt
    q[0, 0] = q[1, 1] = q_v
    q[2, 2] = q[3, 3] = tuning.bias_walk_mps2_per_sqrt_s ** 2 * dt
    q[4, 4] = tuning.scale_walk_per_sqrt_s ** 2 * dt
    return x, f @ p @ f.T + q, a_field


def _numpy_wheel_update(x, p, z, r, r_slip):
    """The textbook EKF step in Joseph form; a gated reading only corrects the velocity (Schmidt)."""
    h = np.array([[x[4], 0, 0, 0, x[0]], [0, x[4], 0, 0, x[1]]])
    nu = np.asarray(z) - x[4] * x[0:2]
    nis = float(nu @ np.linalg.solve(h @ p @ h.T + r * np.eye(2), nu))
    factor = (nis / NIS_GATE_2DOF) ** DEWEIGHT_POWER if nis > NIS_GATE_2DOF else 1.0
    s = (h @ p @ h.T + (r + r_slip) * np.eye(2)) * factor
    k = p @ h.T @ np.linalg.inv(s)
    if factor > 1.0:
        k[2:, :] = 0.0
    r_eff = s - h @ p @ h.T
    i_kh = np.eye(5) - k @ h
    return x + k @ nu, i_kh @ p @ i_kh.T + k @ r_eff @ k.T, nis


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("wheel_offset", [0.01, 0.6])
def test_the_written_out_predict_and_update_equal_a_numpy_ekf(seed, wheel_offset):
    rng = np.random.default_rng(seed)
    est = _random_filter(rng)
    x0 = np.array(est._x)
    p0 = np.array(est._p).reshape(5, 5)
    dt, heading, accel = 0.02, rng.uniform(-3, 3), rng.normal(size=2) * 3.0
    x1, p1, a_field = _numpy_predict(x0, p0, dt, accel, heading, est.tuning)
    c, s = math.cos(heading), math.sin(heading)
    u = accel - x0[2:4]
    est._predict(dt, c * u[0] - s * u[1], s * u[0] + c * u[1], c, s)
    assert np.allclose(est._x, x1, atol=1e-12)
    assert np.allclose(np.array(est._p).reshape(5, 5), p1, atol=1e-12)

    z = x1[4] * x1[0:2] + wheel_offset
    x2, p2, nis = _numpy_wheel_update(x1, p1, z, 0.002, 0.3)
    got_nis, factor = est._wheel_update(float(z[0]), float(z[1]), 0.002, 0.3)
    assert got_nis == pytest.approx(nis, rel=1e-9)
    assert (factor > 1.0) == (nis > NIS_GATE_2DOF)
    assert np.allclose(est._x, x2, atol=1e-10)
    assert np.allclose(np.array(est._p).reshape(5, 5), p2, atol=1e-10)


def _drive(sim: SimulatedRobot, core: PhysicsCore, speeds, loops_each: int) -> None:
    for speed in speeds:
        sim.command(speed)
        for _ in range(loops_each):
            sim.step()
            core.update(sim.sample())


def test_a_wrong_wheel_radius_is_learned_and_reported_not_hidden():
    sensors = SensorModel(wheel_radius_error=1.06, accelerometer_noise_mps2=0.25, module_speed_noise_mps=0.015)
    sim = SimulatedRobot(ROBOT, MODULES, seed=3, sensors=sensors)
    core = PhysicsCore(ROBOT, module_positions_m=MODULES, profile="ADVANCED")
    # Gentle speed ramps (2.5 m/s^2, within traction): the scale is learned from clean grip only.
    ramp = [0.05 * i for i in range(70)]
    _drive(sim, core, (ramp + ramp[::-1]) * 3 + ramp, 1)
    estimator = core._estimator
    assert estimator.wheel_scale == pytest.approx(1.06, abs=0.015)
    assert re.search(r"^healthy \(ADVANCED, wheels read [567]% fast\)$", core.health(sim.timestamp_s).describe())
    # The published velocity stays in the pose's (wheel) units, so the error is still there to see.
    assert core.state().speed_mps / sim.true_speed_mps == pytest.approx(1.06, abs=0.02)
    assert core.sensor_disagreement_mps > 0.06


def test_the_accelerometer_bias_is_learned_while_the_wheels_grip():
    sensors = SensorModel(accelerometer_bias_mps2=(0.3, -0.2), accelerometer_noise_mps2=0.25)
    sim = SimulatedRobot(ROBOT, MODULES, seed=5, sensors=sensors)
    core = PhysicsCore(ROBOT, module_positions_m=MODULES, profile="ADVANCED")
    _drive(sim, core, (1.5, 2.5, 1.0), 100)
    bias = core._estimator.accelerometer_bias_mps2
    assert bias[0] == pytest.approx(0.3, abs=0.08)
    assert bias[1] == pytest.approx(-0.2, abs=0.08)


def _slip_rms_error(profile: str, wheel_model: WheelModel) -> float:
    """Scenario 1's manoeuvre (seed 11, a noisy IMU): RMS fused-velocity error over the slip."""
    sim = SimulatedRobot(ROBOT, MODULES, seed=11, sensors=SensorModel(accelerometer_noise_mps2=0.25),
                         wheel_model=wheel_model)
    core = PhysicsCore(ROBOT, module_positions_m=MODULES, profile=profile)
    _drive(sim, core, (2.0,), 40)
    sim.set_friction_scale(0.25)
    sim.command(4.5)
    total = 0.0
    for _ in range(30):
        sim.step()
        core.update(sim.sample())
        total += (core.state().field_velocity.vx_mps - sim.true_velocity_mps.x) ** 2
    return math.sqrt(total / 30)


def test_a_lasting_velocity_mismatch_keeps_being_noticed_on_velocity_controlled_wheels():
    # The wheels reach 4.5 m/s in a few loops and hold it while the chassis is held back:
    # BALANCED trusts them again (no acceleration mismatch left); ADVANCED keeps ignoring them.
    assert _slip_rms_error("BALANCED", WheelModel.VELOCITY_CONTROLLED) > 1.0
    assert _slip_rms_error("ADVANCED", WheelModel.VELOCITY_CONTROLLED) < 0.15


def test_slipping_wheels_teach_the_bias_and_scale_nothing():
    # A launch on velocity-controlled wheels from a first sample that is already slipping: the
    # wheels are wrong for a quarter of a second. Before the Schmidt update the filter explained
    # that as a 20 % wheel scale and a 0.3 m/s^2 bias.
    sim = SimulatedRobot(ROBOT, MODULES, seed=11, sensors=SensorModel(accelerometer_noise_mps2=0.25),
                         wheel_model=WheelModel.VELOCITY_CONTROLLED)
    core = PhysicsCore(ROBOT, module_positions_m=MODULES, profile="ADVANCED")
    _drive(sim, core, (2.0,), 40)
    estimator = core._estimator
    assert estimator.wheel_scale == pytest.approx(1.0, abs=0.02)
    assert abs(estimator.accelerometer_bias_mps2[0]) < 0.05
    assert "wheels read" not in core.health(sim.timestamp_s).describe()


def test_a_nan_distrust_counts_as_full_distrust_and_nothing_goes_non_finite():
    est = AdvancedStateEstimator()
    for i in range(30):
        state = est.update(i * 0.02, Pose2(0, 0, 0.1), ChassisSpeeds(2.0 + (3.0 if i > 10 else 0), 0, 0),
                           Vector2(0.1, 0.0), 0.0, math.nan if i % 2 else 0.0)
        assert all(math.isfinite(v) for v in (*state.field_velocity, *state.field_acceleration_mps2))
        assert math.isfinite(state.quality.confidence) and math.isfinite(state.quality.velocity_std_mps)


def test_tuning_refuses_a_bad_figure_in_one_line():
    with pytest.raises(ValueError, match=r"^FilterTuning.wheel_noise_mps: must be a positive finite number, got -1$"):
        FilterTuning(wheel_noise_mps=-1)
    with pytest.raises(ValueError, match=r"FilterTuning.wheel_lag_s: must be a finite number >= 0, got nan"):
        FilterTuning(wheel_lag_s=math.nan)
