#!/usr/bin/env python3
"""Structure-aware mutation fuzzing of the shipped input files through the command line.

The libFuzzer targets (run.sh) feed bytes to the JSON readers; this feeds *valid-looking*
documents to the whole program: each shipped scene, trajectory and experiment, with one to
three of its values replaced (a number scaled by 10^k, negated or set to an extreme, a key
deleted, an array grown or shrunk, a value of the wrong type), run through `imp episode` or
`imp learn`, and the checkpoints of finished runs (DHC, CMA-ES, BOBYQA, independent runs) through
`imp learn --resume`. Every run must end with one of the program's documented exit codes and must not
die by a signal, abort ("terminate called") or hang. It found an experiment output with an
empty `joints` list that aborted `imp learn` and `imp-learner`, and log-scale ranges whose
upper / lower overflows (every gain infinite, a budget of failed episodes), and a CMA-ES
checkpoint with a short covariance row that `--resume` reported as a failure (exit 1) instead
of naming the field.

The mutations come from a seeded generator: the same seed and count give the same documents,
so a failure seen once is seen again (the failing document is kept in --keep).

  tests/fuzz/mutate_inputs.py --imp build/services/cli/imp [--count N] [--seed S] [--kind K]
"""
import argparse
import copy
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))

# The trajectory each scene is run with, and the reverse: a scene alone falls back to random
# joint targets, which a scene with a partner refuses before it does anything interesting.
SCENE_TRAJECTORY = {
    "paper-config1.json": "paper-config1.json",
    "paper-config2.json": "paper-config2.json",
    "paper-config3.json": "paper-config3.json",
    "match-1dof-body.json": "match-1dof.json",
    "match-3link.json": "match-3link.json",
    "nonstationary-1dof.json": "nonstationary-steps.json",
    "openmanipulator-x.json": None,
    "stiffness-steps-1dof.json": "match-1dof.json",
}
TRAJECTORY_SCENE = {
    "paper-config1.json": "paper-config1.json",
    "paper-config2.json": "paper-config2.json",
    "paper-config3.json": "paper-config3.json",
    "match-1dof.json": "match-1dof.json",
    "match-3link.json": "match-3link.json",
    "nonstationary-chirp.json": "nonstationary-1dof.json",
    "nonstationary-steps.json": "nonstationary-1dof.json",
    "nonstationary-steps-slow.json": "nonstationary-1dof.json",
}
# Exit codes each command documents (--help, README): anything else is a finding.
ALLOWED = {"episode": {0, 1, 2}, "learn": {0, 2, 3}}

EXTREMES = [0, -1, 1, 2, 1e308, -1e308, 1e-308, 5e-324, 2**63, 2**64 + 5, -2**63, 1e9, 0.5,
            "x", "", None, True, False, [], {}, [1e308] * 3, list(range(1000)), [[[[]]]],
            "../../../../etc/passwd", "\u0000", "nan"]


