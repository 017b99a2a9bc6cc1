"""Where Physics Core deliberately does better than the reference (CONTRACT 9).

Each test names the reference's behaviour it replaces; docs/compatibility.md lists the same.
"""

from __future__ import annotations

import math

import pytest

from physics_core.core.disturbance import CollisionDetector, DisturbanceEstimator
from physics_core.core.estimator import PhysicalStateEstimator
from physics_core.core.health import NOTICE_HOLD_S
from physics_core.core.numerics import Ema
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import (
    ORIGIN,
    ChassisSpeeds,
    ModuleState,
    PhysicsSample,
    Pose2,
    PoseObservation,
    Vector2,
    VelocityObservation,
)
from physics_core.models.robot import DrivetrainModel, RobotModel

from corekit import SQUARE_035, rolling, sample

NAN = math.nan
INF = math.inf


def make(robot, **kw):
    kw.setdefault("module_positions_m", SQUARE_035)
    return PhysicsCore(robot, **kw)


def all_finite(core) -> bool:
    for value in core.telemetry():
        items = value.value if isinstance(value.value, tuple) else (value.value,)
        for item in items:
            if isinstance(item, float) and not math.isfinite(item):
                return False
    return True


def drive(core, t0, n, vx=2.0, **kw):
    for i in range(n):
        core.update(sample(round(t0 + i * 0.02, 9), vx, **kw))
    return round(t0 + n * 0.02, 9)


# --- 1. NaN and infinity never poison the state --------------------------------------------


def test_the_reference_estimator_alone_stays_nan_after_one_bad_accelerometer_reading():
    """Why the core checks inputs: the observer feeds its output back through the IMU term."""
    est = PhysicalStateEstimator()
    est.update(0.0, ORIGIN, ChassisSpeeds(2, 0, 0), Vector2(0, 0), 0.0, 0.0)
    est.update(0.02, ORIGIN, ChassisSpeeds(2, 0, 0), Vector2(NAN, 0), 0.0, 0.0)
    est.update(0.04, ORIGIN, ChassisSpeeds(2, 0, 0), Vector2(0, 0), 0.0, 0.0)
    assert math.isnan(est.state.field_velocity.vx_mps)


@pytest.mark.parametrize(
    "field, bad, name",
    [
        ("accel", (NAN, 0.0), "accelerometer (invalid)"),
        ("accel", (0.0, INF), "accelerometer (invalid)"),
        ("accel", (1e300, 0.0), "accelerometer (invalid)"),
        ("yaw", NAN, "yaw rate (invalid)"),
        ("yaw", -INF, "yaw rate (invalid)"),
        ("modules", (ModuleState(NAN, 0.0),) * 4, "module states (invalid)"),
        ("modules", (ModuleState(2.0, INF),) * 4, "module states (invalid)"),
        ("modules", rolling(2.0, count=7), "module states (wrong count)"),
    ],
)
def test_a_bad_optional_field_is_dropped_named_and_cleared(core_robot, field, bad, name):
    core = make(core_robot)
    t = drive(core, 0.0, 5)
    kw = {"accel": (0.0, 0.0), "yaw": 0.0, "modules": "rolling"}
    kw[field] = bad
    state = core.update(sample(t, 2.0, **kw))
    assert state.field_velocity.vx_mps == pytest.approx(2.0, abs=1e-9)
    assert math.isfinite(state.quality.confidence)
    assert name in core.health(t).degraded_inputs
    assert not core.health(t).is_healthy
    assert all_finite(core)
    drive(core, t + 0.02, 3)
    assert core.health(t + 0.06).degraded_inputs == ()
    assert core.state().field_velocity.vx_mps == pytest.approx(2.0, abs=1e-9)


