#!/usr/bin/env python3
"""Reruns the experiments behind README.md's result tables and checks the numbers stated there.

The experiments of the tables "What the shipped experiments found" (match-1dof, match-3link:
learned kp, kd) and "The paper's own objective and experiments" (config1-kp ... config3-two-arms:
the best value) run embedded with `imp learn` (seed 1, their default budgets, about a minute
here). Each number the README states is compared with the run's at the precision it is written
in (160.6 J: within 0.05 J; 19.7723: within 0.00005). Deterministic: the same build gives the
same runs, so a mismatch means the README and the code disagree.

  tools/readme_results.py                    # check (exit 1 naming each row that disagrees)
  tools/readme_results.py --write-images     # also copy each run's learning curve and best
                                             # tracking plot to docs/results/ (needs gnuplot)
Options: --imp PATH (default build/services/cli/imp), --readme PATH, --keep DIR (keep the runs).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VALUE_ROWS = ["config1-kp", "config1-pid", "config2-impulse", "config2-pid-impulse", "config3-two-arms"]
GAIN_ROWS = {"match-1dof": "match-1dof (", "match-3link": "match-3link ("}


def stated_tolerance(text):
    """Half a unit of the last digit written: '160.6' -> 0.05, '2016.2' -> 0.05, '-6.97' -> 0.005."""
    digits = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10 ** (-digits)


def readme_rows(readme):
    """{'config1-kp': '160.6', ...} and {'match-1dof': ('19.7723', '2.02304'), ...}."""
    values, gains = {}, {}
    for line in readme.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 4 and cells[0] in VALUE_ROWS:
            m = re.fullmatch(r"(-?[0-9.]+) J", cells[3])
            if not m:
                raise SystemExit(f"README.md: row {cells[0]}: expected the best as '<number> J' in "
                                 f"the fourth column, got '{cells[3]}'")
            values[cells[0]] = m.group(1)
        for name, prefix in GAIN_ROWS.items():
            if cells and cells[0].startswith(prefix) and len(cells) >= 2:
                m = re.fullmatch(r"(-?[0-9.]+), (-?[0-9.]+)", cells[1])
                if not m:
                    raise SystemExit(f"README.md: row {name}: expected 'kp, kd' in the second "
                                     f"column, got '{cells[1]}'")
                gains[name] = (m.group(1), m.group(2))
    missing = [n for n in VALUE_ROWS if n not in values] + [n for n in GAIN_ROWS if n not in gains]
    if missing:
        raise SystemExit(f"README.md: no table row for {', '.join(missing)}")
    return values, gains


def learn(imp, name, out):
    experiment = os.path.join(ROOT, "deploy", "experiments", name + ".json")
    run = subprocess.run([imp, "learn", experiment, "--out", out, "--quiet"],
                         capture_output=True, text=True, timeout=600)
    if run.returncode != 0:
        raise SystemExit(f"imp learn {experiment}: exit {run.returncode}: {run.stderr.strip()[-400:]}")
    dirs = [d for d in os.listdir(out) if d.startswith(name + "-")]
    if len(dirs) != 1:
        raise SystemExit(f"{out}: expected one run directory of {name}, found {dirs}")
    run_dir = os.path.join(out, dirs[0])
    with open(os.path.join(run_dir, "best.json")) as f:
        return run_dir, json.load(f)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--imp", default=os.path.join(ROOT, "build", "services", "cli", "imp"))
    p.add_argument("--readme", default=os.path.join(ROOT, "README.md"))
    p.add_argument("--write-images", action="store_true")
    p.add_argument("--keep", help="keep the run directories here")
    a = p.parse_args()
    if not os.access(a.imp, os.X_OK):
        raise SystemExit(f"{a.imp}: not an executable (build the project, or pass --imp)")
    with open(a.readme) as f:
        values, gains = readme_rows(f.read())
    out = a.keep or tempfile.mkdtemp(prefix="readme-results-")
    os.makedirs(out, exist_ok=True)
    bad = []
    try:
        for name in VALUE_ROWS + list(GAIN_ROWS):
            run_dir, best = learn(a.imp, name, out)
            if name in values:
                stated, got = values[name], best["value"]
                ok = abs(got - float(stated)) <= stated_tolerance(stated) + 1e-12
                print(f"{name}: README {stated} J, run {got:.6g} J {'ok' if ok else 'DIFFERS'}")
            else:
                kp, kd = best["impedance"]["kp"][0], best["impedance"]["kd"][0]
                skp, skd = gains[name]
                ok = (abs(kp - float(skp)) <= stated_tolerance(skp) + 1e-12 and
                      abs(kd - float(skd)) <= stated_tolerance(skd) + 1e-12)
                print(f"{name}: README kp, kd {skp}, {skd}; run {kp:.6g}, {kd:.6g} {'ok' if ok else 'DIFFERS'}")
            if not ok:
                bad.append(name)
            if a.write_images:
                for src, dst in (("learning_curve.png", "learning-curve"), ("best_tracking.png", "best-tracking")):
                    path = os.path.join(run_dir, src)
                    if name in VALUE_ROWS and os.path.exists(path):
                        shutil.copyfile(path, os.path.join(ROOT, "docs", "results", f"{name}-{dst}.png"))
    finally:
        if not a.keep:
            shutil.rmtree(out, ignore_errors=True)
    if bad:
        print(f"README.md disagrees with the runs for: {', '.join(bad)}", file=sys.stderr)
        return 1
    print("README.md's result tables agree with the runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
