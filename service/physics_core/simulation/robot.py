"""A traction-limited swerve robot that knows the truth and reports what real sensors would.

The simulator holds the true pose, field velocity and acceleration, integrates them with a
traction limit of mu*g (times a friction scale), and emits the ``PhysicsSample`` a robot's
encoders, gyro and accelerometer would have produced. It deliberately includes what the
estimator does not model (wheel radius error, accelerometer bias and noise, encoder and gyro
noise, odometry that drifts through slip, wheels that skid through a sideways hit, per-module
slip bias), so a validation against it is not circular.

Two wheel models:

- ``WheelModel.REFERENCE``: the reference's model. A velocity controller asks for
  (target - v) / tau; beyond traction the wheels spin up at the rate asked for, and re-sync with
  the chassis over a few loops once they grip again.
- ``WheelModel.VELOCITY_CONTROLLED``: what real swerve modules do. The wheels reach the
  commanded speed within a few loops and then spin steadily ahead of a chassis that traction
  holds back: once they are up to speed there is no acceleration mismatch, only a lasting
  velocity mismatch.

Everything random comes from one seeded ``numpy.random.Generator``, so a run is reproducible.
Frames: field and robot frames are WPILib's (+x forward, +y left, counter-clockwise positive).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from physics_core.core.types import (
    GRAVITY_MPS2,
    ChassisSpeeds,
    ModuleState,
    PhysicsSample,
    PoseObservation,
    Pose2,
    Vector2,
)
from physics_core.models.robot import RobotModel

__all__ = [
    "DEFAULT_SEED",
    "IDEAL_SENSORS",
    "REALISTIC_SENSORS",
    "BUMPER_RESTITUTION",
    "Contact",
    "RectangularField",
    "SensorModel",
    "SimulatedRobot",
    "WheelModel",
]

DEFAULT_SEED = 20260805
_EPS = 1e-9

#: Contact materials (restitution, friction) used by the field walls, from the reference.
BUMPER_RESTITUTION = 0.22
BUMPER_FRICTION = 0.65
POLYCARBONATE = (0.60, 0.30)
ALUMINIUM = (0.35, 0.42)
#: Below this approach speed a contact does not bounce, so things can come to rest (m/s).
RESTING_SPEED_MPS = 0.12
#: Depenetration leaves this much overlap so a robot resting on a wall does not flicker (m).
CONTACT_SLOP_M = 0.002


class WheelModel(enum.Enum):
    """How the wheels' claimed velocity relates to the chassis when traction runs out."""

    REFERENCE = "reference"
    VELOCITY_CONTROLLED = "velocity-controlled"


@dataclass(frozen=True, slots=True)
class SensorModel:
    """The sensor errors the estimator is not told about.

    ``wheel_radius_error`` is true/assumed radius (every wheel speed is multiplied by it);
    the bias is robot-frame m/s^2; the noises are 1-sigma per sample (m/s^2, m/s, rad/s).
    """

    wheel_radius_error: float = 1.0
    accelerometer_bias_mps2: tuple[float, float] = (0.0, 0.0)
    accelerometer_noise_mps2: float = 0.0
    module_speed_noise_mps: float = 0.0
    gyro_noise_rad_per_s: float = 0.0

    def __post_init__(self) -> None:
        if not (self.wheel_radius_error > 0.0) or math.isinf(self.wheel_radius_error):
            raise ValueError(
                f"SensorModel.wheel_radius_error: must be a positive ratio, got {self.wheel_radius_error!r}"
            )
        for name in ("accelerometer_noise_mps2", "module_speed_noise_mps", "gyro_noise_rad_per_s"):
            value = getattr(self, name)
            if not (value >= 0.0) or math.isinf(value):
                raise ValueError(f"SensorModel.{name}: must be a finite number >= 0, got {value!r}")


IDEAL_SENSORS = SensorModel()
#: The reference's ``withRealisticSensors()`` preset: wheels 3 % fast, a biased noisy IMU.
REALISTIC_SENSORS = SensorModel(
    wheel_radius_error=1.03,
    accelerometer_bias_mps2=(0.08, -0.05),
    accelerometer_noise_mps2=0.25,
    module_speed_noise_mps=0.015,
    gyro_noise_rad_per_s=0.004,
)


@dataclass(frozen=True, slots=True)
class Contact:
    """The deepest contact this step: which wall, its inward normal, the overlap and the wall."""

    what: str
    normal: tuple[float, float]
    penetration_m: float
    restitution: float
    friction: float


