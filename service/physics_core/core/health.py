"""Is Physics Core itself working: running, how old the estimate is, and which inputs are degraded.

The reference only noticed a configured input that never once arrived, and its flags never
cleared. Here each optional input is watched for four things, and every flag clears as soon as the
input comes back good:

* ``"accelerometer"`` (plain name): configured (``expected_inputs``) but never arrived;
* ``"accelerometer (stopped)"``: arrived before, nothing for 0.5 s while the drivetrain kept coming;
* ``"accelerometer (frozen)"``: reading exactly zero while the wheels accelerate (> 1 m/s^2 for 5
  loops); a yaw rate reading exactly zero while the wheels turn (> 0.5 rad/s) likewise;
* ``"accelerometer (invalid)"``: the last value that arrived was NaN, infinite or implausible;
  ``"module states (wrong count)"`` when the array length differs from the configured modules.

Vision is only ever reported as never arrived: a camera seeing no tag is normal, so silence from
it is not a fault. Times are the robot clock of the samples, never a wall clock.

A degraded input is data, a ``DegradedInput(name, qualifier, reason)``; the core's, the
assembler's and the extensions' are merged by ``merge_degraded`` and become text
(``"yaw rate (stopped)"``) only where they are published.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, NamedTuple

from physics_core.core.numerics import java_format

MODULE_STATES = "module states"
ACCELEROMETER = "accelerometer"
YAW_RATE = "yaw rate"
VISION = "vision"
#: The parts every sample must carry; a bad one drops the whole sample.
TIMESTAMP = "timestamp"
POSE = "pose"
CHASSIS_SPEEDS = "chassis speeds"
REQUIRED_PARTS = (TIMESTAMP, POSE, CHASSIS_SPEEDS)
#: The optional inputs a robot can be configured to send, in the order health lists them.
OPTIONAL_INPUTS = (ACCELEROMETER, MODULE_STATES, YAW_RATE, VISION)

#: An input that arrived before is "stopped" after this long without while samples keep coming.
STOPPED_AFTER_S = 0.5
#: Loops of an exact-zero reading during real motion before the input is called frozen.
FROZEN_AFTER_LOOPS = 5
#: Wheel acceleration (m/s^2) above which an exactly-zero accelerometer is implausible.
FROZEN_WHEEL_ACCELERATION_MPS2 = 1.0
#: Wheel turn rate (rad/s) above which an exactly-zero gyro is implausible.
FROZEN_WHEEL_TURN_RATE_RAD_PER_S = 0.5
#: A sample age at or beyond this is stale.
STALE_AFTER_S = 0.5
#: How long (robot-clock seconds of samples) a notice such as a clock reset stays in health.
NOTICE_HOLD_S = 2.0

CLOCK_WENT_BACK = "reset - robot clock went back"


class DegradedInput(NamedTuple):
    """One configured input that is absent or unusable: ``name`` as a person reads it
    ("yaw rate"), ``qualifier`` what is wrong ("stopped", "invalid"; None when it never arrived)
    and ``reason`` the detail for the log."""

    name: str
    qualifier: str | None = None
    reason: str = ""

    @property
    def text(self) -> str:
        """As ``Health/DegradedInputs`` shows it: ``yaw rate`` or ``yaw rate (stopped)``."""
        return self.name if self.qualifier is None else f"{self.name} ({self.qualifier})"

    @classmethod
    def from_text(cls, text: str) -> DegradedInput:
        """A published entry read back (the client's side of the wire); the reason is not published."""
        name, paren, rest = text.partition(" (")
        return cls(name, rest[:-1] if paren and rest.endswith(")") else None) if paren else cls(text)


def merge_degraded(*sources: Iterable[DegradedInput]) -> tuple[DegradedInput, ...]:
    """The degraded inputs of every source, in order, each (name, qualifier) once (the first
    one's reason kept); a bare name is left out where the same input is also qualified, as
    "yaw rate (wrong type)" says more than "yaw rate" (never arrived good)."""
    entries: dict[tuple[str, str | None], DegradedInput] = {}
    for source in sources:
        for entry in source:
            entries.setdefault((entry.name, entry.qualifier), entry)
    qualified = {name for name, qualifier in entries if qualifier is not None}
    return tuple(e for e in entries.values() if e.qualifier is not None or e.name not in qualified)


@dataclass(frozen=True, slots=True)
class PhysicsHealth:
    """A snapshot of the core's own health, for ``Health/*`` and the log."""

    running: bool
    sample_age_s: float
    profile: str
    degraded: tuple[DegradedInput, ...] = ()
    notice: str | None = None
    dropped_samples: int = 0
    #: Appended inside ``healthy (...)`` after the profile, e.g. ", fell back to BALANCED for 0.4 s".
    profile_detail: str = ""

    @property
    def degraded_inputs(self) -> tuple[str, ...]:
        """The degraded inputs as ``Health/DegradedInputs`` publishes them."""
        return tuple(entry.text for entry in self.degraded)

    @property
    def is_healthy(self) -> bool:
        return self.running and self.sample_age_s < STALE_AFTER_S and not self.degraded

    @property
    def kind(self) -> str:
        """What ``describe()`` leads with: "not running", "stale", "notice", "degraded" or "healthy"."""
        if not self.running:
            return "not running"
        if not (self.sample_age_s < STALE_AFTER_S):
            return "stale"
        if self.notice:
            return "notice"
        return "degraded" if self.degraded else "healthy"

    def describe(self) -> str:
        """One line, first match wins: not running, stale, a notice, degraded, healthy."""
        if not self.running:
            return "not running - update() has never been called"
        if not (self.sample_age_s < STALE_AFTER_S):
            return f"stale - last update {java_format(self.sample_age_s, 1)} s ago"
        if self.notice:
            return self.notice
        if self.degraded:
            missing = [entry.name for entry in self.degraded if entry.qualifier is None]
            other = [entry.text for entry in self.degraded if entry.qualifier is not None]
            parts = []
            if missing:
                parts.append("missing " + ", ".join(missing))
            parts.extend(other)
            return "degraded - " + "; ".join(parts)
        return f"healthy ({self.profile}{self.profile_detail})"


class InputWatch:
    """Tracks when each optional input last arrived good, and whether it is invalid or frozen."""

    def __init__(self, expected_inputs: frozenset[str]) -> None:
        self.expected = frozenset(expected_inputs)
        #: input -> robot time of its last good value; an input never seen has no key.
        self.last_seen_s: dict[str, float] = {}
        #: input -> qualifier ("invalid", "frozen", "wrong count") while the problem lasts.
        self.problems: dict[str, str] = {}
        self._zero_accel_loops = 0
        self._zero_yaw_loops = 0

    def arrived(self, name: str, timestamp_s: float) -> None:
        """A good value of ``name`` arrived with the sample at ``timestamp_s``."""
        self.last_seen_s[name] = timestamp_s
        problem = self.problems.get(name)
        if problem is not None and problem != "frozen":
            del self.problems[name]

    def rejected(self, name: str, qualifier: str) -> None:
        """A value of ``name`` arrived but could not be used (``qualifier`` says why)."""
        self.problems[name] = qualifier

    def sample_accepted(self) -> None:
        """A whole sample passed its checks: clear the sample-level (timestamp, pose, speeds) flags."""
        for name in REQUIRED_PARTS:
            self.problems.pop(name, None)

    def check_accelerometer_frozen(self, exactly_zero: bool, wheel_acceleration_mps2: float) -> bool:
        """Feed one accelerometer reading; True while the accelerometer is judged frozen."""
        if not exactly_zero:
            self._zero_accel_loops = 0
            if self.problems.get(ACCELEROMETER) == "frozen":
                del self.problems[ACCELEROMETER]
            return False
        if wheel_acceleration_mps2 > FROZEN_WHEEL_ACCELERATION_MPS2:
            self._zero_accel_loops += 1
            if self._zero_accel_loops >= FROZEN_AFTER_LOOPS:
                self.problems[ACCELEROMETER] = "frozen"
        return self.problems.get(ACCELEROMETER) == "frozen"

    def check_yaw_rate_frozen(self, exactly_zero: bool, wheel_turn_rate_rad_per_s: float) -> bool:
        """Feed one yaw-rate reading; True while the gyro is judged frozen."""
        if not exactly_zero:
            self._zero_yaw_loops = 0
            if self.problems.get(YAW_RATE) == "frozen":
                del self.problems[YAW_RATE]
            return False
        if abs(wheel_turn_rate_rad_per_s) > FROZEN_WHEEL_TURN_RATE_RAD_PER_S:
            self._zero_yaw_loops += 1
            if self._zero_yaw_loops >= FROZEN_AFTER_LOOPS:
                self.problems[YAW_RATE] = "frozen"
        return self.problems.get(YAW_RATE) == "frozen"

    def clock_restarted(self, timestamp_s: float) -> None:
        """The robot clock went back: old arrival times mean nothing; restart the stopwatches."""
        for name in self.last_seen_s:
            self.last_seen_s[name] = timestamp_s
        self._zero_accel_loops = 0
        self._zero_yaw_loops = 0
        for name in [n for n, q in self.problems.items() if q == "frozen"]:
            del self.problems[name]

    def degraded(self, latest_sample_s: float | None) -> tuple[DegradedInput, ...]:
        """The degraded inputs, one entry each, in a fixed order."""
        problems = self.problems
        out = [DegradedInput(name, problems[name], _PROBLEM_REASONS.get(problems[name], ""))
               for name in REQUIRED_PARTS if name in problems] if problems else []
        seen = self.last_seen_s
        for name in OPTIONAL_INPUTS:
            problem = problems.get(name) if problems else None
            if problem is not None:
                out.append(DegradedInput(name, problem, _PROBLEM_REASONS.get(problem, "")))
            else:
                last = seen.get(name)
                if last is None:
                    if name in self.expected:
                        out.append(DegradedInput(name, None, "configured but no good value arrived"))
                elif (
                    name != VISION
                    and latest_sample_s is not None
                    and latest_sample_s - last >= STOPPED_AFTER_S
                ):
                    out.append(DegradedInput(name, "stopped", f"no good value for {latest_sample_s - last:.1f} s"))
        return tuple(out) if out else ()


#: qualifier -> the reason the core gives for it in the log
_PROBLEM_REASONS = {
    "invalid": "the last value was not finite or implausible",
    "frozen": "reads exactly zero while the wheels say the robot moves",
    "wrong count": "the module count differs from the configured modules",
}


def sample_age_s(now_s: float, last_sample_s: float | None) -> float:
    """``now - last sample`` on the robot clock; +inf when there is no sample or ``now`` is bad."""
    if last_sample_s is None or not math.isfinite(now_s):
        return math.inf
    return now_s - last_sample_s
