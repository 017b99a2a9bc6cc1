"""Seeded generator of the concealed-effect benchmark for ``physics-core mismatch``.

Each case is a simulation recording (the plant the simulation models) and a "real" recording of the
same run on a plant with one or two effects the simulation left out, concealed: hidden by
closed-loop control (the motion tracks, only the voltage differs), buried in noise, present for a
small fraction of the run, or mixed with a second effect. Controls have nothing missing: the real
run differs from the simulation only by its noise.

The plant here is written apart from ``physics_core.mismatch.simulate`` (10 Heun sub-steps per
row, its own friction, delay, play and limit code) so the benchmark does not grade the analysis
against its own integrator. ``python bench/mismatch_cases.py`` lists the cases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from physics_core.mismatch.simulate import MechanismData

SUBSTEPS = 10


@dataclass(frozen=True)
class Plant:
    """Truth for one plant; effect fields at neutral values are absent."""

    kind: str
    kS: float
    kV: float
    kA: float
    kG: float = 0.0
    offset_rad: float = 0.0
    kD: float = 0.0
    delay_s: float = 0.0
    limit_v: float = math.inf
    sag_ohm: float = 0.0
    motor_ohm: float = 0.05
    backlash: float = 0.0
    accel_limit: float = math.inf
    gain: float = 1.0


@dataclass(frozen=True)
class Case:
    name: str
    kind: str
    concealment: str
    truth: dict[str, dict[str, float]]  # effect -> {key: value}; empty for a control
    sim: MechanismData
    real: MechanismData
    tolerance_note: str = ""
    extra: dict = field(default_factory=dict)


def _gravity(p: Plant, pos_true: float) -> float:
    if p.kG == 0.0:
        return 0.0
    if p.kind == "arm":
        return p.kG * math.cos(pos_true + p.offset_rad)
    return p.kG


def _torque(plant: Plant, u: float, v: float, current: float) -> tuple[float, float]:
    """The torque-producing voltage after sag and limit, and the current it drives.

    The supply sags with the current it delivers and the current depends on the sag: a few
    fixed-point passes solve ``I = (u (1 - R_b |I| / 12) - kV v) / R_m``.
    """
    torque_v = u - plant.kV * v
    for _pass in range(4):
        u_eff = u * (1.0 - plant.sag_ohm * abs(current) / 12.0)
        torque_v = u_eff - plant.kV * v
        if abs(torque_v) > plant.limit_v:
            torque_v = math.copysign(plant.limit_v, torque_v)
        current = torque_v / plant.motor_ohm
        if plant.sag_ohm == 0.0:
            break
    return torque_v, current


def _accel(plant: Plant, u: float, v: float, g: float, direction: float, current: float) -> tuple[float, float]:
    torque_v, current = _torque(plant, u, v, current)
    a = (torque_v - plant.kS * direction - plant.kD * v * abs(v) - g) / plant.kA
    if abs(a) > plant.accel_limit:
        a = math.copysign(plant.accel_limit, a)
    return a, current


def run_plant(
    plant: Plant,
    t_end_s: float,
    dt_s: float,
    command,
    rng: np.random.Generator,
    velocity_noise: float,
    position_noise: float = 0.0,
    x0: float = 0.0,
    substeps: int = SUBSTEPS,
) -> dict[str, np.ndarray]:
    """Run ``command(t, measured_x, measured_v, k) -> volts`` against the plant; record each row.

    ``substeps`` Heun steps per row (a simulation that integrates once per 20 ms row: 1).
    """
    n = int(round(t_end_s / dt_s))
    t = np.arange(n) * dt_s
    volts = np.zeros(n)
    pos = np.zeros(n)
    vel = np.zeros(n)
    cur = np.zeros(n)
    delay_rows = int(round(plant.delay_s / dt_s))
    history: list[float] = []
    x_motor = x0
    x_load = x0
    v = 0.0
    h = dt_s / substeps
    meas_x, meas_v = x0 * plant.gain, 0.0
    for k in range(n):
        # Read the sensors, then command: this row's voltage acts on the interval after the reading,
        # as on a robot loop. The current is the one the command drew over the interval.
        volts_k = float(command(t[k], meas_x, meas_v, k))
        u_cmd = max(-12.0, min(12.0, volts_k))
        volts[k] = u_cmd
        pos[k] = meas_x
        vel[k] = meas_v
        history.append(u_cmd)
        u = history[-1 - delay_rows] if len(history) > delay_rows else 0.0
        load_before = x_load
        current = 0.0
        for _ in range(substeps):
            g = _gravity(plant, x_load)
            if v == 0.0:
                torque_v, current = _torque(plant, u, 0.0, current)
                drive = torque_v - g
                if abs(drive) <= plant.kS:
                    continue
                direction = 1.0 if drive > 0.0 else -1.0
            else:
                direction = 1.0 if v > 0.0 else -1.0
            # Heun's method (explicit trapezoid) with the friction direction held over the sub-step.
            a1, current = _accel(plant, u, v, g, direction, current)
            a2, current = _accel(plant, u, v + h * a1, g, direction, current)
            v_new = v + 0.5 * h * (a1 + a2)
            if v != 0.0 and v_new * v < 0.0:
                v_new = 0.0
            x_motor += 0.5 * (v + v_new) * h
            v = v_new
            if plant.backlash > 0.0:
                x_load = min(max(x_load, x_motor - 0.5 * plant.backlash), x_motor + 0.5 * plant.backlash)
            else:
                x_load = x_motor
        load_v = (x_load - load_before) / dt_s if plant.backlash > 0.0 else v
        meas_x = plant.gain * x_load + position_noise * rng.standard_normal()
        meas_v = plant.gain * load_v + velocity_noise * rng.standard_normal()
        cur[k] = abs(current)
    return {"t": t, "V": volts, "x": pos, "v": vel, "I": cur}


def _data(name: str, kind: str, units: str, rec: dict[str, np.ndarray], with_current: bool) -> MechanismData:
    return MechanismData(
        name=name,
        kind=kind,
        units=units,
        time_s=rec["t"],
        voltage_v=rec["V"],
        position=rec["x"],
        velocity=rec["v"],
        current_a=rec["I"] if with_current else None,
    )


# --- commands ------------------------------------------------------------------------------------


def steps(levels: list[float], hold_s: float):
    """Open-loop voltage steps, each held ``hold_s`` then zero for ``hold_s``."""

    def command(t: float, x: float, v: float, k: int) -> float:
        i = int(t // (2 * hold_s))
        if i >= len(levels) or (t % (2 * hold_s)) >= hold_s:
            return 0.0
        return levels[i]

    return command


def sysid_like(peak_v: float, step_v: float, ramp_v_per_s: float, period_s: float):
    """Quasistatic ramps and dynamic steps both ways, as SysId runs them."""

    def command(t: float, x: float, v: float, k: int) -> float:
        phase = int(t // period_s) % 4
        tau = t % period_s
        if tau > 0.8 * period_s:
            return 0.0
        if phase == 0:
            return min(peak_v, ramp_v_per_s * tau)
        if phase == 1:
            return step_v
        if phase == 2:
            return -min(peak_v, ramp_v_per_s * tau)
        return -step_v

    return command


def sine_voltage(amplitude_v: float, period_s: float, bias_v: float = 0.0):
    def command(t: float, x: float, v: float, k: int) -> float:
        return bias_v + amplitude_v * math.sin(2 * math.pi * t / period_s)

    return command


def tracking(model: Plant, reference, kp: float, kd: float, position_loop: bool = True):
    """A feedforward (the simulation's model) plus PD feedback tracking ``reference(t) -> (x, v, a)``."""

    def command(t: float, x: float, v: float, k: int) -> float:
        xr, vr, ar = reference(t)
        ff = model.kS * (math.copysign(1.0, vr) if abs(vr) > 1e-6 else 0.0) + model.kV * vr + model.kA * ar
        ff += _gravity(model, xr)
        if position_loop:
            return ff + kp * (xr - x) + kd * (vr - v)
        return ff + kp * (vr - v)

    return command


def trapezoid_moves(targets: list[float], vmax: float, amax: float, dwell_s: float):
    """A profile visiting ``targets`` in turn with trapezoidal moves; returns reference(t)."""
    plan: list[tuple[float, float, float, float]] = []  # (t0, x0, x1, T)
    t0, x_prev = 0.5, targets[0]
    for target in targets[1:]:
        d = target - x_prev
        dist = abs(d)
        t_acc = vmax / amax
        if dist < vmax * t_acc:
            t_acc = math.sqrt(dist / amax)
            total = 2 * t_acc
        else:
            total = 2 * t_acc + (dist - vmax * t_acc) / vmax
        plan.append((t0, x_prev, target, total))
        t0 += total + dwell_s
        x_prev = target
    end_time = t0

    def reference(t: float) -> tuple[float, float, float]:
        for start, xa, xb, total in plan:
            if t < start:
                return xa, 0.0, 0.0
            if t <= start + total:
                s = t - start
                sign = 1.0 if xb >= xa else -1.0
                dist = abs(xb - xa)
                v_peak = min(vmax, math.sqrt(dist * amax))
                t_acc = v_peak / amax
                if s < t_acc:
                    return xa + sign * 0.5 * amax * s * s, sign * amax * s, sign * amax
                if s > total - t_acc:
                    r = total - s
                    return xb - sign * 0.5 * amax * r * r, sign * amax * r, -sign * amax
                return xa + sign * (0.5 * amax * t_acc**2 + v_peak * (s - t_acc)), sign * v_peak, 0.0
        return targets[-1], 0.0, 0.0

    return reference, end_time


def speed_schedule(speeds: list[float], hold_s: float, ramp_s: float):
    """A velocity reference stepping between speeds with short ramps (for a flywheel)."""

    def reference(t: float) -> tuple[float, float, float]:
        i = min(int(t // hold_s), len(speeds) - 1)
        prev = speeds[i - 1] if i > 0 else 0.0
        tau = t - i * hold_s
        if tau < ramp_s:
            slope = (speeds[i] - prev) / ramp_s
            return 0.0, prev + slope * tau, slope
        return 0.0, speeds[i], 0.0

    return reference


# --- the cases ---------------------------------------------------------------------------------

DRIVE = Plant("drivetrain", kS=0.0, kV=2.6, kA=0.45)
FLYWHEEL = Plant("flywheel", kS=0.0, kV=0.02, kA=0.004)
ELEVATOR = Plant("elevator", kS=0.0, kV=5.0, kA=0.1, kG=0.0)
ARM = Plant("arm", kS=0.0, kV=1.6, kA=0.08, kG=0.0)


def _pair(
    name: str,
    kind: str,
    units: str,
    sim_plant: Plant,
    real_plant: Plant,
    command_for,
    t_end_s: float,
    seed: int,
    velocity_noise: float,
    position_noise: float = 0.0,
    concealment: str = "",
    truth: dict[str, dict[str, float]] | None = None,
    dt_s: float = 0.01,
    with_current: bool = False,
    x0: float = 0.0,
    sim_noise_share: float = 1.0,
    sim_substeps: int = SUBSTEPS,
    misalign_rows: int = 0,
) -> Case:
    """One case; ``sim_noise_share`` scales the simulation's sensor noise against the real one,
    ``sim_substeps`` is the simulation's integration, ``misalign_rows`` moves the real recording's
    voltage column that many rows later than its measurements (a logger's one-sample skew)."""
    rng_sim = np.random.default_rng(seed)
    rng_real = np.random.default_rng(seed + 1000)
    sim = run_plant(sim_plant, t_end_s, dt_s, command_for(sim_plant), rng_sim, velocity_noise * sim_noise_share,
                    position_noise * sim_noise_share, x0, substeps=sim_substeps)
    real = run_plant(real_plant, t_end_s, dt_s, command_for(sim_plant), rng_real, velocity_noise, position_noise, x0)
    if misalign_rows:
        real["V"] = np.concatenate([np.full(misalign_rows, real["V"][0]), real["V"][:-misalign_rows]])
    return Case(
        name=name,
        kind=kind,
        concealment=concealment,
        truth=truth or {},
        sim=_data(f"{name} (sim)", kind, units, sim, with_current),
        real=_data(f"{name} (real)", kind, units, real, with_current),
    )


def _replace(p: Plant, **kw) -> Plant:
    fields = dict(p.__dict__)
    fields.update(kw)
    return Plant(**fields)


def build_cases(seed: int = 6, names: tuple[str, ...] | None = None) -> list[Case]:
    """All cases (or those named in ``names``), deterministic for a seed."""
    cases: list[Case] = []
    s = seed * 100

    def add(name: str, *args, **kwargs) -> None:
        if names is None or name in names:
            cases.append(_pair(name, *args, **kwargs))

    # Drivetrain side (metres).
    drive_ref, drive_end = trapezoid_moves([0.0, 3.0, 0.5, 4.0, 1.0, 3.5, 0.0, 2.5, -0.5], 3.0, 4.0, 0.6)
    drive_track = lambda plant: tracking(plant, drive_ref, kp=30.0, kd=4.0)  # noqa: E731
    drive_open = lambda plant: sysid_like(7.0, 7.0, 0.8, 3.0)  # noqa: E731
    add("drive_coulomb_closed_loop", "drivetrain", "m", DRIVE, _replace(DRIVE, kS=0.35),
                       drive_track, drive_end, s + 1, 0.01, 0.001, "hidden by closed-loop control",
                       {"coulomb_friction": {"kS": 0.35}})
    add("drive_latency_noise", "drivetrain", "m", DRIVE, _replace(DRIVE, delay_s=0.04),
                       drive_open, 36.0, s + 2, 0.08, 0.0, "buried in noise",
                       {"latency": {"delay_s": 0.04}})
    add("drive_traction_launches", "drivetrain", "m", DRIVE, _replace(DRIVE, accel_limit=7.0),
                       lambda plant: steps([10.0, -10.0, 9.0, -9.0, 11.0, -11.0], 1.5), 18.0, s + 3, 0.01, 0.0,
                       "present for a small fraction of the run (launches)",
                       {"traction_limit": {"accel_limit": 7.0}}, with_current=True)
    add("drive_current_limit_and_friction", "drivetrain", "m", DRIVE,
                       _replace(DRIVE, limit_v=4.0, kS=0.3),
                       lambda plant: steps([9.0, -9.0, 3.0, -3.0, 12.0, -12.0, 6.0, -6.0], 1.5), 24.0, s + 4, 0.01,
                       0.0, "mixed with a second effect",
                       {"current_limit": {"limit_V": 4.0}, "coulomb_friction": {"kS": 0.3}}, with_current=True)

    # Flywheel (rad/s).
    fly_ref = speed_schedule([200.0, 350.0, 150.0, 450.0, 300.0, 0.0, 250.0, 400.0], 2.5, 0.5)
    fly_track = lambda plant: tracking(plant, fly_ref, kp=0.05, kd=0.0, position_loop=False)  # noqa: E731
    fly_open = lambda plant: steps([4.0, 8.0, 12.0, 6.0, 10.0, 3.0], 2.0)  # noqa: E731
    add("flywheel_viscous_closed_loop", "flywheel", "rad", FLYWHEEL,
                       _replace(FLYWHEEL, kV=0.02 + 0.004), fly_track, 20.0, s + 5, 0.5, 0.0,
                       "hidden by closed-loop control", {"viscous_friction": {"kV_extra": 0.004}})
    add("flywheel_quadratic_drag", "flywheel", "rad", FLYWHEEL, _replace(FLYWHEEL, kD=1.0e-5),
                       fly_open, 24.0, s + 6, 0.5, 0.0, "mixed with the speed dependence the simulation has",
                       {"quadratic_drag": {"kD": 1.0e-5}})
    add("flywheel_inertia_noise", "flywheel", "rad", FLYWHEEL, _replace(FLYWHEEL, kA=0.004 * 1.6),
                       fly_open, 24.0, s + 7, 6.0, 0.0, "buried in noise", {"inertia": {"kA_scale": 1.6}})
    add("flywheel_current_limit_spinup", "flywheel", "rad", FLYWHEEL,
                       _replace(FLYWHEEL, limit_v=5.0), fly_open, 24.0, s + 8, 0.5, 0.0,
                       "present for a small fraction of the run (spin-up)", {"current_limit": {"limit_V": 5.0}})

    # Elevator (metres; the simulation already models gravity except where the case removes it).
    elev = _replace(ELEVATOR, kG=0.5)
    elev_ref, elev_end = trapezoid_moves([0.1, 1.0, 0.3, 1.2, 0.2, 0.8, 0.1, 1.1, 0.4], 1.2, 3.0, 0.5)
    elev_track = lambda plant: tracking(plant, elev_ref, kp=60.0, kd=2.0)  # noqa: E731
    elev_sine = lambda plant: sine_voltage(4.0, 2.0, bias_v=0.5)  # noqa: E731
    add("elevator_gravity_closed_loop", "elevator", "m", ELEVATOR, _replace(ELEVATOR, kG=0.6),
                       elev_track, elev_end, s + 9, 0.005, 0.0005, "hidden by closed-loop control",
                       {"gravity": {"kG": 0.6}}, x0=0.1)
    add("elevator_friction_noise", "elevator", "m", elev, _replace(elev, kS=0.25),
                       elev_sine, 20.0, s + 10, 0.05, 0.0, "buried in noise",
                       {"coulomb_friction": {"kS": 0.25}}, x0=0.5)
    add("elevator_backlash", "elevator", "m", elev, _replace(elev, backlash=0.02),
                       elev_sine, 20.0, s + 11, 0.002, 0.0, "present for a small fraction of the run (reversals)",
                       {"backlash": {"width": 0.02}}, x0=0.5)
    heavy = _replace(elev, kA=0.3)
    add("elevator_battery_sag", "elevator", "m", heavy, _replace(heavy, sag_ohm=0.03),
                       lambda plant: steps([8.0, -4.0, 12.0, -6.0, 10.0, -3.0], 1.2), 14.4, s + 12, 0.005, 0.0,
                       "present for a small fraction of the run (hard accelerations)",
                       {"battery_sag": {"resistance_ohm": 0.03}}, with_current=True, x0=0.5)

    # Arm (radians; the simulation models gravity with the centre of mass on the arm's axis).
    arm = _replace(ARM, kG=0.8)
    arm_ref, arm_end = trapezoid_moves([-0.5, 1.2, 0.0, 1.8, -0.3, 0.9, 2.2, 0.4], 2.5, 6.0, 0.5)
    arm_track = lambda plant: tracking(plant, arm_ref, kp=25.0, kd=1.5)  # noqa: E731
    arm_sine = lambda plant: sine_voltage(3.0, 3.0, bias_v=0.8)  # noqa: E731
    add("arm_offset_closed_loop", "arm", "rad", arm, _replace(arm, offset_rad=math.radians(15.0)),
                       arm_track, arm_end, s + 13, 0.01, 0.0005, "hidden by closed-loop control",
                       {"gravity_offset": {"offset_deg": 15.0}}, x0=-0.5)
    add("arm_gain", "arm", "rad", arm, _replace(arm, gain=1.15),
                       arm_sine, 18.0, s + 14, 0.01, 0.0, "mixed with gravity (the angle it reads is off too)",
                       {"gain": {"scale": 1.15}}, x0=0.0)
    add("arm_latency_and_friction", "arm", "rad", arm, _replace(arm, delay_s=0.05, kS=0.3),
                       lambda plant: steps([3.0, -1.5, 4.0, -2.0, 3.5, -1.0, 4.5, -2.5], 1.0), 16.0, s + 15, 0.02,
                       0.0, "mixed with a second effect",
                       {"latency": {"delay_s": 0.05}, "coulomb_friction": {"kS": 0.3}}, x0=0.0)
    add("elevator_latency_closed_loop", "elevator", "m", elev, _replace(elev, delay_s=0.03),
                       lambda plant: tracking(plant, elev_ref, kp=30.0, kd=1.0), elev_end, s + 16, 0.005, 0.0005,
                       "hidden by closed-loop control", {"latency": {"delay_s": 0.03}}, x0=0.1)

    # The cases (issue 15): what a new user's logs showed.
    # An arm held by a PID position loop with play in its gearbox: the loop reverses the motor at
    # every move, and the load lags by the play.
    arm_play_ref, arm_play_end = trapezoid_moves([0.2, 1.0, 0.4, 1.3, 0.1, 0.9, 0.3, 1.2, 0.5, 1.0, 0.2], 2.0, 6.0, 0.6)
    add("arm_backlash_pid", "arm", "rad", arm, _replace(arm, backlash=0.06),
        lambda plant: tracking(plant, arm_play_ref, kp=20.0, kd=1.0), arm_play_end, s + 31, 0.01, 0.0005,
        "hidden by closed-loop control (a PID position loop)", {"backlash": {"width": 0.06}}, x0=0.2)
    # Friction with a worn wheel (the encoder's metres 5 % short of the true ones): two effects at once.
    add("drive_friction_and_gain", "drivetrain", "m", DRIVE, _replace(DRIVE, kS=0.3, gain=0.95),
        drive_open, 36.0, s + 32, 0.02, 0.0, "mixed with a second effect",
        {"coulomb_friction": {"kS": 0.3}, "gain": {"scale": 0.95}})
    # Friction on an open-loop drive side whose simulation's sensors are three times quieter.
    add("drive_friction_quiet_sim", "drivetrain", "m", DRIVE, _replace(DRIVE, kS=0.25),
        drive_open, 36.0, s + 33, 0.06, 0.0, "buried in noise the simulation does not have",
        {"coulomb_friction": {"kS": 0.25}}, sim_noise_share=1.0 / 3.0)
    # An arm whose centre of mass is 15 deg off, driven by open-loop sweeps.
    add("arm_offset_sweeps", "arm", "rad", arm, _replace(arm, offset_rad=math.radians(15.0)),
        lambda plant: sine_voltage(2.5, 4.0, bias_v=0.6), 24.0, s + 34, 0.01, 0.0,
        "steady for seconds at a time", {"gravity_offset": {"offset_deg": 15.0}}, x0=0.0)

    # Controls: nothing missing.
    add("control_drive_quiet_sim", "drivetrain", "m", DRIVE, DRIVE, drive_open, 36.0, s + 25, 0.06, 0.0,
        "control (the simulation's sensors three times quieter)", sim_noise_share=1.0 / 3.0)
    add("control_drive_noiseless_sim", "drivetrain", "m", DRIVE, DRIVE, drive_track, drive_end, s + 26, 0.01,
        0.001, "control (a noiseless simulation)", sim_noise_share=0.0)
    add("control_arm_misaligned", "arm", "rad", arm, arm, arm_track, arm_end, s + 27, 0.01, 0.0005,
        "control (the real voltage one row late)", x0=-0.5, misalign_rows=1)
    add("control_elevator_coarse_sim", "elevator", "m", elev, elev, elev_track, elev_end, s + 28, 0.005, 0.0005,
        "control (the simulation integrates in two Heun steps per 20 ms row)", x0=0.1, dt_s=0.02, sim_substeps=2)
    add("control_drive_closed_loop", "drivetrain", "m", DRIVE, DRIVE, drive_track, drive_end,
                       s + 21, 0.01, 0.001, "control")
    add("control_flywheel_noise", "flywheel", "rad", FLYWHEEL, FLYWHEEL, fly_open, 24.0, s + 22,
                       4.0, 0.0, "control")
    add("control_elevator", "elevator", "m", elev, elev, elev_sine, 20.0, s + 23, 0.005, 0.0,
                       "control", x0=0.5)
    add("control_arm_closed_loop", "arm", "rad", arm, arm, arm_track, arm_end, s + 24, 0.01,
                       0.0005, "control", x0=-0.5)
    return cases


if __name__ == "__main__":  # pragma: no cover
    for case in build_cases():
        effects = ", ".join(case.truth) or "nothing (control)"
        print(f"{case.name:38s} {case.kind:10s} {len(case.real):6d} rows  {effects}  [{case.concealment}]")