@pytest.mark.parametrize(
    "make_sample, name",
    [
        (lambda t: PhysicsSample(NAN, ORIGIN, ChassisSpeeds(2, 0, 0)), "timestamp (invalid)"),
        (lambda t: PhysicsSample(INF, ORIGIN, ChassisSpeeds(2, 0, 0)), "timestamp (invalid)"),
        (lambda t: PhysicsSample(t, Pose2(NAN, 0, 0), ChassisSpeeds(2, 0, 0)), "pose (invalid)"),
        (lambda t: PhysicsSample(t, Pose2(0, 0, INF), ChassisSpeeds(2, 0, 0)), "pose (invalid)"),
        (lambda t: PhysicsSample(t, ORIGIN, ChassisSpeeds(NAN, 0, 0)), "chassis speeds (invalid)"),
        (lambda t: PhysicsSample(t, ORIGIN, ChassisSpeeds(0, 0, 1e300)), "chassis speeds (invalid)"),
        (lambda t: PhysicsSample(t, (1.0, 2.0), ChassisSpeeds(2, 0, 0)), "pose (invalid)"),  # wrong size
    ],
)
def test_a_bad_pose_speeds_or_timestamp_drops_the_whole_sample(core_robot, make_sample, name):
    core = make(core_robot)
    t = drive(core, 0.0, 5)
    before = core.state()
    assert core.update(make_sample(t)) is before
    assert core.state() is before
    assert core.dropped_sample_count == 1
    health = core.health(t)
    assert name in health.degraded_inputs
    assert health.dropped_samples == 1
    assert f"degraded - {name}" == health.describe()
    core.update(sample(t + 0.02, 2.0))
    assert core.health(t + 0.02).degraded_inputs == ()


def test_a_frozen_accelerometer_is_not_allowed_to_hold_the_estimate_still(core_robot):
    """Zeros while the wheels accelerate: named frozen and left out of the fusion."""
    core = make(core_robot)
    t = 0.0
    v = 0.0
    for i in range(30):
        v += 0.1  # 5 m/s^2 of wheel acceleration
        core.update(sample(t, v, accel=(0.0, 0.0)))
        if i == 2:
            assert core.health(t).degraded_inputs == ()  # not yet: needs five loops
        t = round(t + 0.02, 9)
    assert core.health(t).degraded_inputs == ("accelerometer (frozen)",)
    assert core.health(t).describe() == "degraded - accelerometer (frozen)"
    assert core.state().field_velocity.vx_mps == pytest.approx(v, rel=0.05)
    core.update(sample(t, v, accel=(5.0, 0.0)))
    assert core.health(t).degraded_inputs == ()


def test_an_accelerometer_reading_zero_at_rest_is_not_frozen(core_robot):
    core = make(core_robot)
    drive(core, 0.0, 50, vx=0.0)
    drive(core, 1.0, 50, vx=2.0)  # steady speed: zero acceleration is the truth
    assert core.health(2.0).degraded_inputs == ()


def test_a_gyro_stuck_at_zero_while_the_robot_turns_is_named_frozen(core_robot):
    core = make(core_robot)
    t = drive(core, 0.0, 10, vx=1.0, omega=2.0, yaw=0.0)
    assert core.health(t).degraded_inputs == ("yaw rate (frozen)",)
    assert core.state().field_velocity.omega_rad_per_s == pytest.approx(2.0)
    drive(core, t, 2, vx=1.0, omega=2.0, yaw=2.0)
    assert core.health(t + 0.04).degraded_inputs == ()


# --- 2. health names unwired, stopped and frozen inputs, and its flags clear --------------------


def test_a_configured_input_that_never_arrives_is_named(core_robot):
    core = make(core_robot, expected_inputs={"accelerometer", "module states", "yaw rate", "vision"})
    core.update(sample(0.0, 2.0, modules=None, accel=None, yaw=None))
    health = core.health(0.0)
    assert health.degraded_inputs == ("accelerometer", "module states", "yaw rate", "vision")
    assert health.describe() == "degraded - missing accelerometer, module states, yaw rate, vision"
    core.update(sample(0.02, 2.0))
    assert core.health(0.02).degraded_inputs == ("vision",)
    core.observe(PoseObservation(0.02, ORIGIN))
    assert core.health(0.02).is_healthy


def test_an_input_that_stops_arriving_is_named_and_clears_when_it_returns(core_robot):
    core = make(core_robot, expected_inputs={"accelerometer"})
    t = drive(core, 0.0, 10)
    t = drive(core, t, 24, accel=None)  # 0.48 s without: not yet
    assert core.health(t).degraded_inputs == ()
    t = drive(core, t, 2, accel=None)
    assert core.health(t).degraded_inputs == ("accelerometer (stopped)",)
    t = drive(core, t, 1)
    assert core.health(t).degraded_inputs == ()


