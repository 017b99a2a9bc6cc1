"""``mismatch/swerve.py``: the odd module out, said in words, and silence where the modules agree."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from physics_core.mismatch.simulate import MechanismModel
from physics_core.mismatch.swerve import compare_modules

BASE = MechanismModel(kind="drivetrain", kS=0.1, kV=0.125, kA=0.01)


def _modules(**changes) -> dict[str, MechanismModel]:
    models = {f"Module{i}": replace(BASE, kS=BASE.kS + 0.01 * i) for i in range(4)}
    for name, fields in changes.items():
        models[name] = replace(models[name], **fields)
    return models


def _differing(models) -> dict[str, str]:
    return {c.module: c.description for c in compare_modules(models, "rad") if c.differs}


def test_modules_that_agree_within_the_fit_scatter_name_no_module():
    comparison = compare_modules(_modules(), "rad")
    assert not any(c.differs for c in comparison)
    assert comparison[0].description == "like the other three"


def test_extra_friction_on_one_module_is_named_with_its_size():
    assert _differing(_modules(Module2={"kS": 0.42})) == {"Module2": "friction 0.31 V above the other three"}


def test_less_friction_is_below():
    models = _modules(Module1={"kS": 0.41}, Module2={"kS": 0.42}, Module3={"kS": 0.43})
    assert _differing(models) == {"Module0": "friction 0.32 V below the other three"}


@pytest.mark.parametrize(
    "fields, words",
    [
        ({"delay_s": 0.03}, "responds 30 ms later than the other three"),
        ({"gain_scale": 0.96}, "velocity reads 4.0% low against the other three (wheel radius, gear ratio or encoder)"),
        ({"inertia_scale": 1.3}, "inertia (kA) 30% above the other three"),
        ({"kV": 0.14}, "speed-proportional loss (kV) 12% above the other three"),
        ({"limit_v": 4.0}, "torque-producing voltage capped 8 V lower than the other three"),
        ({"accel_limit": 200.0}, "acceleration capped at 200 rad/s^2, where the other three are not"),
        ({"backlash_width": 0.05}, "backlash 0.05 rad wider than the other three"),
    ],
)
def test_each_kind_of_difference_is_said_in_words(fields, words):
    assert _differing(_modules(Module1=fields)) == {"Module1": words}


def test_two_against_two_has_no_odd_one_out():
    models = _modules(Module2={"kS": 0.4}, Module3={"kS": 0.4})
    assert _differing(models) == {}


def test_differences_inside_the_band_are_not_material():
    assert _differing(_modules(Module2={"kS": 0.14}, Module1={"delay_s": 0.006})) == {}


def test_fewer_than_three_modules_cannot_be_compared():
    with pytest.raises(ValueError, match="at least 3"):
        compare_modules({"Module0": BASE, "Module1": BASE}, "rad")


def test_values_are_kept_for_the_report():
    comparison = compare_modules(_modules(Module2={"kS": 0.42}), "rad")
    assert comparison[2].values["kS"] == pytest.approx(0.42)
    assert math.isinf(comparison[2].values["accel_limit"])


def test_the_comparison_is_pure():
    import subprocess
    import sys

    code = (
        "import sys; import physics_core.mismatch.swerve; "
        "bad = [m for m in sys.modules if m in ('ntcore', 'structlog') or m.startswith('physics_core.adapters') "
        "or m.startswith('physics_core.tools')]; print(','.join(bad)); sys.exit(1 if bad else 0)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
