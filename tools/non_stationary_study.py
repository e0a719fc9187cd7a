#!/usr/bin/env python3
"""Regenerates the tables of docs/non-stationary.md (issue 11 items 3 and 6).

Runs build/services/learner/imp-study (or --study PATH):
  heldout: the network policy, trained on the mean over training seeds 1-4, against the best
           constant impedance of a 25 x 25 grid chosen on the same seeds, on held-out seeds
           101-110, for the chirp and the step partner, three network set-ups;
  online:  online learning against episodic learning at the same simulated time, on the slow
           step partner, trajectory seeds 1-5.
Prints Markdown tables; every run's numbers go to OUT_DIR/*.json.

  tools/non_stationary_study.py [--study build/services/learner/imp-study] [--out runs/non-stationary]
      [--only heldout|online] [--reuse]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXP = os.path.join(ROOT, "deploy", "experiments")

# The online study's start: weights 0.696 below the centre, kp 5.5 and kd 0.55 (far below the
# 1-2 Hz matches kp 3.2-42.8, kd 2), the start of tests/unit/science's online test.
START = "-0.696,-0.696"

NETWORKS = [
    ("network", False, "phase, frequency, joint error and velocity; DHC from a random start"),
    ("network", True, "phase, frequency, joint error and velocity; DHC from the grid's constant"),
    ("frequency", False, "frequency estimate only; DHC from a random start"),
]


REUSE = False


def run(cmd, path):
    if REUSE and os.path.exists(path):
        print("reusing " + path, file=sys.stderr)
        return ""
    print("+ " + " ".join(cmd), file=sys.stderr)
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
    if done.returncode != 0:
        sys.exit(f"failed ({done.returncode}): {' '.join(cmd)}\n{done.stderr}")
    return done.stdout


def heldout(study, out, partner, network, warm):
    name = f"heldout-{partner}-{network}{'-warm' if warm else ''}.json"
    path = os.path.join(out, name)
    cmd = [study, "heldout", "--network", os.path.join(EXP, f"nonstationary-{partner}-{network}.json"),
           "--constant", os.path.join(EXP, f"nonstationary-{partner}-constant.json"),
           "--train", "1-4", "--test", "101-110", "--grid", "25", "--json", path]
    if warm:
        cmd.append("--warm-start")
    run(cmd, path)
    with open(path) as f:
        return json.load(f)


def online(study, out, seed):
    path = os.path.join(out, f"online-steps-slow-{seed}.json")
    run([study, "online", os.path.join(EXP, "online-steps-slow.json"), "--duration", "240",
         "--window", "1", "--settle", "0.25", "--episode", "12", "--grid", "15",
         "--trajectory-seed", str(seed), "--seed", str(seed), f"--start={START}", "--json", path], path)
    with open(path) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--study", default=os.path.join(ROOT, "build", "services", "learner", "imp-study"))
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "non-stationary"))
    ap.add_argument("--only", choices=["heldout", "online"], help="run one of the two studies")
    ap.add_argument("--reuse", action="store_true", help="keep the JSON files already in --out")
    args = ap.parse_args()
    global REUSE
    REUSE = args.reuse
    os.makedirs(args.out, exist_ok=True)

    if args.only in (None, "heldout"):
        print("| partner | network | train mean (J) | constant's train mean (J) | margin on held-out seeds: median | worst | best | vs the best constant per seed: median | worst |")
        print("|---|---|---|---|---|---|---|---|---|")
        for partner in ("chirp", "steps"):
            for network, warm, label in NETWORKS:
                d = heldout(args.study, args.out, partner, network, warm)
                m, mh = d["margin_percent"], d["margin_vs_hindsight_percent"]
                print(f"| {partner} | {label} ({len(d['network_weights'])} weights) | "
                      f"{d['network_train_mean']:.4f} | {d['constant_train_mean']:.4f} | "
                      f"{m['median']:+.1f}% | {m['worst']:+.1f}% | {m['best']:+.1f}% | "
                      f"{mh['median']:+.1f}% | {mh['worst']:+.1f}% |")
        print()

    if args.only in (None, "online"):
        print("| trajectory seed | start held (W) | online (W) | online, last quarter (W) | episodic (W) | episodic, last quarter (W) | best constant in hindsight (W) |")
        print("|---|---|---|---|---|---|---|")
        ratios = {"online": [], "episodic": [], "online_tail": [], "episodic_tail": []}
        for seed in range(1, 6):
            d = online(args.study, args.out, seed)
            best = d["best_constant_power"]
            print(f"| {seed} | {d['start_power']:.4f} | {d['online_power']:.4f} | "
                  f"{d['online_last_quarter_power']:.4f} | {d['episodic_power']:.4f} | "
                  f"{d['episodic_last_quarter_power']:.4f} | {best:.4f} |")
            ratios["online"].append(d["online_power"] / best)
            ratios["episodic"].append(d["episodic_power"] / best)
            ratios["online_tail"].append(d["online_last_quarter_power"] / best)
            ratios["episodic_tail"].append(d["episodic_last_quarter_power"] / best)
        print()
        for key, values in ratios.items():
            print(f"- {key} / best constant: median {statistics.median(values):.3f}, "
                  f"worst {min(values):.3f}, best {max(values):.3f}")


if __name__ == "__main__":
    main()
