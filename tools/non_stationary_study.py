#!/usr/bin/env python3
"""Regenerates the tables of docs/non-stationary.md (issue 11 items 3 and 6).

Runs build/services/learner/imp-study (or --study PATH):
  heldout: the network policy, trained on the mean over training seeds 1-4, against the best
           constant impedance of a 25 x 25 grid chosen on the same seeds, on held-out seeds
           101-110, for the chirp and the step partner, three network set-ups; and against
           that constant refined off the grid by DHC;
  online:  online learning against episodic learning at the same simulated time, on the slow
           step partner, trajectory seeds 1-5;
  stiffness: as heldout, on the partner whose spring stiffness steps (scene
           stiffness-steps-1dof: the seed draws the step times), four network set-ups, the
           refined constant, and stationary controls (the spring held at each phase's k).
Prints Markdown tables; every run's numbers go to OUT_DIR/*.json.

  tools/non_stationary_study.py [--study build/services/learner/imp-study] [--out runs/non-stationary]
      [--only heldout|online|stiffness] [--reuse]
"""
import argparse
import json
import math
import os
import re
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

STIFFNESS_NETWORKS = [
    ("network", False, "phase, joint error and velocity, interaction force, spring energy; DHC from a random start"),
    ("network", True, "phase, joint error and velocity, interaction force, spring energy; DHC from the grid's constant"),
    ("joints", False, "joint error and velocity; DHC from a random start"),
    ("phase", True, "phase estimate only; DHC from the grid's constant"),
    # The bias-only policy itself, refined by DHC from the grid's best node: the best constant
    # between the grid's nodes (the grid's spacing is 21% in kp and kd).
    ("constant", True, "no inputs (a constant refined off the grid); DHC from the grid's constant"),
]

# Stationary controls: the step partner's scene with its spring held at one phase's stiffness.
STIFFNESS_CONTROLS = (20, 5, 12)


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


def heldout(study, out, partner, network, warm, prefix="nonstationary"):
    # The frequency studies keep their file names; others carry their prefix.
    tag = partner if prefix == "nonstationary" else f"{prefix}-{partner}"
    name = f"heldout-{tag}-{network}{'-warm' if warm else ''}.json"
    path = os.path.join(out, name)
    cmd = [study, "heldout", "--network", os.path.join(EXP, f"{prefix}-{partner}-{network}.json"),
           "--constant", os.path.join(EXP, f"{prefix}-{partner}-constant.json"),
           "--train", "1-4", "--test", "101-110", "--grid", "25", "--json", path]
    if warm:
        cmd.append("--warm-start")
    run(cmd, path)
    with open(path) as f:
        return json.load(f)


def linear_headroom(c, stiffnesses=(20.0, 5.0, 12.0), durations=(3.5, 5.0, 3.5)):
    """The closed form's steady-state energy (docs/impedance-matching.md) of the phase-by-phase
    match over the best constant impedance (a fine grid), for the step partner with damper c:
    one link J = 1/3 + 0.01/12 kg m^2, L = 1 m, X = 0.05 m at 1.5 Hz; the phases' mean lengths."""
    J, L, X, w = 1.0 / 3.0 + 0.01 / 12.0, 1.0, 0.05, 3.0 * math.pi

    def power(kp, kd, k):
        t0 = L * (k + 1j * w * c) * X
        zs = L * L * (c + k / (1j * w))
        za = kd + 1j * w * J + kp / (1j * w)
        return 0.5 * za.real * abs(t0) ** 2 / abs(zs + za) ** 2

    best = max(sum(d * power(1.0 * 100.0 ** (i / 199), 0.1 * 100.0 ** (j / 119), k)
                   for k, d in zip(stiffnesses, durations))
               for i in range(200) for j in range(120))
    match = sum(d * power(J * w * w - k * L * L, c * L * L, k) for k, d in zip(stiffnesses, durations))
    return match / best - 1.0


def oracle_energies(science_test):
    """Per held-out seed, the energy of the oracle that switches to each phase's match at the
    drawn step times, as science_test StiffnessChange prints it; {} without the binary."""
    if not os.path.exists(science_test):
        print(f"no {science_test}: the oracle's column is left out", file=sys.stderr)
        return {}
    done = subprocess.run([science_test, "--gtest_filter=StiffnessChange.Following*"],
                          capture_output=True, text=True, timeout=600)
    out = {}
    for m in re.finditer(r"seed (\d+): following the match ([0-9.eE+-]+) J", done.stdout):
        out[int(m.group(1))] = float(m.group(2))
    return out


