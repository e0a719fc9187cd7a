#!/usr/bin/env python3
"""Learned impedance next to its known optimum, and the objective's landscape around it.

Usage: tools/match_report.py RUN_DIR [--imp PATH] [--grid N] [--span F] [--no-plot]

For a run of an impedance-matching experiment (docs/impedance-matching.md: one learned joint's
kp and kd, objective energy_transferred, a scene tools/impedance_match.py can model), prints
the learned gains (RUN_DIR/best.json) next to the analytic optimum of the linearised model
(closed form, steady state, and the discrete episode's optimum at the scene's time step) and
the best cell of a grid of real episodes, then writes RUN_DIR/landscape.dat, landscape.gp and
(with gnuplot on PATH) landscape.png: the energy transferred over ln kp x ln kd, N x N points
spanning the analytic optimum divided and multiplied by F, learned and analytic points marked.
The grid's episodes run with `imp episode` (--imp, default build/services/cli/imp).

A run that is not an impedance-matching experiment is reported as skipped (exit 0). Exit 2:
bad usage or an unreadable run directory; 1: an episode or gnuplot failed.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import impedance_match as im  # noqa: E402


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise SystemExit(f"match_report: {path}: cannot read JSON: {e}") from None


def learned_joint(experiment):
    """The one joint whose kp and kd the policy outputs, or why this is not such a run."""
    objective = experiment.get("objective")
    if isinstance(objective, dict):
        objective = objective.get("type")
    if objective != "energy_transferred":
        return None, "objective is not energy_transferred"
    outs = experiment.get("policy", {}).get("outputs", [])
    if experiment.get("policy", {}).get("inputs"):
        return None, "the policy has inputs (state-dependent impedance)"
    joints = {}
    for o in outs:
        js = o.get("joints")
        if js is None or len(js) != 1:
            return None, "an output group does not name exactly one joint"
        joints.setdefault(o["param"], set()).add(js[0])
    if set(joints) != {"kp", "kd"} or joints["kp"] != joints["kd"] or len(joints["kp"]) != 1:
        return None, "the policy does not learn exactly kp and kd of one joint"
    return next(iter(joints["kp"])), ""


def episode_energy(imp, scene_file, traj_file, kps, kds):
    cmd = [imp, "episode", "--scene", scene_file, "--trajectory", traj_file,
           "--kp", ",".join(repr(k) for k in kps), "--kd", ",".join(repr(k) for k in kds)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
    return json.loads(r.stdout)["energy_transferred"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("run")
    ap.add_argument("--imp", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", "build", "services", "cli", "imp"))
    ap.add_argument("--grid", type=int, default=15, help="points per axis (3..101, default 15)")
    ap.add_argument("--span", type=float, default=3.0,
                    help="the grid spans optimum/F .. optimum*F in each gain (default 3)")
    ap.add_argument("--no-plot", action="store_true", help="print only, no grid")
    args = ap.parse_args()
    if not 3 <= args.grid <= 101 or not 1.0 < args.span <= 1000:
        print("match_report: --grid expects 3..101 and --span a number in (1, 1000]", file=sys.stderr)
        return 2
    experiment = read_json(os.path.join(args.run, "experiment.json"))
    best = read_json(os.path.join(args.run, "best.json"))
    joint, why = learned_joint(experiment)
    if joint is None:
        print(f"match_report: skipped, not an impedance-matching experiment ({why})")
        return 0
    tmp = tempfile.mkdtemp(prefix="match_report.")
    try:
        scene_file = os.path.join(tmp, "scene.json")
        traj_file = os.path.join(tmp, "trajectory.json")
        with open(scene_file, "w") as f:
            json.dump(experiment["scene"], f)
        with open(traj_file, "w") as f:
            json.dump(experiment["trajectory"], f)
        try:
            names = [j.get("name", f"J{i}") for i, j in
                     enumerate(experiment["scene"]["arms"][0]["joints"])]
            pb = im.Problem(scene_file, traj_file, names[joint])
        except (im.ModelError, KeyError, IndexError, TypeError, ValueError) as e:
            print(f"match_report: skipped, the scene has no analytic model ({e})")
            return 0
        kp_l = best["impedance"]["kp"][joint]
        kd_l = best["impedance"]["kd"][joint]
        cf = pb.closed_form()
        start = cf if cf and cf[0] > 0 and cf[1] > 0 else (pb.arm.kp[pb.j], pb.arm.kd[pb.j])
        kp_s, kd_s, _ = im.maximise(pb.power, *start)
        kp_d, kd_d, e_d = im.maximise(lambda a, b: pb.episode_energy(a, b), kp_s, kd_s)
        print(f"impedance matching, joint {names[joint]} of {experiment['name']}:")
        print(f"  learned (best.json):              kp {kp_l:.6g}  kd {kd_l:.6g}  "
              f"energy {best['value']:.6g} J")
        print(f"  optimum, discrete episode model:  kp {kp_d:.6g}  kd {kd_d:.6g}  "
              f"energy {e_d:.6g} J   (learned: kp {100 * (kp_l / kp_d - 1):+.2f}%, "
              f"kd {100 * (kd_l / kd_d - 1):+.2f}%)")
        print(f"  optimum, steady state:            kp {kp_s:.6g}  kd {kd_s:.6g}")
        if cf:
            label = "closed form, others locked:" if pb.arm.n > 1 else "closed form (conjugate):  "
            print(f"  {label}        kp {cf[0]:.6g}  kd {cf[1]:.6g}")
        if args.no_plot:
            return 0
        if not os.access(args.imp, os.X_OK):
            print(f"match_report: {args.imp}: not an executable (give --imp)", file=sys.stderr)
            return 2
        kps0 = list(pb.arm.kp)
        kds0 = list(pb.arm.kd)
        n, span = args.grid, math.log(args.span)
        rows, top = [], None
        for a in range(n):
            kp = kp_d * math.exp(-span + 2 * span * a / (n - 1))
            for b in range(n):
                kd = kd_d * math.exp(-span + 2 * span * b / (n - 1))
                kps, kds = list(kps0), list(kds0)
                kps[joint], kds[joint] = kp, kd
                e = episode_energy(args.imp, scene_file, traj_file, kps, kds)
                rows.append((kp, kd, e))
                if top is None or e > top[2]:
                    top = (kp, kd, e)
            rows.append(None)
        print(f"  grid best ({n}x{n}, x/{args.span:g}):      kp {top[0]:.6g}  kd {top[1]:.6g}  "
              f"energy {top[2]:.6g} J   (cell: x{math.exp(2 * span / (n - 1)):.3f} per step)")
        dat = os.path.join(args.run, "landscape.dat")
        with open(dat, "w") as f:
            f.write("# kp kd energy_transferred (J), imp episode on the run's scene\n")
            for r in rows:
                f.write("\n" if r is None else f"{r[0]!r} {r[1]!r} {r[2]!r}\n")
        marks = os.path.join(args.run, "landscape_points.dat")
        with open(marks, "w") as f:
            f.write(f"{kp_l!r} {kd_l!r} 0 learned\n{kp_d!r} {kd_d!r} 0 optimum\n")
        png = os.path.join(args.run, "landscape.png")
        gp = os.path.join(args.run, "landscape.gp")

        def q(s):
            return "'" + s.replace("'", "''") + "'"
        with open(gp, "w") as f:
            f.write(f"""set terminal pngcairo size 800,650 noenhanced
