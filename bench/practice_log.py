"""Seeded AdvantageKit-format logs of a swerve drive driven as a team drives it, for tests and benches.

The log is written with our own DataLog writer under AdvantageKit's names: per module
``/Drive/Module<i>/DriveAppliedVolts``, ``DriveVelocityRadPerSec``, ``DrivePositionRad``,
``DriveCurrentAmps``, and the turn motor's ``TurnAppliedVolts``, ``TurnVelocityRadPerSec``,
``TurnCurrentAmps`` and ``TurnPosition`` (``struct:Rotation2d``); ``/DriverStation/Enabled`` and
``/SystemStats/BatteryVoltage`` every 20 ms loop, as AdvantageKit logs its inputs.

The driving is closed loop: each module's drive motor follows a wheel-speed reference (a chassis
speed and a turn rate, each moving to a new target under an acceleration limit: trapezoidal
profiles) with the feedforward the team tuned on the simulation plus proportional feedback. The
robot rests now and then while enabled, and is disabled between stints. The plant is each drive
motor's ``V = kS sgn v + kV v + kA a`` (wheel radians), integrated over four sub-steps a loop
with friction that sticks at rest, apart from ``physics_core.mismatch.simulate``.

``python bench/practice_log.py OUT_DIR [--minutes M]`` writes ``sim.wpilog`` and ``real.wpilog``.
"""

from __future__ import annotations

import argparse
import math
import struct
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder

MODULES = 4
LOOP_S = 0.02
SUBSTEPS = 4
MAX_WHEEL_RAD_PER_S = 80.0  # about 4 m/s on a 2 in wheel radius
WHEEL_ACCEL_RAD_PER_S2 = 120.0
TURN_RADIUS_WHEEL = 15.0  # wheel rad/s of module speed per rad/s of chassis turn rate


@dataclass(frozen=True)
class DrivePlant:
    """One drive motor seen at the wheel: volts = kS sgn(v) + kV v + kA a, v in rad/s."""

    kS: float = 0.1
    kV: float = 0.125
    kA: float = 0.01
    motor_ohm: float = 0.03
    gain: float = 1.0  # measured / true velocity: a worn wheel's encoder conversion, say


SIM_MODULE = DrivePlant()


def enabled_plan(duration_s: float, rng: np.random.Generator, match: bool = False) -> list[tuple[float, float]]:
    """Enabled stretches ``(start_s, end_s)``: a match's auto and teleop, or a practice day's stints."""
    if match:
        return [(3.0, 18.0), (21.0, min(duration_s - 1.0, 156.0))]
    plan, t = [], 5.0
    while t < duration_s - 30.0:
        length = float(rng.uniform(60.0, 180.0))
        end = min(t + length, duration_s - 5.0)
        plan.append((t, end))
        t = end + float(rng.uniform(15.0, 60.0))
    return plan


def _slew(targets: np.ndarray, limit: float, dt: float) -> np.ndarray:
    out = np.empty_like(targets)
    value = 0.0
    step = limit * dt
    for k, target in enumerate(targets.tolist()):
        value += min(step, max(-step, target - value))
        out[k] = value
    return out