def stiffness_control(study, out, k, network):
    """The warm-started `network` (or the refined constant) against the grid's best constant on
    the step partner's scene with the spring fixed at k N/m (no modulation: every seed is the
    same episode, so one training and one test seed)."""
    ctl = os.path.join(os.path.abspath(out), "controls")
    os.makedirs(ctl, exist_ok=True)
    with open(os.path.join(ROOT, "deploy", "scenes", "stiffness-steps-1dof.json")) as f:
        scene = json.load(f)
    del scene["partner"]["spring_modulation"]
    scene["partner"]["stiffness"] = k
    scene["name"] = f"stiffness-fixed-{k}"
    scene_path = os.path.join(ctl, f"stiffness-fixed-{k}.json")
    with open(scene_path, "w") as f:
        json.dump(scene, f, indent=2)
    paths = {}
    for kind in ("constant", network):
        with open(os.path.join(EXP, f"stiffness-steps-{kind}.json")) as f:
            exp = json.load(f)
        exp["scene"] = scene_path
        exp["trajectory"] = os.path.join(ROOT, "deploy", "trajectories", "match-1dof.json")
        paths[kind] = os.path.join(ctl, f"stiffness-fixed-{k}-{kind}.json")
        with open(paths[kind], "w") as f:
            json.dump(exp, f, indent=2)
    path = os.path.join(out, f"heldout-stiffness-fixed-{k}-{network}-warm.json")
    run([study, "heldout", "--network", paths[network], "--constant", paths["constant"],
         "--train", "1", "--test", "101", "--grid", "25", "--warm-start", "--json", path], path)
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
    ap.add_argument("--only", choices=["heldout", "online", "stiffness"], help="run one of the studies")
    ap.add_argument("--science-test", default=os.path.join(ROOT, "build", "tests", "unit", "science", "science_test"),
                    help="for the stiffness study's oracle (StiffnessChange)")
    ap.add_argument("--reuse", action="store_true", help="keep the JSON files already in --out")
    args = ap.parse_args()
    global REUSE
    REUSE = args.reuse
    os.makedirs(args.out, exist_ok=True)

    if args.only in (None, "heldout"):
        print("| partner | network | train mean (J) | constant's train mean (J) | margin on held-out seeds: median | worst | best | vs the best constant per seed: median | worst |")
        print("|---|---|---|---|---|---|---|---|---|")
        against_refined = []
        for partner in ("chirp", "steps"):
            # The bias-only policy refined by DHC from the grid's best node: the best constant
            # between the grid's nodes (65-76% apart in kp and kd where the optima lie).
            refined = {r["seed"]: r["network"]
                       for r in heldout(args.study, args.out, partner, "constant", True)["rows"]}
            for network, warm, label in NETWORKS:
                d = heldout(args.study, args.out, partner, network, warm)
                m, mh = d["margin_percent"], d["margin_vs_hindsight_percent"]
                print(f"| {partner} | {label} ({len(d['network_weights'])} weights) | "
                      f"{d['network_train_mean']:.4f} | {d['constant_train_mean']:.4f} | "
                      f"{m['median']:+.1f}% | {m['worst']:+.1f}% | {m['best']:+.1f}% | "
                      f"{mh['median']:+.1f}% | {mh['worst']:+.1f}% |")
                v = [100.0 * (r["network"] / refined[r["seed"]] - 1.0) for r in d["rows"]]
                against_refined.append(f"- {partner}, {label}: against the refined constant: median "
                                       f"{statistics.median(v):+.1f}%, worst {min(v):+.1f}%, best {max(v):+.1f}%")
        print()
        print("\n".join(against_refined))
        print()

    if args.only in (None, "stiffness"):
        print("| network | train mean (J) | constant's train mean (J) | constant (kp, kd) | margin on held-out seeds: median | worst | best | vs the best constant per seed: median | worst | best |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        runs = []
        for network, warm, label in STIFFNESS_NETWORKS:
            d = heldout(args.study, args.out, "steps", network, warm, prefix="stiffness")
            runs.append((label, d))
            m, mh = d["margin_percent"], d["margin_vs_hindsight_percent"]
            c = d["constant_impedance"][0]
            print(f"| {label} ({len(d['network_weights'])} weights) | "
                  f"{d['network_train_mean']:.4f} | {d['constant_train_mean']:.4f} | "
                  f"{c['kp']:.3g}, {c['kd']:.3g} | "
                  f"{m['median']:+.1f}% | {m['worst']:+.1f}% | {m['best']:+.1f}% | "
                  f"{mh['median']:+.1f}% | {mh['worst']:+.1f}% | {mh['best']:+.1f}% |")
        print()
        # Against the refined constant (the last set-up), seed by seed.
        refined = {r["seed"]: r["network"] for r in runs[-1][1]["rows"]}
        oracle = oracle_energies(args.science_test)
        for label, d in runs[:-1]:
            v = [100.0 * (r["network"] / refined[r["seed"]] - 1.0) for r in d["rows"]]
            line = (f"- {label}: against the refined constant on the held-out seeds: median "
                    f"{statistics.median(v):+.1f}%, worst {min(v):+.1f}%, best {max(v):+.1f}%")
            if oracle and all(r["seed"] in oracle for r in d["rows"]):
                share = [(r["network"] - refined[r["seed"]]) / (oracle[r["seed"]] - refined[r["seed"]])
                         for r in d["rows"]]
                line += (f"; of the oracle's gain: median {statistics.median(share):.2f}, "
                         f"worst {min(share):.2f}, best {max(share):.2f}")
            print(line)
        if oracle:
            o = [100.0 * (oracle[s] / refined[s] - 1.0) for s in refined if s in oracle]
            print(f"- the oracle (each phase's match at the drawn step times) against the refined "
                  f"constant: median {statistics.median(o):+.1f}%, worst {min(o):+.1f}%, best {max(o):+.1f}%")
        print(f"- linear model, steady state: the phase-by-phase match over the best constant: "
              f"{100 * linear_headroom(0.5):+.1f}% with c = 0.5 N s/m, {100 * linear_headroom(2.0):+.1f}% with c = 2")
        print()
        print("| spring held at (N/m) | grid's best constant (J) | constant (kp, kd) | refined constant: margin | network, DHC from the grid's constant: margin | network against the refined constant |")
        print("|---|---|---|---|---|---|")
        for k in STIFFNESS_CONTROLS:
            n = stiffness_control(args.study, args.out, k, "network")
            c = stiffness_control(args.study, args.out, k, "constant")
            imp = n["constant_impedance"][0]
            print(f"| {k} | {n['constant_train_mean']:.4f} | {imp['kp']:.3g}, {imp['kd']:.3g} | "
                  f"{c['margin_percent']['median']:+.1f}% | {n['margin_percent']['median']:+.1f}% | "
                  f"{100.0 * (n['rows'][0]['network'] / c['rows'][0]['network'] - 1.0):+.1f}% |")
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