def paths(doc, at=()):
    yield at, doc
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from paths(v, at + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from paths(v, at + (i,))


def parent_of(doc, at):
    for step in at[:-1]:
        doc = doc[step]
    return doc


def mutate(rng, doc):
    doc = copy.deepcopy(doc)
    for _ in range(rng.choice([1, 1, 1, 2, 3])):
        inner = [p for p in paths(doc) if p[0]]
        if not inner:  # everything deleted already: an empty document is a mutation too
            break
        at, value = rng.choice(inner)
        parent, key = parent_of(doc, at), at[-1]
        r = rng.random()
        if r < 0.15:
            del parent[key]
        elif isinstance(value, (int, float)) and not isinstance(value, bool) and r < 0.6:
            parent[key] = rng.choice([value * 10.0 ** rng.randint(-12, 12), -value, value + 1,
                                      0, value * 1.0000001])
        elif isinstance(value, list) and value and r < 0.5:
            grown = copy.deepcopy(value)
            if rng.random() < 0.5:
                grown.append(copy.deepcopy(rng.choice(value)))
            else:
                grown.pop(rng.randrange(len(grown)))
            parent[key] = grown
        else:
            parent[key] = copy.deepcopy(rng.choice(EXTREMES))
    return doc


def load(path):
    with open(path) as f:
        return json.load(f)


def inlined_experiment(path):
    """The experiment with its scene and trajectory files inlined, so that mutations reach
    inside them too and the document can be written anywhere."""
    e = load(path)
    for key in ("scene", "trajectory"):
        if isinstance(e.get(key), str):
            e[key] = load(os.path.join(os.path.dirname(path), e[key]))
    return e


# Runs whose checkpoints are mutated: (label, experiment, optimizer override).
CHECKPOINT_RUNS = [
    ("dhc", "config1-kp.json", None),
    ("cmaes", "config1-kp-cmaes.json", None),
    ("bobyqa", "config1-kp.json", {"algorithm": "bobyqa"}),
    ("dhc-4-runs", "config1-kp.json", {"algorithm": "dhc", "parameters": {"independent_runs": 4}}),
]


def finished_runs(imp, work):
    """One short run per CHECKPOINT_RUNS entry, run to its budget: {label: run directory}."""
    runs = {}
    for label, name, optimizer in CHECKPOINT_RUNS:
        e = inlined_experiment(os.path.join(ROOT, "deploy/experiments", name))
        if optimizer:
            e["optimizer"] = optimizer
        e["name"] = label
        path = os.path.join(work, f"base-{label}.json")
        with open(path, "w") as f:
            json.dump(e, f)
        out = os.path.join(work, "bases", label)
        subprocess.run([imp, "learn", path, "--budget", "40", "--quiet", "--out", out],
                       check=True, capture_output=True)
        (run,) = os.listdir(out)
        run = os.path.join(out, run)
        # A completed run is not resumed at all; marked interrupted, its checkpoint is read and
        # restored, and the resume ends at once (nothing of the budget is left).
        summary_path = os.path.join(run, "summary.json")
        summary = load(summary_path)
        summary["status"] = "interrupted"
        with open(summary_path, "w") as f:
            json.dump(summary, f)
        runs[label] = run
    return runs


def cases(kind, imp=None, work=None):
    """(label, document, command builder) for every shipped file of the kind."""
    out = []
    if kind == "scene":
        for name, traj in sorted(SCENE_TRAJECTORY.items()):
            extra = ["--trajectory", os.path.join(ROOT, "deploy/trajectories", traj)] if traj else []
            out.append((name, load(os.path.join(ROOT, "deploy/scenes", name)),
                        lambda f, extra=extra: ["episode", "--scene", f] + extra))
    elif kind == "trajectory":
        for name, scene in sorted(TRAJECTORY_SCENE.items()):
            extra = ["--scene", os.path.join(ROOT, "deploy/scenes", scene)]
            out.append((name, load(os.path.join(ROOT, "deploy/trajectories", name)),
                        lambda f, extra=extra: ["episode", "--trajectory", f] + extra))
    elif kind == "checkpoint":
        for label, run in sorted(finished_runs(imp, work).items()):
            def resume(f, run=run):
                copy_dir = f[:-len(".json")]
                shutil.copytree(run, copy_dir)
                shutil.move(f, os.path.join(copy_dir, "checkpoint.json"))
                return ["learn", "--resume", copy_dir, "--quiet"]
            out.append((label, load(os.path.join(run, "checkpoint.json")), resume))
    else:
        folder = os.path.join(ROOT, "deploy/experiments")
        for name in sorted(os.listdir(folder)):
            if not name.endswith(".json") or name.startswith("real-arm"):  # needs the arm
                continue
            out.append((name, inlined_experiment(os.path.join(folder, name)),
                        # A run directory of its own (removed with the document's): names
                        # are <name>-<second>, and a few hundred in one second run out of them.
                        lambda f: ["learn", f, "--budget", "3", "--quiet", "--out", f[:-len(".json")]]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--imp", required=True, help="the imp executable")
    ap.add_argument("--count", type=int, default=150, help="mutated documents per kind")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--kind", choices=["scene", "trajectory", "experiment", "checkpoint", "all"],
                    default="all")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds one run may take")
    ap.add_argument("--keep", default=None, help="directory for failing documents (default: a temporary one)")
    a = ap.parse_args()
    kinds = ["scene", "trajectory", "experiment", "checkpoint"] if a.kind == "all" else [a.kind]
    keep = a.keep or tempfile.mkdtemp(prefix="imp-mutate-findings-")
    findings = 0
    with tempfile.TemporaryDirectory(prefix="imp-mutate-") as work:
        for kind in kinds:
            rng = random.Random(f"{a.seed}/{kind}")
            base = cases(kind, a.imp, work)
            codes = {}
            for i in range(a.count):
                label, doc, command = rng.choice(base)
                mutated = mutate(rng, doc)
                path = os.path.join(work, f"{kind}-{i}.json")
                with open(path, "w") as f:
                    json.dump(mutated, f)
                argv = [a.imp] + command(path)
                try:
                    p = subprocess.run(argv, capture_output=True, text=True, errors="replace",
                                       timeout=a.timeout)
                    rc, err = p.returncode, p.stderr
                except subprocess.TimeoutExpired:
                    rc, err = "timeout", ""
                codes[rc] = codes.get(rc, 0) + 1
                if rc not in ALLOWED[argv[1]] or "terminate called" in err:
                    findings += 1
                    kept = os.path.join(keep, f"{kind}-{i}.json")
                    os.makedirs(keep, exist_ok=True)
                    with open(kept, "w") as f:
                        json.dump(mutated, f, indent=1)
                    tail = err.strip().splitlines()[-1:] or [""]
                    print(f"FINDING {kind} #{i} (from {label}): exit {rc}: {tail[0][:300]}\n"
                          f"  document: {kept}\n  command: {' '.join(argv[1:2])} ...", flush=True)
                if os.path.exists(path):
                    os.remove(path)
                shutil.rmtree(path[:-len(".json")], ignore_errors=True)
            summary = ", ".join(f"exit {k}: {v}" for k, v in sorted(codes.items(), key=str))
            print(f"{kind}: {a.count} mutated documents ({summary})", flush=True)
    if findings:
        print(f"{findings} finding(s); documents kept in {keep}")
        return 1
    print("no finding")
    return 0


if __name__ == "__main__":
    sys.exit(main())
