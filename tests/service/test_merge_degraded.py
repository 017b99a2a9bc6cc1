"""Health as data: the core's, the assembler's and the extensions' degraded inputs are merged by
``merge_degraded`` and become text only when published. The daemon's merge keeps every other
field of the core's health (``profile_detail`` was lost once, so Health/Status said "healthy
(BALANCED)" without the fallback the core reported)."""

from __future__ import annotations

from physics_core.core.health import DegradedInput, PhysicsHealth, merge_degraded
from physics_core.tools.daemon import Service
from physics_core.tools.demo import demo_config


def _service() -> Service:
    return Service(demo_config(), server="127.0.0.1", port=1, extensions=[])


def _health(degraded=(), detail="") -> PhysicsHealth:
    return PhysicsHealth(running=True, sample_age_s=0.02, profile="BALANCED", degraded=degraded,
                         notice=None, dropped_samples=3, profile_detail=detail)


YAW_RATE = DegradedInput("yaw rate", None, "configured but no good value arrived")
VISION = DegradedInput("vision", None, "configured but no good value arrived")
YAW_WRONG = DegradedInput("yaw rate", "wrong type", "wrong NT type: expected double, got string")
MASS = DegradedInput("mass", "stale", "")


def test_a_qualified_entry_replaces_the_bare_name_and_each_entry_appears_once():
    merged = merge_degraded((YAW_RATE, VISION), (YAW_WRONG, DegradedInput("vision", None, "no value received")), (MASS,))
    assert merged == (VISION, YAW_WRONG, MASS)  # the first reason of "vision" kept
    assert [entry.text for entry in merged] == ["vision", "yaw rate (wrong type)", "mass (stale)"]
    assert merge_degraded((), ()) == ()


def test_text_and_back():
    assert YAW_WRONG.text == "yaw rate (wrong type)" and YAW_RATE.text == "yaw rate"
    assert DegradedInput.from_text("module states (missing back-left module)") == DegradedInput(
        "module states", "missing back-left module")
    assert DegradedInput.from_text("Elevator position") == DegradedInput("Elevator position")


def test_describe_says_missing_for_a_bare_name_and_the_qualifier_otherwise():
    assert _health((VISION, YAW_WRONG)).describe() == "degraded - missing vision; yaw rate (wrong type)"
    assert not _health((VISION,)).is_healthy and _health().is_healthy


def test_nothing_to_add_keeps_the_core_health_with_its_detail():
    service = _service()
    health = _health(detail=", fell back to BALANCED for 0.4 s")
    merged = service._merge_degraded(health, (), ())
    assert merged.describe() == "healthy (BALANCED, fell back to BALANCED for 0.4 s)"
    assert merged == health


def test_added_inputs_keep_every_other_field():
    service = _service()
    health = _health(degraded=(YAW_RATE, VISION), detail=", wheel scale 1.02")
    merged = service._merge_degraded(health, (YAW_WRONG,), (MASS,))
    assert merged.degraded_inputs == ("vision", "yaw rate (wrong type)", "mass (stale)")
    assert (merged.running, merged.sample_age_s, merged.profile, merged.notice, merged.dropped_samples,
            merged.profile_detail) == (True, 0.02, "BALANCED", None, 3, ", wheel scale 1.02")
    assert service._degraded == merged.degraded_inputs
    merged = service._merge_degraded(health, (), ())
    assert merged.degraded_inputs == ("yaw rate", "vision")
