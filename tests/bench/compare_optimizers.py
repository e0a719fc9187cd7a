#!/usr/bin/env python3
"""Benchmark (not a test): best value against episodes for DHC, BOBYQA and CRS2_LM on one
experiment (default: configuration 1 learning kp), same budget and seeds, side by side.

Usage: tests/bench/compare_optimizers.py [--imp build/services/cli/imp]
           [--experiment deploy/experiments/config1-kp.json] [--budget 300] [--seeds 5]
           [--out runs/bench/optimizers]
Writes <out>/best_vs_episodes.png (gnuplot) and <out>/table.md, and prints the table:
median over seeds of the best value after 25/50/100/all episodes, and episodes to reach
99% of the best value any run found.
"""
import argparse, csv, json, os, shutil, statistics, subprocess, sys

ALGORITHMS = ["dhc", "bobyqa", "crs2_lm"]


def best_curve(run_dir):
    with open(os.path.join(run_dir, "evaluations.csv")) as f:
        rows = list(csv.DictReader(f))
    return [float(r["best_value"]) for r in rows]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--imp", default=os.path.join(root, "build/services/cli/imp"))
    p.add_argument("--experiment", default=os.path.join(root, "deploy/experiments/config1-kp.json"))
    p.add_argument("--budget", type=int, default=300)
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--out", default=os.path.join(root, "runs/bench/optimizers"))
    a = p.parse_args()
    if not os.access(a.imp, os.X_OK):
        sys.exit(f"compare_optimizers.py: {a.imp} not found: build first (deploy/setup.sh)")
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    goal = json.load(open(a.experiment)).get("objective", "mean_elastic_energy")
    maximize = not (goal == "tracking_error" or (isinstance(goal, dict) and goal.get("goal") == "minimize"))

    curves = {}
    for alg in ALGORITHMS:
        curves[alg] = []
        for seed in range(1, a.seeds + 1):
            parent = os.path.join(a.out, f"{alg}-{seed}")
            os.makedirs(parent)
            subprocess.run([a.imp, "learn", a.experiment, "--algorithm", alg, "--budget", str(a.budget),
                            "--seed", str(seed), "--out", parent, "--quiet"],
                           check=True, stdout=subprocess.DEVNULL)
            run = os.path.join(parent, os.listdir(parent)[0])
            curves[alg].append(best_curve(run))
            print(f"{alg} seed {seed}: best {curves[alg][-1][-1]:.6g}", file=sys.stderr)

    overall = (max if maximize else min)(c[-1] for cs in curves.values() for c in cs)
    def reached(c):
        for i, v in enumerate(c):
            if (v >= overall - 0.01 * abs(overall)) if maximize else (v <= overall + 0.01 * abs(overall)):
                return i + 1
        return None

    marks = [m for m in (25, 50, 100) if m < a.budget] + [a.budget]
    lines = ["| algorithm | " + " | ".join(f"best after {m}" for m in marks) +
             " | episodes to 99% of the best (median, runs reaching it) |",
             "|---|" + "---|" * (len(marks) + 1)]
    with open(os.path.join(a.out, "median_best.dat"), "w") as dat:
        dat.write("# episode " + " ".join(ALGORITHMS) + "\n")
        for i in range(a.budget):
            vals = [statistics.median(c[min(i, len(c) - 1)] for c in curves[alg]) for alg in ALGORITHMS]
            dat.write(f"{i + 1} " + " ".join(f"{v:.17g}" for v in vals) + "\n")
    for alg in ALGORITHMS:
        cells = [f"{statistics.median(c[min(m, len(c)) - 1] for c in curves[alg]):.4g}" for m in marks]
        hits = [r for r in (reached(c) for c in curves[alg]) if r is not None]
        to99 = f"{statistics.median(hits):.0f} ({len(hits)}/{a.seeds})" if hits else f"- (0/{a.seeds})"
        lines.append(f"| {alg} | " + " | ".join(cells) + f" | {to99} |")
    table = "\n".join(lines)
    header = (f"{os.path.basename(a.experiment)}: median over {a.seeds} seeds of the best "
              f"{'(max)' if maximize else '(min)'} objective, budget {a.budget} episodes\n\n")
    open(os.path.join(a.out, "table.md"), "w").write(header + table + "\n")
    print(header + table)

    if shutil.which("gnuplot"):
        png = os.path.join(a.out, "best_vs_episodes.png")
        script = (f"set terminal pngcairo size 900,500 noenhanced\nset output '{png}'\n"
                  f"set title 'best value against episodes (median of {a.seeds} seeds)'\n"
                  "set xlabel 'episodes'\nset ylabel 'best objective'\nset grid\nset key bottom right\n"
                  "plot " + ", ".join(f"'{a.out}/median_best.dat' using 1:{k + 2} with lines lw 2 title '{alg}'"
                                      for k, alg in enumerate(ALGORITHMS)) + "\n")
        subprocess.run(["gnuplot"], input=script.encode(), check=True)
        print(f"\nplot: {png}")
    else:
        print("\ngnuplot not found: no PNG (deploy/setup.sh installs gnuplot-nox)")


if __name__ == "__main__":
    main()
