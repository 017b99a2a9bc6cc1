"""Compare two ``physics-core validate --json`` results scenario for scenario, for deploy/check.sh
(x86 against arm64): the same scenarios in the same order, the same pass/fail, and every metric
equal within rounding (relative 1e-6: the two architectures' libm and fused multiply-adds may
differ in the last bits, never in a figure a person reads).

    python deploy/compare_validate.py X86.json ARM64.json
"""

from __future__ import annotations

import json
import math
import sys

REL_TOL = 1e-6
ABS_TOL = 1e-9


def differences(reference: dict, other: dict) -> list[str]:
    """One line per disagreement; empty when the two results agree."""
    found = []
    if reference.get("all_passed") != other.get("all_passed"):
        found.append(f"all_passed: {reference.get('all_passed')} vs {other.get('all_passed')}")
    names_a = [s["name"] for s in reference["scenarios"]]
    names_b = [s["name"] for s in other["scenarios"]]
    if names_a != names_b:
        return found + [f"scenarios differ: {names_a} vs {names_b}"]
    for a, b in zip(reference["scenarios"], other["scenarios"]):
        if a["passed"] != b["passed"]:
            found.append(f"{a['name']}: passed {a['passed']} vs {b['passed']}")
        if set(a["metrics"]) != set(b["metrics"]):
            found.append(f"{a['name']}: metrics {sorted(a['metrics'])} vs {sorted(b['metrics'])}")
            continue
        for key, value in a["metrics"].items():
            theirs = b["metrics"][key]
            if isinstance(value, (int, float)) and isinstance(theirs, (int, float)):
                if not math.isclose(value, theirs, rel_tol=REL_TOL, abs_tol=ABS_TOL):
                    found.append(f"{a['name']}: {key} {value!r} vs {theirs!r}")
            elif value != theirs:
                found.append(f"{a['name']}: {key} {value!r} vs {theirs!r}")
    return found


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: compare_validate.py X86.json ARM64.json", file=sys.stderr)
        return 2
    with open(argv[0]) as a, open(argv[1]) as b:
        reference, other = json.load(a), json.load(b)
    found = differences(reference, other)
    for line in found:
        print(line)
    if found:
        return 1
    metrics = sum(len(s["metrics"]) for s in reference["scenarios"])
    largest = max(
        (abs(x - y) / max(abs(x), abs(y), 1e-300)
         for s, t in zip(reference["scenarios"], other["scenarios"])
         for x, y in ((s["metrics"][k], t["metrics"][k]) for k in s["metrics"])
         if isinstance(x, (int, float)) and isinstance(y, (int, float)) and x != y),
        default=0.0,
    )
    passed = sum(s["passed"] for s in reference["scenarios"])
    print(f"{len(reference['scenarios'])} scenarios ({passed} passed on both), {metrics} metrics, largest relative difference {largest:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
