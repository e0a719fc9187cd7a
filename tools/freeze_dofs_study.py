#!/usr/bin/env python3
"""Regenerates the freezing-DOFs table of docs/non-stationary.md (issue 11 item 7).

Learns kp and kd of all three joints of the paper's arm on match-3link
(deploy/experiments/match-3link-all.json, energy transferred) with DHC, block by block (one
joint's two gains at a time, the other joints frozen at their current best, 50 evaluations
per visit) and all at once, from the same seeded start, 600 evaluations each, optimizer
seeds 1-10, and counts the evaluations each needs to get within 1% of the best value any run
found.

  tools/freeze_dofs_study.py [--study build/services/learner/imp-study] [--json FILE]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--study", default=os.path.join(ROOT, "build", "services", "learner", "imp-study"))
    ap.add_argument("--json", help="keep imp-study's JSON here (default: a temporary file)")
    ap.add_argument("--reuse", action="store_true", help="read --json instead of running")
    args = ap.parse_args()
    path = args.json or os.path.join(tempfile.mkdtemp(), "blockwise.json")
    if not (args.reuse and os.path.exists(path)):
        cmd = [args.study, "blockwise", os.path.join(ROOT, "deploy", "experiments", "match-3link-all.json"),
               "--blocks", "0,1;2,3;4,5", "--budget", "600", "--per-block", "50", "--seeds", "1-10",
               "--tolerance", "1", "--json", path]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=7200)
        if done.returncode != 0:
            sys.exit(f"failed: {' '.join(cmd)}\n{done.stderr}")
    with open(path) as f:
        d = json.load(f)
    print(f"target: {d['target']:.5g} J (within {d['tolerance_percent']:g}% of the best, {d['best']:.5g} J)")
    print()
    print("| seed | all at once: evaluations | block by block: evaluations | best J (all) | best J (blocks) |")
    print("|---|---|---|---|---|")
    shown = lambda e: str(e) if e else "not reached"
    value = lambda v: "no finite value" if v is None else f"{v:.5g}"
    for r in d["rows"]:
        print(f"| {r['seed']} | {shown(r['all_evaluations'])} | {shown(r['blocks_evaluations'])} | "
              f"{value(r['all_best'])} | {value(r['blocks_best'])} |")
    print()
    for key, label in (("all_evaluations", "all at once"), ("blocks_evaluations", "block by block")):
        reached = [r[key] for r in d["rows"] if r[key]]
        n = len(d["rows"])
        if reached:
            worst = "not reached" if len(reached) < n else f"{max(reached)} evaluations"
            print(f"- {label}: reached in {len(reached)} of {n}; median {statistics.median(reached):g} "
                  f"evaluations over the runs that reached it; worst: {worst}")
        else:
            print(f"- {label}: reached in 0 of {n}")


if __name__ == "__main__":
    main()
