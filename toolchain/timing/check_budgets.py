#!/usr/bin/env python3
"""CI gate on deterministic numbers: the instruction counts of step_cost.json (target replay
under QEMU -icount) against the committed budgets (toolchain/budgets/instructions.json).
Never gates on wall time.

  check_budgets.py --budgets B.json --cost step_cost/<scenario>.json [--expect-fail]

Budget file: {"<scenario>": {"step": N, "total": M}, ...}; every phase listed is checked
against the measured max. A scenario without a budget is a failure (new controllers must
be budgeted). --expect-fail inverts the exit status (the test that proves the gate bites).
"""
import argparse
import json
import sys


def check(budgets, cost):
    scen = cost["scenario"]
    if scen not in budgets:
        return [f"no budget for scenario {scen} in the budgets file"]
    errs = []
    for phase, limit in budgets[scen].items():
        if phase.startswith("_"):
            continue
        m = cost[phase]["max"]
        if m > limit:
            errs.append(f"OVER BUDGET {scen} {phase}: max {m} instructions > budget {limit}"
                        f" (period {cost[phase]['max_at_period']})")
        else:
            print(f"PASS {scen} {phase}: max {m} instructions <= budget {limit} ({100.0 * m / limit:.1f} %)")
    if not cost.get("identical_runs", False):
        errs.append(f"{scen}: replays were not identical; counts are not deterministic")
    return errs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--budgets", required=True)
    ap.add_argument("--cost", required=True)
    ap.add_argument("--expect-fail", action="store_true")
    a = ap.parse_args()
    try:
        with open(a.budgets) as f:
            budgets = json.load(f)
        with open(a.cost) as f:
            cost = json.load(f)
    except OSError as e:
        print(f"cannot read: {e}")
        sys.exit(2)
    errs = check(budgets, cost)
    for e in errs:
        print(e)
    failed = bool(errs)
    if a.expect_fail:
        print("gate failed as expected" if failed else "gate PASSED but was expected to fail")
        sys.exit(0 if failed else 1)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