def references(t_s: np.ndarray, enabled: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Wheel-speed references (rows x modules, rad/s) and their accelerations, zero while disabled."""
    n = t_s.size
    speed_target = np.zeros(n)
    turn_target = np.zeros(n)
    k = 0
    while k < n:
        hold = int(rng.uniform(0.6, 3.5) / LOOP_S)
        if rng.random() < 0.2:
            speed, turn = 0.0, 0.0  # the driver lets go: a rest
            hold = int(rng.uniform(1.5, 4.0) / LOOP_S)
        else:
            speed = float(rng.uniform(-1.0, 1.0)) * MAX_WHEEL_RAD_PER_S
            turn = float(rng.uniform(-1.0, 1.0)) * 1.5 if rng.random() < 0.5 else 0.0
        speed_target[k : k + hold] = speed
        turn_target[k : k + hold] = turn
        k += hold
    speed_target[~enabled] = 0.0
    turn_target[~enabled] = 0.0
    speed = _slew(speed_target, WHEEL_ACCEL_RAD_PER_S2, LOOP_S)
    turn = _slew(turn_target, 3.0, LOOP_S)
    sides = np.array([1.0, -1.0, 1.0, -1.0])
    v_ref = speed[:, None] + TURN_RADIUS_WHEEL * turn[:, None] * sides[None, :]
    v_ref = np.clip(v_ref, -MAX_WHEEL_RAD_PER_S, MAX_WHEEL_RAD_PER_S)
    a_ref = np.gradient(v_ref, LOOP_S, axis=0)
    return v_ref, a_ref


def advance_loop(v: float, x: float, drive_v: float, ks_v: float, kv: float, decay: float, h_s: float
                 ) -> tuple[float, float]:
    """One 20 ms loop of a motor with Coulomb friction held at ``drive_v`` volts, in ``SUBSTEPS``
    exact first-order steps of ``h_s`` (``decay = exp(-h_s kV / kA)``): velocity and position after
    it. Friction holds a stopped motor whose drive is within ``ks_v`` and stops one that reverses."""
    for _ in range(SUBSTEPS):
        if v == 0.0 and abs(drive_v) <= ks_v:
            continue
        direction = math.copysign(1.0, v) if v != 0.0 else math.copysign(1.0, drive_v)
        target = (drive_v - ks_v * direction) / kv
        v_new = target + (v - target) * decay
        if v != 0.0 and v_new * v < 0.0:
            v_new = 0.0
        x += 0.5 * (v + v_new) * h_s
        v = v_new
    return v, x


def drive(
    plants: list[DrivePlant],
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    enabled: np.ndarray,
    rng: np.random.Generator,
    velocity_noise: float,
    kp: float = 0.08,
    feedforward: DrivePlant = SIM_MODULE,
) -> dict[str, np.ndarray]:
    """Run each module's velocity loop against its plant; one row per 20 ms loop."""
    n = v_ref.shape[0]
    volts = np.zeros((n, MODULES))
    meas = np.zeros((n, MODULES))
    pos = np.zeros((n, MODULES))
    amps = np.zeros((n, MODULES))
    h = LOOP_S / SUBSTEPS
    for m, plant in enumerate(plants):
        decay = math.exp(-h * plant.kV / plant.kA)
        v = 0.0
        x = 0.0
        v_meas = 0.0
        ks, kv = plant.kS, plant.kV
        vr_col, ar_col = v_ref[:, m].tolist(), a_ref[:, m].tolist()
        on = enabled.tolist()
        noise = (velocity_noise * rng.standard_normal(n)).tolist()
        for k in range(n):
            vr = vr_col[k]
            if on[k]:
                ff = feedforward.kS * (math.copysign(1.0, vr) if abs(vr) > 1e-3 else 0.0)
                u = ff + feedforward.kV * vr + feedforward.kA * ar_col[k] + kp * (vr - v_meas)
                u = max(-12.0, min(12.0, u))
            else:
                u = 0.0
            volts[k, m] = u
            meas[k, m] = v_meas
            pos[k, m] = plant.gain * x
            amps[k, m] = (u - kv * v) / plant.motor_ohm  # stator current over the loop's start
            v, x = advance_loop(v, x, u, ks, kv, decay, h)
            v_meas = plant.gain * v + noise[k]
    return {"volts": volts, "velocity": meas, "position": pos, "current": amps}


def write_log(
    path: Path, t_s: np.ndarray, enabled: np.ndarray, run: dict[str, np.ndarray], rng: np.random.Generator
) -> Path:
    """The AdvantageKit-named log of one run (turn motors hold small steering moves)."""
    n = t_s.size
    steer = np.cumsum(rng.normal(0.0, 0.01, size=(n, MODULES)), axis=0) * enabled[:, None]
    steer_rate = np.gradient(steer, LOOP_S, axis=0)
    with WpilogRecorder(path, extra_header="physics-core practice_log") as log:
        stamps = np.round(t_s * 1e6).astype(np.int64).tolist()
        volts, vel, pos, cur = (run[k].tolist() for k in ("volts", "velocity", "position", "current"))
        on = enabled.tolist()
        steer_l, rate_l = steer.tolist(), steer_rate.tolist()
        total = np.abs(run["current"]).sum(axis=1).tolist()
        for k, t in enumerate(stamps):
            log.append_boolean("/DriverStation/Enabled", t, on[k])
            log.append_double("/SystemStats/BatteryVoltage", t, 12.6 - 0.01 * total[k])
            for m in range(MODULES):
                root = f"/Drive/Module{m}/"
                log.append_double(root + "DriveAppliedVolts", t, volts[k][m])
                log.append_double(root + "DriveVelocityRadPerSec", t, vel[k][m])
                log.append_double(root + "DrivePositionRad", t, pos[k][m])
                log.append_double(root + "DriveCurrentAmps", t, cur[k][m])
                log.append_double(root + "TurnAppliedVolts", t, 2.0 * rate_l[k][m])
                log.append_double(root + "TurnVelocityRadPerSec", t, rate_l[k][m])
                log.append_double(root + "TurnCurrentAmps", t, 5.0 * abs(rate_l[k][m]))
                log.append_struct(root + "TurnPosition", t, "struct:Rotation2d", struct.pack("<d", steer_l[k][m]))
    return path


def swerve_pair(
    folder: Path,
    real_plants: list[DrivePlant],
    duration_s: float = 150.0,
    seed: int = 3,
    match: bool = True,
    sim_noise: float = 0.1,
    real_noise: float = 0.3,
) -> tuple[Path, Path]:
    """``sim.wpilog`` (every module the simulation's plant) and ``real.wpilog`` of the same driving."""
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    t_s = np.arange(int(round(duration_s / LOOP_S))) * LOOP_S
    enabled = np.zeros(t_s.size, dtype=bool)
    for start, end in enabled_plan(duration_s, rng, match):
        enabled[(t_s >= start) & (t_s < end)] = True
    v_ref, a_ref = references(t_s, enabled, rng)
    sim = drive([SIM_MODULE] * MODULES, v_ref, a_ref, enabled, np.random.default_rng(seed + 1), sim_noise)
    real = drive(real_plants, v_ref, a_ref, enabled, np.random.default_rng(seed + 2), real_noise)
    sim_path = write_log(folder / "sim.wpilog", t_s, enabled, sim, np.random.default_rng(seed + 3))
    real_path = write_log(folder / "real.wpilog", t_s, enabled, real, np.random.default_rng(seed + 4))
    return sim_path, real_path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--minutes", type=float, default=2.5)
    parser.add_argument("--friction-module", type=int, default=2, help="module with 0.3 V extra friction")
    args = parser.parse_args(argv)
    plants = [SIM_MODULE] * MODULES
    plants[args.friction_module] = DrivePlant(kS=SIM_MODULE.kS + 0.3)
    sim, real = swerve_pair(args.out, plants, args.minutes * 60.0, match=args.minutes <= 2.6)
    print(f"wrote {sim} and {real}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