def test_module_states_that_stop_are_named_even_when_not_declared(core_robot):
    core = make(core_robot)
    t = drive(core, 0.0, 5)
    t = drive(core, t, 30, modules=None)
    assert core.health(t).degraded_inputs == ("module states (stopped)",)


def test_vision_going_quiet_is_not_a_fault(core_robot):
    core = make(core_robot, expected_inputs={"vision"})
    core.observe(PoseObservation(0.0, ORIGIN))
    t = drive(core, 0.0, 100)
    assert core.health(t).is_healthy


# --- 3. a velocity observation's benefit decays over about a second ----------------------------


def test_the_observation_benefit_fades_instead_of_vanishing_next_loop(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 2.0))
    base = core.state().quality.velocity_std_mps  # 0.63 without a fix
    core.observe(VelocityObservation(0.0, Vector2(2.0, 0.0), 0.1))
    stds = [core.state().quality.velocity_std_mps]
    t = 0.0
    for _ in range(100):
        t = round(t + 0.02, 9)
        stds.append(core.update(sample(t, 2.0)).quality.velocity_std_mps)
    assert stds[0] == pytest.approx(0.098764, abs=1e-6)
    # The reference is back at 0.63 on the next loop; here the variance grows at 0.5^2 per s.
    assert stds[1] == pytest.approx(math.sqrt(stds[0] ** 2 + 0.25 * 0.02), abs=1e-9)
    assert stds[25] == pytest.approx(math.sqrt(stds[0] ** 2 + 0.25 * 0.5), abs=1e-9)
    assert all(b >= a for a, b in zip(stds, stds[1:]))
    back = next(i for i, s in enumerate(stds) if s == pytest.approx(base))
    assert 1.0 <= back * 0.02 <= 2.0  # about a second and a half at this base uncertainty


# --- 4. a launch from rest is not a collision ------------------------------------------------


def _reference_diagnostics_events(samples, robot):
    """The reference's diagnostics stage re-done here: the first IMU sample against zero."""
    d = DisturbanceEstimator(DrivetrainModel(robot))
    c = CollisionDetector(d)
    ex, ey = Ema(0.25), Ema(0.25)
    last_t = None
    prev = (0.0, 0.0)
    events = []
    for s in samples:
        h = s.pose.heading_rad
        co, si = math.cos(h), math.sin(h)
        vx = s.robot_speeds[0] * co - s.robot_speeds[1] * si
        vy = s.robot_speeds[0] * si + s.robot_speeds[1] * co
        if last_t is not None and 0 < s.timestamp_s - last_t <= 0.25:
            dt = s.timestamp_s - last_t
            wheel = (ex.update((vx - prev[0]) / dt), ey.update((vy - prev[1]) / dt))
        else:
            ex.reset()
            ey.reset()
            wheel = (0.0, 0.0)
        prev, last_t = (vx, vy), s.timestamp_s
        a = s.robot_acceleration_mps2
        d.update(wheel, (a[0] * co - a[1] * si, a[0] * si + a[1] * co))
        event = c.update(s.timestamp_s)
        if event is not None:
            events.append(event)
    return events


def _launch(speed, sensors, seed=1):
    from physics_core.simulation.robot import SimulatedRobot

    robot = RobotModel(mass_kg=55.0, track_width_m=0.7, wheelbase_m=0.7, friction_coefficient=1.0)
    sim = SimulatedRobot(robot, SQUARE_035, seed=seed, sensors=sensors)
    sim.command(speed)
    samples = []
    for _ in range(50):
        sim.step()
        samples.append(sim.sample())
    return robot, samples


def _core_events(robot, samples):
    core = PhysicsCore(robot, SQUARE_035)
    events = []
    for s in samples:
        core.update(s)
        event = core.analyze().last_collision
        if event is not None and (not events or events[-1] is not event):
            events.append(event)
    return events


def test_the_reference_false_collision_on_a_2_5_mps_launch_from_rest_is_gone():
    from physics_core.simulation.robot import IDEAL_SENSORS

    robot, samples = _launch(2.5, IDEAL_SENSORS)
    reference = _reference_diagnostics_events(samples, robot)
    assert len(reference) == 1  # spec-validation 6.3: one event at 0.04 s, 9.8 m/s^2
    assert reference[0].timestamp_s == pytest.approx(0.04)
    assert reference[0].magnitude_mps2 == pytest.approx(9.80665, abs=1e-3)
    assert _core_events(robot, samples) == []