@dataclass(frozen=True, slots=True)
class RectangularField:
    """A walled field rectangle with its corner at the origin (the reference's REBUILT field)."""

    length_m: float = 16.54
    width_m: float = 8.07
    wall_restitution: float = POLYCARBONATE[0]
    wall_friction: float = POLYCARBONATE[1]

    def __post_init__(self) -> None:
        if not (self.length_m > 0.0 and self.width_m > 0.0):
            raise ValueError(
                f"RectangularField: length and width must be positive, got {self.length_m!r} x {self.width_m!r}"
            )
        if not (0.0 <= self.wall_restitution <= 1.0):
            raise ValueError(
                f"RectangularField.wall_restitution: must be in [0, 1], got {self.wall_restitution!r}"
            )

    def contact(self, pose: Pose2, half_length_m: float, half_width_m: float) -> Contact | None:
        """The deepest wall overlap of the robot's oriented bumper box, or None when clear."""
        c = abs(math.cos(pose.heading_rad))
        s = abs(math.sin(pose.heading_rad))
        reach_x = half_length_m * c + half_width_m * s
        reach_y = half_length_m * s + half_width_m * c
        candidates = (
            ("wall x-", (1.0, 0.0), reach_x - pose.x_m),
            ("wall x+", (-1.0, 0.0), pose.x_m + reach_x - self.length_m),
            ("wall y-", (0.0, 1.0), reach_y - pose.y_m),
            ("wall y+", (0.0, -1.0), pose.y_m + reach_y - self.width_m),
        )
        deepest = max(candidates, key=lambda item: item[2])
        if deepest[2] <= 0.0:
            return None
        return Contact(deepest[0], deepest[1], deepest[2], self.wall_restitution, self.wall_friction)


def _rotate(x: float, y: float, angle_rad: float) -> tuple[float, float]:
    c = math.cos(angle_rad)
    s = math.sin(angle_rad)
    return x * c - y * s, x * s + y * c


