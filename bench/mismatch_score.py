"""Score ``physics-core mismatch`` on the concealed-effect benchmark (``bench/mismatch_cases.py``).

Prints, over all cases: the share where the named effects are exactly the ones present, each
parameter's error, the held-out RMSE improvement where an effect exists, and the false findings on
the controls, against the targets (names >= 90 %, parameters within 15 %, improvement >= 50 %,
zero findings on controls). ``python bench/mismatch_score.py [--seed N] [--only NAME ...]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from mismatch_cases import Case, build_cases  # noqa: E402

from physics_core.mismatch.analysis import MismatchResult, analyse  # noqa: E402
from physics_core.mismatch.baseline import identify_baseline  # noqa: E402


def score_case(case: Case) -> tuple[MismatchResult, dict]:
    result = analyse(case.real, identify_baseline(case.sim))
    named = {f.effect for f in result.findings}
    truth = set(case.truth)
    errors: dict[str, float] = {}
    for finding in result.findings:
        if finding.effect in case.truth:
            for key, true_value in case.truth[finding.effect].items():
                errors[f"{finding.effect}.{key}"] = abs(finding.parameters[key] - true_value) / abs(true_value)
    row = {
        "exact": named == truth and not result.indistinguishable,
        "named": sorted(named),
        "lookalikes": [p.effects for p in result.indistinguishable],
        "errors": errors,
        "improvement": result.improvement,
        "false": 0 if truth else len(result.findings) + len(result.indistinguishable),
    }
    return result, row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=6)
    parser.add_argument("--only", nargs="*", default=None, help="case names (substrings) to run")
    args = parser.parse_args(argv)
    cases = build_cases(args.seed)
    if args.only:
        cases = [c for c in cases if any(o in c.name for o in args.only)]
    rows = []
    started = time.perf_counter()
    print(f"{'case':36s} {'present':34s} {'named':34s} {'param err':>10s} {'improve':>8s}")
    for case in cases:
        _result, row = score_case(case)
        rows.append((case, row))
        present = ", ".join(sorted(case.truth)) or "(control)"
        named = ", ".join(row["named"]) or "-"
        if row["lookalikes"]:
            named += " | twins " + "; ".join("/".join(p) for p in row["lookalikes"])
        worst = max(row["errors"].values()) if row["errors"] else float("nan")
        mark = "ok" if (row["exact"] if case.truth else row["false"] == 0) else "WRONG"
        print(f"{case.name:36s} {present:34s} {named:34s} {worst:10.1%} {row['improvement']:8.1%}  {mark}")
    elapsed = time.perf_counter() - started

    effect_rows = [(c, r) for c, r in rows if c.truth]
    control_rows = [(c, r) for c, r in rows if not c.truth]
    exact_share = sum(r["exact"] for _, r in effect_rows) / max(1, len(effect_rows))
    errors = [(name, err) for _, r in effect_rows for name, err in r["errors"].items()]
    within = sum(err <= 0.15 for _, err in errors)
    expected_params = sum(len(keys) for c, _ in effect_rows for keys in c.truth.values())
    improvements = [r["improvement"] for _, r in effect_rows]
    false_findings = sum(r["false"] for _, r in control_rows)
    kinds = sorted({c.kind for c, _ in rows})
    print()
    print(f"cases: {len(effect_rows)} with a concealed effect, {len(control_rows)} controls; kinds: {', '.join(kinds)}")
    print(f"named exactly right: {exact_share:.1%} of effect cases (target >= 90%)"
          f"  {'MET' if exact_share >= 0.9 else 'NOT MET'}")
    if errors:
        worst = max(err for _, err in errors)
        mean = sum(err for _, err in errors) / len(errors)
        print(f"parameters within 15%: {within} of {expected_params} present (found {len(errors)}); "
              f"mean error {mean:.1%}, worst {worst:.1%}  {'MET' if within == expected_params else 'NOT MET'}")
        for name, err in sorted(errors):
            print(f"    {name:36s} {err:6.1%}")
    if improvements:
        print(f"held-out RMSE improvement where an effect exists: min {min(improvements):.1%}, "
              f"mean {sum(improvements) / len(improvements):.1%} (target >= 50%)"
              f"  {'MET' if min(improvements) >= 0.5 else 'NOT MET'}")
    print(f"false findings on controls: {false_findings} (target 0)  {'MET' if false_findings == 0 else 'NOT MET'}")
    print(f"analysis time: {elapsed:.1f} s for {len(rows)} cases")
    return 0


if __name__ == "__main__":
    sys.exit(main())
