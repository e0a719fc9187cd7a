#!/usr/bin/env python3
"""Sweep configuration 2's energy transferred over J0's motor max impulse.

Usage: tools/config2_sweep.py [--imp PATH] [--points N] [--substeps 4,16] [--j12 A,B]
                              [--no-limits] [--torque-servo] [--csv FILE]

Runs `imp episode` on deploy/scenes/paper-config2.json with deploy/trajectories/paper-config2.json
for N max-impulse values of J0, log-spaced over the experiment's range [0.005, 8] N m s, with
J1 and J2 held at --j12 (default 0.005,0.005: where config2-impulse puts them). For each
substep count it keeps the torque bound fixed (max impulse is per physics step: it is scaled by
4 / substeps) and prints, per count, how many times the energy curve changes direction, its
largest step between neighbouring points, and the limit hits; --no-limits widens the joints'
limits to +-pi to separate the limits' effect; --torque-servo replaces the paper's velocity
motors by torque PID servos (the default gains kp 28000/7000/3000, kd 2000/400/70, ki 0) whose
torque limit is the motor's bound, max impulse / dt, to separate the velocity motor's effect.
Exit 0 ok, 2 bad usage, 1 an episode failed.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")


def episode(imp, scene, traj, impulses):
    cmd = [imp, "episode", "--scene", scene, "--trajectory", traj,
           "--max-impulse", ",".join(repr(v) for v in impulses)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
    out = json.loads(r.stdout)
    return out["energy_transferred"], out["limit_hits"]


def direction_changes(values):
    d = [b - a for a, b in zip(values, values[1:]) if abs(b - a) > 1e-9]
    return sum(1 for a, b in zip(d, d[1:]) if (a > 0) != (b > 0))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--imp", default=os.path.join(ROOT, "build", "services", "cli", "imp"))
    ap.add_argument("--points", type=int, default=61)
    ap.add_argument("--substeps", default="4")
    ap.add_argument("--j12", default="0.005,0.005")
    ap.add_argument("--no-limits", action="store_true")
    ap.add_argument("--torque-servo", action="store_true")
    ap.add_argument("--csv")
    args = ap.parse_args()
    try:
        subs = [int(s) for s in args.substeps.split(",")]
        j12 = [float(v) for v in args.j12.split(",")]
        if len(j12) != 2 or not 2 <= args.points <= 10000 or min(subs) < 1:
            raise ValueError
    except ValueError:
        print("config2_sweep: --points 2..10000, --substeps N[,N..] >= 1, --j12 A,B", file=sys.stderr)
        return 2
    with open(os.path.join(ROOT, "deploy", "scenes", "paper-config2.json")) as f:
        base = json.load(f)
    traj = os.path.join(ROOT, "deploy", "trajectories", "paper-config2.json")
    lo, hi = 0.005, 8.0
    grid = [lo * (hi / lo) ** (i / (args.points - 1)) for i in range(args.points)]
    rows = []
    tmp = tempfile.mkdtemp(prefix="config2_sweep.")
    try:
        for s in subs:
            scene = json.loads(json.dumps(base))
            scene["timing"]["substeps"] = s
            if args.no_limits:
                for j in scene["arms"][0]["joints"]:
                    j["lower"], j["upper"] = -math.pi, math.pi
            path = os.path.join(tmp, f"scene-{s}.json")
            with open(path, "w") as f:
                json.dump(scene, f)
            scale = 4.0 / s  # the same torque bound: max impulse = tau_max * dt
            dt = scene["timing"]["control_period"] / s
            energies, hits = [], []
            for j0 in grid:
                impulses = [j0 * scale, j12[0] * scale, j12[1] * scale]
                if args.torque_servo:
                    for j, (kp, kd), imp_ in zip(scene["arms"][0]["joints"],
                                                 [(28000, 2000), (7000, 400), (3000, 70)], impulses):
                        j["actuation"] = {"mode": "torque_pid", "kp": kp, "ki": 0, "kd": kd,
                                          "torque_limit": imp_ / dt}
                    with open(path, "w") as f:
                        json.dump(scene, f)
                e, h = episode(args.imp, path, traj, impulses)
                energies.append(e)
                hits.append(h)
                rows.append((s, j0, e, h))
            best = max(range(len(grid)), key=lambda i: energies[i])
            steps = [abs(b - a) for a, b in zip(energies, energies[1:])]
            print(f"substeps {s:>3} (dt {scene['timing']['control_period'] / s:.5g} s)"
                  f"{', limits +-pi' if args.no_limits else ''}"
                  f"{', torque servos' if args.torque_servo else ''}: {direction_changes(energies)} "
                  f"direction changes over {len(grid)} points, largest step {max(steps):.4g} J, "
                  f"best {energies[best]:.6g} J at J0 {grid[best]:.4g} (torque-equivalent, 4 substeps), "
                  f"limit hits {min(hits)}..{max(hits)} of {scene['timing']['steps']}")
    except RuntimeError as e:
        print(f"config2_sweep: {e}", file=sys.stderr)
        return 1
    finally:
        for name in os.listdir(tmp):
            os.unlink(os.path.join(tmp, name))
        os.rmdir(tmp)
    if args.csv:
        with open(args.csv, "w") as f:
            f.write("substeps,j0_max_impulse_Nms,energy_transferred_J,limit_hits\n")
            for r in rows:
                f.write(f"{r[0]},{r[1]!r},{r[2]!r},{r[3]}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
