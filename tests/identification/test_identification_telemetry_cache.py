"""The identification extension builds its values only when a sample changed the fit: every frame's
values equal those built afresh from the identifiers, through held values, gaps, and a reset of an
identifier from outside."""

from __future__ import annotations

import math

from physics_core.config import parse_config
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, PhysicsSample, Pose2, Vector2
from physics_core.extensions import FrameContext
from physics_core.identification.extension import IdentificationExtension


def _fresh(extension: IdentificationExtension) -> dict:
    """The values built from scratch (the cache dropped first)."""
    values = {}
    for channel in [*extension.channels, extension.battery]:
        channel._telemetry = None
        values.update({v.suffix: v.value for v in channel.telemetry()})
    return values


def test_every_frame_publishes_what_a_fresh_build_would():
    config = parse_config({"robot": {"mass_kg": 50.0}, "identifier": [{"name": "Arm", "kind": "arm"}]}, "cache.toml")
    extension = IdentificationExtension.from_config(config)
    core = PhysicsCore(config.robot_model())
    mismatches = []
    for i in range(1500):
        t = 0.02 * i
        held = i % 5 == 3  # the same values again: not fed, so the cached values stand
        k = i - 1 if held else i
        volts = 4.0 * math.sin(0.9 * 0.02 * k) + 1.5 * math.sin(3.1 * 0.02 * k)
        inputs = {
            "Arm voltage": math.nan if i % 97 == 0 else volts,
            "Arm velocity": 2.0 * math.sin(0.9 * 0.02 * k - 0.4),
            "Arm angle": 30.0 * math.sin(0.5 * 0.02 * k),
            "battery_voltage": 12.6 - 0.02 * (30.0 + 20.0 * math.sin(0.07 * k)),
            "total_current": 30.0 + 20.0 * math.sin(0.07 * k),
        }
        if i == 900:
            extension.channels[0].identifier.reset()  # from outside: its sample count drops
            extension.battery.identifier.reset()
        sample = PhysicsSample(t + 1.0, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(0.0, 0.0, 0.0), None, Vector2(0.0, 0.0), 0.0)
        state = core.update(sample)
        published = {v.suffix: v.value for v in extension.step(FrameContext(sample, state, core.analyze(), inputs, core))}
        if published != _fresh(extension):
            mismatches.append(i)
    assert mismatches == []
    assert published["Identify/Battery/Samples"] > 100 and published["Identify/Arm/Samples"] > 100


def test_the_battery_recommendation_follows_a_reading_the_fit_skips():
    # The recommendation is kept between readings; a reading too large for the fit (x'Px
    # overflows, so the RLS skips it) still widens the current spread it is gated on.
    from physics_core.identification.battery import BatteryResistanceIdentifier

    battery = BatteryResistanceIdentifier(minimum_current_spread_a=50.0)
    for i in range(400):
        amps = 30.0 + 20.0 * math.sin(0.3 * i)  # 40 A of spread: settled, but short of the 50 asked
        battery.add_sample(12.5 - 0.02 * amps, amps)
    assert battery.fit().is_converged() and battery.recommendation() is None
    count = battery.sample_count
    battery.add_sample(12.0, 1e200)
    assert battery.sample_count == count  # the fit skipped it
    assert battery.recommendation() is not None and battery.recommendation().current_spread_a > 50.0
    battery.reset()
    assert battery.recommendation() is None
