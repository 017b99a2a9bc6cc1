"""The daemon's Health/* merge: the assembler's and the extensions' degraded inputs are added to
the core's health and every other field is kept (``profile_detail`` was lost, so Health/Status
said "healthy (BALANCED)" without the fallback the core reported)."""

from __future__ import annotations

from physics_core.core.health import PhysicsHealth
from physics_core.tools.daemon import Service
from physics_core.tools.demo import demo_config


def _service() -> Service:
    return Service(demo_config(), server="127.0.0.1", port=1, extensions=[])


def _health(degraded=(), detail="") -> PhysicsHealth:
    return PhysicsHealth(running=True, sample_age_s=0.02, profile="BALANCED", degraded_inputs=degraded,
                         notice=None, dropped_samples=3, profile_detail=detail)


def test_nothing_to_add_keeps_the_core_health_with_its_detail():
    service = _service()
    health = _health(detail=", fell back to BALANCED for 0.4 s")
    merged = service._merge_degraded(health, {}, [])
    assert merged.describe() == "healthy (BALANCED, fell back to BALANCED for 0.4 s)"
    assert merged == health


def test_added_inputs_keep_every_other_field_and_a_qualified_entry_replaces_the_bare_name():
    service = _service()
    health = _health(degraded=("yaw rate", "vision"), detail=", wheel scale 1.02")
    for _ in range(2):  # the second frame's answer comes from the last frame's merge
        merged = service._merge_degraded(health, {"yaw rate (wrong type)": "wrong NT type"}, ["mass (stale)"])
        assert merged.degraded_inputs == ("vision", "yaw rate (wrong type)", "mass (stale)")
        assert (merged.running, merged.sample_age_s, merged.profile, merged.notice, merged.dropped_samples,
                merged.profile_detail) == (True, 0.02, "BALANCED", None, 3, ", wheel scale 1.02")
    assert service._degraded == merged.degraded_inputs
    merged = service._merge_degraded(health, {}, [])
    assert merged.degraded_inputs == ("yaw rate", "vision")