class SimulatedRobot:
    """Ground truth for validation: command it, step it, sample it, and read the truth back.

    ``robot`` supplies the traction limit (mu * g) and the bumper box (footprint);
    ``module_positions_m`` are the modules' (x, y) in kinematics order, robot frame.
    """

    def __init__(
        self,
        robot: RobotModel,
        module_positions_m: Sequence[tuple[float, float]],
        *,
        seed: int = DEFAULT_SEED,
        sensors: SensorModel = IDEAL_SENSORS,
        wheel_model: WheelModel = WheelModel.REFERENCE,
        loop_period_s: float = 0.02,
        velocity_time_constant_s: float = 0.25,
        wheel_recovery_s: float = 0.15,
        wheel_spin_up_gain: float = 0.5,
        starting_pose: Pose2 = Pose2(0.0, 0.0, 0.0),
        field: RectangularField | None = None,
    ) -> None:
        if robot is None:
            raise ValueError("SimulatedRobot.robot: a RobotModel is required, got None")
        positions = tuple((float(x), float(y)) for x, y in module_positions_m)
        if not positions:
            raise ValueError("SimulatedRobot.module_positions_m: at least one module is required")
        for name, value in (
            ("loop_period_s", loop_period_s),
            ("velocity_time_constant_s", velocity_time_constant_s),
        ):
            if not (value > 0.0) or math.isinf(value):
                raise ValueError(f"SimulatedRobot.{name}: must be a positive number, got {value!r}")
        if not (0.0 < wheel_spin_up_gain <= 1.0):
            raise ValueError(
                f"SimulatedRobot.wheel_spin_up_gain: must be in (0, 1], got {wheel_spin_up_gain!r}"
            )
        self.robot = robot
        self.module_positions_m = positions
        self.sensors = sensors
        self.wheel_model = wheel_model
        self.loop_period_s = float(loop_period_s)
        self.velocity_time_constant_s = float(velocity_time_constant_s)
        self.wheel_recovery_s = float(wheel_recovery_s)
        self.wheel_spin_up_gain = float(wheel_spin_up_gain)
        self.starting_pose = Pose2(*starting_pose)
        self.field = field
        self.seed = seed
        self._rng = np.random.default_rng(seed)
        self._traction_limit_mps2 = robot.friction_coefficient * GRAVITY_MPS2
        self._half_length_m = robot.wheelbase_m / 2.0
        self._half_width_m = robot.track_width_m / 2.0
        self.reset()

    # --- lifecycle and inputs ----------------------------------------------------------------

    def reset(self) -> None:
        """Back to the starting pose at rest, time 0, with every fault cleared (the RNG runs on)."""
        p = self.starting_pose
        self._x_m, self._y_m, self._heading_rad = p.x_m, p.y_m, p.heading_rad
        self._odom_x_m, self._odom_y_m = p.x_m, p.y_m
        self._vx, self._vy = 0.0, 0.0
        self._ax, self._ay = 0.0, 0.0
        self._omega = 0.0
        self._wheel_vx, self._wheel_vy = 0.0, 0.0
        self._cmd = (0.0, 0.0, 0.0)
        self._push = (0.0, 0.0)
        self._friction_scale = 1.0
        self._slip_bias = [0.0] * len(self.module_positions_m)
        self._module_angles = [0.0] * len(self.module_positions_m)
        self._slipping = False
        self._slip_until_s = -math.inf
        self._t_s = 0.0
        self._touching = False
        self._collisions = 0
        self._last_contact: Contact | None = None
        self._last_impulse: tuple[float, float] | None = None

    def command(self, vx_mps: float, vy_mps: float = 0.0, omega_rad_per_s: float = 0.0) -> None:
        """The robot-relative speeds the drivetrain's controller chases from the next step on."""
        self._cmd = (float(vx_mps), float(vy_mps), float(omega_rad_per_s))

    def stop(self) -> None:
        self._cmd = (0.0, 0.0, 0.0)

    def apply_push(self, field_x_mps2: float, field_y_mps2: float) -> None:
        """An external field-frame acceleration for the next step only; traction does not limit it."""
        self._push = (float(field_x_mps2), float(field_y_mps2))

    def apply_impact(self, field_x_mps2: float, field_y_mps2: float) -> None:
        """Alias of :meth:`apply_push` (a hit is a one-step push)."""
        self.apply_push(field_x_mps2, field_y_mps2)

    def set_friction_scale(self, scale: float) -> None:
        """Multiplies the traction limit (clamped at 0): a slick patch slips every wheel alike."""
        scale = float(scale)
        if not math.isfinite(scale):
            raise ValueError(f"SimulatedRobot.set_friction_scale: must be a finite number, got {scale!r}")
        self._friction_scale = max(0.0, scale)

    @property
    def friction_scale(self) -> float:
        return self._friction_scale

    def set_module_slip_bias(self, index: int, extra_mps: float) -> None:
        """Module ``index`` reads ``extra_mps`` fast in its module state (chassis speeds unchanged)."""
        if not 0 <= index < len(self._slip_bias):
            raise ValueError(
                f"SimulatedRobot.set_module_slip_bias: module index must be 0..{len(self._slip_bias) - 1}, got {index}"
            )
        self._slip_bias[index] = float(extra_mps)

    def clear_module_slip_bias(self) -> None:
        self._slip_bias = [0.0] * len(self._slip_bias)

    @property
    def has_module_slip(self) -> bool:
        return any(b != 0.0 for b in self._slip_bias)

    def set_time(self, timestamp_s: float) -> None:
        """Set the clock the samples are stamped with (a roboRIO reboot sends it back)."""
        self._t_s = float(timestamp_s)

    # --- dynamics ----------------------------------------------------------------------------

    def step(self, n: int = 1) -> None:
        """Advance ``n`` loops of the traction-limited dynamics."""
        for _ in range(n):
            self._step_once()

    def _step_once(self) -> None:
        dt = self.loop_period_s
        heading = self._heading_rad
        cmd_vx, cmd_vy, cmd_omega = self._cmd
        target_x, target_y = _rotate(cmd_vx, cmd_vy, heading)
        limit = self._traction_limit_mps2 * self._friction_scale

        if self.wheel_model is WheelModel.VELOCITY_CONTROLLED:
            # The module controllers drive the wheels to the target within a few loops; the
            # chassis follows the wheels only as fast as traction lets it.
            gain = self.wheel_spin_up_gain
            wheel_x = self._wheel_vx + (target_x - self._wheel_vx) * gain
            wheel_y = self._wheel_vy + (target_y - self._wheel_vy) * gain
            desired_x = (wheel_x - self._vx) / dt
            desired_y = (wheel_y - self._vy) / dt
        else:
            tau = self.velocity_time_constant_s
            desired_x = (target_x - self._vx) / tau
            desired_y = (target_y - self._vy) / tau

        desired = math.hypot(desired_x, desired_y)
        if desired > limit and desired > _EPS:
            scale = limit / desired
            applied_x, applied_y = desired_x * scale, desired_y * scale
            self._slipping = True
            self._slip_until_s = self._t_s + self.wheel_recovery_s
        else:
            applied_x, applied_y = desired_x, desired_y
            self._slipping = False

        push_x, push_y = self._push
        pushed = math.hypot(push_x, push_y) > _EPS
        self._ax = applied_x + push_x
        self._ay = applied_y + push_y
        self._vx += self._ax * dt
        self._vy += self._ay * dt

        if self.wheel_model is WheelModel.VELOCITY_CONTROLLED:
            # Slipping, the wheels run at their controlled speed ahead of the chassis; a hit moves
            # the chassis while the controllers hold the wheels' speed; otherwise they roll with it.
            if self._slipping or pushed:
                self._wheel_vx, self._wheel_vy = wheel_x, wheel_y
            else:
                self._wheel_vx, self._wheel_vy = self._vx, self._vy
        elif self._slipping:
            self._wheel_vx += desired_x * dt
            self._wheel_vy += desired_y * dt
        elif pushed:
            self._wheel_vx += applied_x * dt
            self._wheel_vy += applied_y * dt
        else:
            k = 0.35 if self._t_s < self._slip_until_s else 0.6
            self._wheel_vx += (self._vx - self._wheel_vx) * k
            self._wheel_vy += (self._vy - self._wheel_vy) * k

        self._omega = cmd_omega
        self._heading_rad = heading + cmd_omega * dt
        self._x_m += self._vx * dt
        self._y_m += self._vy * dt
        if self.field is not None:
            self._resolve_collisions(dt)
        self._odom_x_m += self._wheel_vx * dt
        self._odom_y_m += self._wheel_vy * dt
        self._push = (0.0, 0.0)
        self._t_s += dt

    def _resolve_collisions(self, dt: float) -> None:
        """One impulse per step against the deepest wall, then position-only depenetration."""
        sustained = self._touching
        self._touching = False
        contact = self.field.contact(self.true_pose, self._half_length_m, self._half_width_m)
        if contact is None:
            return
        self._touching = True
        self._last_contact = contact
        nx, ny = contact.normal
        approach = self._vx * nx + self._vy * ny
        if approach < 0.0:
            mass = self.robot.mass_kg
            if sustained or -approach < RESTING_SPEED_MPS:
                e = 0.0
            else:
                e = math.sqrt(BUMPER_RESTITUTION * contact.restitution)
            jn = -(1.0 + e) * approach * mass
            tx = self._vx - nx * approach
            ty = self._vy - ny * approach
            slide = math.hypot(tx, ty)
            jt = 0.0
            if slide > _EPS:
                needed = slide * mass
                jt = min(needed, math.sqrt(BUMPER_FRICTION * contact.friction) * jn)
                tx, ty = tx / slide, ty / slide
            impulse_x = nx * jn - tx * jt
            impulse_y = ny * jn - ty * jt
            new_vx = self._vx + impulse_x / mass
            new_vy = self._vy + impulse_y / mass
            # The IMU feels the whole change within this loop; the wheels feel none of it.
            self._ax += (new_vx - self._vx) / dt
            self._ay += (new_vy - self._vy) / dt
            self._vx, self._vy = new_vx, new_vy
            self._collisions += 1
            self._last_impulse = (-approach, new_vx * nx + new_vy * ny)
        for _ in range(4):
            move = contact.penetration_m - CONTACT_SLOP_M
            if move <= 0.0:
                break
            self._x_m += nx * move
            self._y_m += ny * move
            contact = self.field.contact(self.true_pose, self._half_length_m, self._half_width_m)
            if contact is None:
                break
            nx, ny = contact.normal

    # --- sensors -----------------------------------------------------------------------------

    def sample(self) -> PhysicsSample:
        """What the robot's sensors report after the last step (draws noise: call once per step).

        Draw order: gyro, each module, accelerometer x, accelerometer y; a channel with no noise
        draws nothing.
        """
        sensors = self.sensors
        rng = self._rng
        ratio = sensors.wheel_radius_error
        reported_x = self._wheel_vx * ratio
        reported_y = self._wheel_vy * ratio
        gyro = rng.normal(0.0, sensors.gyro_noise_rad_per_s) if sensors.gyro_noise_rad_per_s > 0.0 else 0.0
        robot_vx, robot_vy = _rotate(reported_x, reported_y, -self._heading_rad)
        omega = self._omega + gyro
        states = self._module_states(robot_vx, robot_vy, omega)
        noise = sensors.module_speed_noise_mps
        modules = []
        for i, (speed, angle) in enumerate(states):
            extra = self._slip_bias[i]
            if noise > 0.0:
                extra += rng.normal(0.0, noise)
            modules.append(ModuleState(speed + extra, angle))
        ax, ay = _rotate(self._ax, self._ay, -self._heading_rad)
        bias_x, bias_y = sensors.accelerometer_bias_mps2
        ax += bias_x
        ay += bias_y
        if sensors.accelerometer_noise_mps2 > 0.0:
            ax += rng.normal(0.0, sensors.accelerometer_noise_mps2)
            ay += rng.normal(0.0, sensors.accelerometer_noise_mps2)
        return PhysicsSample(
            timestamp_s=self._t_s,
            pose=Pose2(self._odom_x_m, self._odom_y_m, self._heading_rad),
            robot_speeds=ChassisSpeeds(robot_vx, robot_vy, omega),
            module_states=tuple(modules),
            robot_acceleration_mps2=Vector2(ax, ay),
            yaw_rate_rad_per_s=omega,
        )

    def _module_states(self, vx: float, vy: float, omega: float) -> list[tuple[float, float]]:
        """Inverse swerve kinematics; a module at (almost) no speed keeps its previous angle."""
        angles = self._module_angles
        out = []
        if vx == 0.0 and vy == 0.0 and omega == 0.0:
            return [(0.0, a) for a in angles]
        for i, (x, y) in enumerate(self.module_positions_m):
            mx = vx - omega * y
            my = vy + omega * x
            speed = math.hypot(mx, my)
            if speed > 1e-6:
                angles[i] = math.atan2(my, mx)
            out.append((speed, angles[i]))
        return out

    def vision_pose(self, std_dev_m: float = 0.05, source: str = "sim-cam") -> PoseObservation:
        """A perfect camera: the true pose, captured now."""
        return PoseObservation(self._t_s, self.true_pose, std_dev_m, source)

    def apply_perfect_vision_correction(self) -> None:
        """Odometry := truth, as a perfect pose reset would do."""
        self._odom_x_m, self._odom_y_m = self._x_m, self._y_m

    # --- truth -------------------------------------------------------------------------------

    @property
    def timestamp_s(self) -> float:
        return self._t_s

    @property
    def true_pose(self) -> Pose2:
        return Pose2(self._x_m, self._y_m, self._heading_rad)

    @property
    def true_field_velocity(self) -> ChassisSpeeds:
        return ChassisSpeeds(self._vx, self._vy, self._omega)

    @property
    def true_velocity_mps(self) -> Vector2:
        return Vector2(self._vx, self._vy)

    @property
    def true_speed_mps(self) -> float:
        return math.hypot(self._vx, self._vy)

    @property
    def true_acceleration_mps2(self) -> Vector2:
        return Vector2(self._ax, self._ay)

    @property
    def wheel_velocity_mps(self) -> Vector2:
        """The encoder-only field velocity (radius error included, no noise): the one to beat."""
        ratio = self.sensors.wheel_radius_error
        return Vector2(self._wheel_vx * ratio, self._wheel_vy * ratio)

    @property
    def is_slipping(self) -> bool:
        return self._slipping

    @property
    def odometry_pose(self) -> Pose2:
        return Pose2(self._odom_x_m, self._odom_y_m, self._heading_rad)

    @property
    def odometry_error_m(self) -> float:
        return math.hypot(self._odom_x_m - self._x_m, self._odom_y_m - self._y_m)

    @property
    def traction_limit_mps2(self) -> float:
        return self._traction_limit_mps2 * self._friction_scale

    @property
    def collision_count(self) -> int:
        return self._collisions

    @property
    def last_contact(self) -> Contact | None:
        return self._last_contact

    @property
    def last_impulse_speeds_mps(self) -> tuple[float, float] | None:
        """(approach speed into the wall, exit speed away from it) of the last impulse, m/s."""
        return self._last_impulse

    @property
    def is_touching_field(self) -> bool:
        if self.field is None:
            return False
        return self.field.contact(self.true_pose, self._half_length_m, self._half_width_m) is not None