@pytest.mark.parametrize("speed", [2.5, 6.0])
def test_launches_from_rest_with_realistic_sensors_report_no_collision(speed):
    from physics_core.simulation.robot import REALISTIC_SENSORS

    for seed in range(5):
        robot, samples = _launch(speed, REALISTIC_SENSORS, seed)
        assert _core_events(robot, samples) == [], f"seed {seed}"


def test_a_hard_launch_whose_first_imu_sample_is_already_accelerating_is_not_a_hit(core_robot):
    """Synthetic: the first IMU reading is 9.8 m/s^2 forward, then the wheels lag at 5."""
    core = make(core_robot)
    core.update(sample(0.0, 0.0, accel=(9.8, 0.0)))
    core.update(sample(0.02, 0.1, accel=(9.8, 0.0)))
    core.update(sample(0.04, 0.3, accel=(9.8, 0.0)))
    assert core.analyze().last_collision is None


def test_a_real_hit_is_still_reported_once_and_promptly_after_a_gentle_start(core_robot):
    core = make(core_robot)
    t = 0.0
    for i in range(25):  # ramp up gently, IMU agreeing with the wheels
        core.update(sample(t, 0.08 * i, accel=(4.0, 0.0)))
        t = round(t + 0.02, 9)
    hit_t = t
    core.update(sample(t, 2.0, accel=(0.0, -25.0)))
    t = round(t + 0.02, 9)
    core.update(sample(t, 2.0, accel=(0.0, -25.0)))
    events = []
    for _ in range(20):
        t = round(t + 0.02, 9)
        core.update(sample(t, 2.0, accel=(0.0, 0.0)))
        events.append(core.analyze().last_collision)
    distinct = {id(e) for e in events if e is not None}
    assert len(distinct) == 1
    assert events[0].timestamp_s - hit_t <= 0.04 + 1e-9


# --- 5. time going backwards resets the estimate and says so ------------------------------------


def test_the_robot_clock_going_back_resets_and_says_so(core_robot):
    core = make(core_robot)
    core.observe(PoseObservation(0.0, ORIGIN))
    t = drive(core, 100.0, 10, accel=(0.0, 0.0))
    assert core.state().quality.confidence > 0.0
    state = core.update(sample(0.5, 1.0))
    assert state.timestamp_s == 0.5
    assert state.field_velocity.vx_mps == 1.0  # started over from the wheels
    assert state.quality.reason == "no absolute fix yet"  # the old fix belongs to the old clock
    health = core.health(0.5)
    assert health.notice == "reset - robot clock went back"
    assert health.describe() == "reset - robot clock went back"
    assert core.clock_reset_count == 1
    end = drive(core, 0.52, int(NOTICE_HOLD_S / 0.02) + 1, vx=1.0)
    assert core.health(end - 0.02).notice is None
    assert core.health(end - 0.02).describe() == "healthy (BALANCED)"
    assert t > 0


def test_after_a_clock_reset_a_new_hit_is_not_lost_in_the_old_refractory_period(core_robot):
    core = make(core_robot)
    t = drive(core, 100.0, 3)
    t = drive(core, t, 3, accel=(0.0, -15.0))
    assert core.analyze().last_collision is not None
    drive(core, 0.0, 3)
    assert core.analyze().last_collision is None  # reset with the estimate
    drive(core, 0.06, 3, accel=(0.0, -15.0))
    event = core.analyze().last_collision
    assert event is not None and event.timestamp_s < 1.0


def test_a_repeated_timestamp_is_dropped_and_counted_not_a_restart(core_robot):
    core = make(core_robot)
    drive(core, 0.0, 5)
    before = core.state()
    assert core.update(sample(0.08, 9.0)) is before
    assert core.dropped_sample_count == 1
    health = core.health(0.08)
    assert health.notice is None and health.dropped_samples == 1 and health.is_healthy
    assert core.update(sample(0.10, 2.0)).field_velocity.vx_mps == pytest.approx(2.0)


# --- 6. nothing on the wire is NaN or infinite --------------------------------------------------