set output {q(png)}
set title {q(f"{experiment['name']}: energy transferred (J) over kp, kd of {names[joint]}")}
set xlabel 'kp (N m/rad)'
set ylabel 'kd (N m s/rad)'
set logscale xy
set xrange [{rows[0][0]!r}:{rows[-2][0]!r}]
set yrange [{rows[0][1]!r}:{rows[-2][1]!r}]
set view map
set pm3d map interpolate 0,0
set contour base
set cntrparam levels 12
unset clabel
set key top right box opaque
splot {q(dat)} using 1:2:3 with pm3d notitle, \\
      {q(dat)} using 1:2:3 with lines lc 'white' nosurface notitle, \\
      {q(marks)} every ::0::0 using 1:2:3 with points pt 7 ps 2 lc 'red' title 'learned', \\
      {q(marks)} every ::1::1 using 1:2:3 with points pt 6 ps 3 lw 2 lc 'black' title 'analytic optimum (discrete model)'
""")
        if shutil.which("gnuplot") is None:
            print(f"  landscape: {dat} (gnuplot not on PATH: no PNG)")
            return 0
        r = subprocess.run(["gnuplot", gp], capture_output=True, text=True)
        if r.returncode != 0:
            print(f"match_report: gnuplot {gp}: {r.stderr.strip()}", file=sys.stderr)
            return 1
        print(f"  landscape: {png}")
        return 0
    except RuntimeError as e:
        print(f"match_report: {e}", file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
