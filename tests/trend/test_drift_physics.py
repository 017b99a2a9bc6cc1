"""A drift is named by the mismatch analysis run real against real, its first recording against its
last (of one kind), as a step is: the wheels wearing read as a module's ``inertia`` below 1."""

from __future__ import annotations

import json
from dataclasses import replace

from physics_core.tools.cli import main

from ._event import trend_event

RECORDINGS = 12
SECONDS = 30.0


def test_wheel_wear_is_named_by_the_mismatch_analysis_between_the_drift_s_ends(tmp_path, capsys):
    plan = trend_event.plan_event(RECORDINGS, seed=6)
    plan = replace(plan, friction_step_at=None, motor_swap_at=None, module_slip_at=None, wheel_wear_fraction=0.12)
    paths = trend_event.write_event(tmp_path, plan, SECONDS, seed=6, formats=("akit",))["akit"]
    assert main(["trend", str(tmp_path / "akit"), "--mechanism", "Module1", "--json", "-"]) == 0
    (module,) = json.loads(capsys.readouterr().out)["mechanisms"]
    drifts = [c for c in module["changes"] if c["kind"] == "drift"]
    assert [c["figure"] for c in drifts] == ["kA"], module["summary"]
    (analysis,) = module["mismatch"]
    assert analysis["kind"] == "drift" and analysis["figures"] == ["kA"]
    matches = [p.name for i, p in enumerate(paths) if plan.match_of[i] is not None]
    # like against like: the first match against the last
    assert analysis["before"] == matches[:1] and analysis["after"] == matches[-1:]
    assert drifts[0]["physics"] == [f["effect"] for f in analysis["findings"]]
    inertia = next(f for f in analysis["findings"] if f["effect"] == "inertia")
    made = (1.0 - plan.wheel_wear_fraction) ** 2  # kA goes as the radius squared
    assert abs(inertia["parameters"]["kA_scale"] - made) < 0.5 * (1.0 - made), inertia