def test_nothing_derived_from_the_unknown_state_is_infinite(core_robot):
    core = make(core_robot, release_delay_s=0.12)
    launch = core.predict_launch_state()
    assert math.isfinite(launch.miss_radius_m(1.0))
    q = core.state().quality
    assert (q.translation_std_m, q.velocity_std_mps) == (1.0, 1.5)
    assert q.rotation_std_rad == pytest.approx(math.radians(20.0))
    assert core.telemetry() == []


def test_bad_prediction_horizons_and_delays_never_spread_nan(core_robot):
    core = make(core_robot, release_delay_s=0.12)
    core.update(sample(0.0, 2.0))
    assert core.predict(NAN) is core.state()
    assert core.predict(INF).timestamp_s == pytest.approx(1.0)
    assert core.predict_launch_state(NAN).release_delay_s == pytest.approx(0.12)
    assert math.isfinite(core.health(NAN).sample_age_s) is False
    assert core.health(NAN).describe().startswith("stale")


def test_bad_observations_return_false_and_change_nothing(core_robot):
    core = make(core_robot)
    core.update(sample(0.0, 2.0))
    before = core.state()
    assert not core.observe(VelocityObservation(0.0, Vector2(NAN, 0.0), 0.1))
    assert not core.observe(VelocityObservation(NAN, Vector2(1.0, 0.0), 0.1))
    assert not core.observe(PoseObservation(0.0, Pose2(INF, 0.0, 0.0)))
    assert not core.observe("not an observation")
    assert core.state() is before


def test_samples_closer_than_a_microsecond_are_the_same_loop(core_robot):
    """NT stamps have 1 us resolution; a sub-microsecond step would blow up a derivative."""
    core = make(core_robot)
    core.update(sample(0.0, 0.0))
    before = core.state()
    assert core.update(sample(5e-324, 2.0)) is before
    assert core.update(sample(4e-7, 2.0)) is before
    assert core.dropped_sample_count == 2
    assert math.isfinite(core.update(sample(0.02, 2.0)).acceleration_mps2)


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"yaw": 1.7e308}, "yaw rate (invalid)"),
        ({"accel": (1.7e308, 0.0)}, "accelerometer (invalid)"),
    ],
)
def test_implausibly_large_readings_are_invalid_not_overflowed(core_robot, kw, name):
    core = make(core_robot)
    core.update(sample(0.0, 2.0))
    state = core.update(sample(0.02, 2.0, **kw))
    assert math.isfinite(state.angular_acceleration_rad_per_s2)
    assert math.isfinite(state.acceleration_mps2)
    assert name in core.health(0.02).degraded_inputs
    assert all_finite(core)


def test_wheels_regaining_grip_at_the_end_of_a_hard_launch_are_not_a_hit():
    """Example robot (mu 0.9), 6 m/s from rest: the over-spun wheels fall back to the chassis
    while the IMU still reads the launch; the reference counted that as impact evidence."""
    from physics_core.config import default_config
    from physics_core.simulation.robot import REALISTIC_SENSORS, SimulatedRobot

    config = default_config()
    robot, positions = config.robot_model(), config.drivetrain.module_positions_m
    for seed in range(6):
        sim = SimulatedRobot(robot, positions, seed=seed, sensors=REALISTIC_SENSORS)
        sim.command(6.0)
        samples = []
        for _ in range(50):
            sim.step()
            samples.append(sim.sample())
        assert _core_events(robot, samples) == [], f"seed {seed}"


def test_a_hit_from_the_front_while_the_wheels_regain_grip_is_still_seen(core_robot):
    core = make(core_robot)
    t = 0.0
    wheels = 0.0
    for _ in range(15):  # wheels spin up at 25 m/s^2, the chassis (IMU) manages 9
        core.update(sample(t, wheels, accel=(9.0, 0.0)))
        wheels += 0.5
        t = round(t + 0.02, 9)
    assert core.analyze().last_collision is None
    for _ in range(4):  # wheels fall back toward the chassis; a wall stops it at -30 m/s^2
        wheels -= 0.3
        core.update(sample(t, wheels, accel=(-30.0, 0.0)))
        t = round(t + 0.02, 9)
    event = core.analyze().last_collision
    assert event is not None
    assert abs(math.degrees(event.direction_rad)) == pytest.approx(180.0, abs=1.0)
