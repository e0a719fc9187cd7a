#!/usr/bin/env python3
"""Analytic impedance-matching optimum of a scene (docs/impedance-matching.md).

Usage: tools/impedance_match.py SCENE TRAJECTORY [--joint NAME] [--discrete] [--substeps N,..]
                                [--json]

The scene must be a planar arm (hinge axes +y, base yaw 0, torque_pid joints) whose end
effector is coupled by a `spring_to_path` spring (rest length 0) to a partner that oscillates
along world x: the trajectory's partner is a Gerono lemniscate in the "xy" plane, whose x
component is exactly centre_x + size cos(2 pi t / period + phase) (the y component is out of
the arm's plane and does no work). Optionally `partner_body` (see docs/impedance-matching.md)
puts a mass with its own spring and damper between the path and the coupling spring.

It linearises the arm about its initial posture (mass matrix, gravity stiffness, end-effector
Jacobian), and prints for the learned joint (kp, kd):
  - continuous: the steady-state optimum of the mean power the partner delivers to the arm,
    in closed form for a one-link arm (complex-conjugate matching) and by maximising the
    linear model's power otherwise;
  - with --discrete: the optimum of the energy transferred over the scene's episode, for the
    linear model integrated exactly as the episode runner does (semi-implicit Euler at the
    physics step, forces from the state at the start of the step, partner interpolated
    linearly between control samples), at the scene's substeps and at each of --substeps.
Plain Python 3, no extra packages. Exit 0 ok, 2 bad usage or a scene it cannot model.
"""
import argparse
import cmath
import json
import math
import sys


class ModelError(Exception):
    pass


# ---------------------------------------------------------------- small linear algebra
def zeros(n, m):
    return [[0.0] * m for _ in range(n)]


def solve(A, b):
    """Gaussian elimination with partial pivoting; works for complex entries."""
    n = len(A)
    M = [list(A[i]) + [b[i]] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c]))
        if abs(M[p][c]) == 0:
            raise ModelError("singular linear model")
        M[c], M[p] = M[p], M[c]
        for r in range(c + 1, n):
            f = M[r][c] / M[c][c]
            for k in range(c, n + 1):
                M[r][k] -= f * M[c][k]
    x = [0] * n
    for r in range(n - 1, -1, -1):
        x[r] = (M[r][n] - sum(M[r][k] * x[k] for k in range(r + 1, n))) / M[r][r]
    return x


def inverse(A):
    n = len(A)
    cols = [solve(A, [1.0 if i == j else 0.0 for i in range(n)]) for j in range(n)]
    return [[cols[j][i] for j in range(n)] for i in range(n)]


# ---------------------------------------------------------------- the scene
def fail(where, what):
    raise ModelError(f"{where}: {what}")


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise ModelError(f"{path}: cannot read JSON: {e}")


class Arm:
    """Planar arm in the x-z plane about its initial posture."""

    def __init__(self, scene, path):
        arms = scene.get("arms")
        if not isinstance(arms, list) or len(arms) != 1:
            fail(path, "$.arms: expected exactly one arm (the learner)")
        arm = arms[0]
        if arm.get("base", {}).get("yaw", 0) != 0:
            fail(path, "$.arms[0].base.yaw: expected 0 (arm in the x-z plane)")
        self.height = arm.get("base", {}).get("height", 3.0)
        self.base = arm.get("base", {}).get("position", [0, 0, 0])
        links, joints = arm.get("links"), arm.get("joints")
        if not links or not joints or len(links) != len(joints):
            fail(path, "$.arms[0]: expected explicit links and one joint per link")
        self.L = [float(l["length"]) for l in links]
        self.m = [float(l["mass"]) for l in links]
        self.w = [float(l.get("width", 0.2)) for l in links]
        self.names = [j.get("name", f"J{i}") for i, j in enumerate(joints)]
        self.q0 = [float(j.get("initial", 0.0)) for j in joints]
        self.damping = [float(j.get("damping", 0.0)) for j in joints]
        self.kp, self.ki, self.kd = [], [], []
        for i, j in enumerate(joints):
            if j.get("axis", [0, 1, 0]) != [0, 1, 0]:
                fail(path, f"$.arms[0].joints[{i}].axis: expected [0, 1, 0]")
            a = j.get("actuation", {})
            if a.get("mode", "torque_pid") != "torque_pid":
                fail(path, f"$.arms[0].joints[{i}].actuation.mode: expected torque_pid")
            if "kp" not in a or "kd" not in a:
                fail(path, f"$.arms[0].joints[{i}].actuation: expected explicit kp and kd")
            self.kp.append(float(a["kp"]))
            self.kd.append(float(a["kd"]))
            self.ki.append(float(a.get("ki", a["kp"])))
        g = scene.get("gravity", [0, 0, -9.81])
        if g[0] != 0 or g[1] != 0:
            fail(path, "$.gravity: expected [0, 0, gz]")
        self.gz = float(g[2])
        self.n = len(self.L)

    def points(self, q):
        """Joint positions and link COMs (x, z) at q; angles measured from +z towards +x."""
        x, z, th = self.base[0], self.base[2] + self.height, 0.0
        coms, tip = [], None
        for i in range(self.n):
            th += q[i]
            coms.append((x + 0.5 * self.L[i] * math.sin(th), z + 0.5 * self.L[i] * math.cos(th)))
            x += self.L[i] * math.sin(th)
            z += self.L[i] * math.cos(th)
        tip = (x, z)
        return coms, tip

    def jacobians(self, q, h=1e-6):
        n = self.n
        com_j = [zeros(2, n) for _ in range(n)]
        tip_j = zeros(2, n)
        for k in range(n):
            qp, qm = list(q), list(q)
            qp[k] += h
            qm[k] -= h
            cp, tp = self.points(qp)
            cm, tm = self.points(qm)
            for i in range(n):
                for r in range(2):
                    com_j[i][r][k] = (cp[i][r] - cm[i][r]) / (2 * h)
            for r in range(2):
                tip_j[r][k] = (tp[r] - tm[r]) / (2 * h)
        return com_j, tip_j

    def mass_matrix(self, q):
        n = self.n
        com_j, _ = self.jacobians(q)
        M = zeros(n, n)
        for i in range(n):
            inertia = self.m[i] * (self.L[i] ** 2 + self.w[i] ** 2) / 12.0  # about the hinge axis
            for a in range(n):
                for b in range(n):
                    M[a][b] += self.m[i] * (com_j[i][0][a] * com_j[i][0][b] +
                                            com_j[i][1][a] * com_j[i][1][b])
                    if a <= i and b <= i:
                        M[a][b] += inertia
        return M

    def potential(self, q):
        coms, _ = self.points(q)
        return sum(-self.m[i] * self.gz * coms[i][1] for i in range(self.n))

    def gravity_stiffness(self, q, h=1e-4):
        """Hessian of the potential: the linearised gravity torque is -H q."""
        n = self.n
        H = zeros(n, n)
        for a in range(n):
            for b in range(n):
                def V(da, db):
                    qq = list(q)
                    qq[a] += da
                    qq[b] += db
                    return self.potential(qq)
                H[a][b] = (V(h, h) - V(h, -h) - V(-h, h) + V(-h, -h)) / (4 * h * h)
        return H


class Problem:
    def __init__(self, scene_path, traj_path, joint):
        scene = load(scene_path)
        traj = load(traj_path)
        self.arm = Arm(scene, scene_path)
        arm = self.arm
        if joint is None:
            if arm.n != 1:
                fail(scene_path, "the arm has several joints: name the learned one with --joint")
            self.j = 0
        elif joint in arm.names:
            self.j = arm.names.index(joint)
        else:
            fail(scene_path, f"no joint named '{joint}' (joints: {', '.join(arm.names)})")
        p = scene.get("partner", {})
        if p.get("type") != "spring_to_path":
            fail(scene_path, "$.partner.type: expected spring_to_path")
        if p.get("rest_length", 0) != 0:
            fail(scene_path, "$.partner.rest_length: expected 0")
        self.k = float(p["stiffness"])
        self.c = float(p.get("damping", 0.0))
        body = p.get("body")
        self.body = None
        if body is not None:
            self.body = (float(body["mass"]), float(body["stiffness"]), float(body.get("damping", 0)))
        t = scene.get("timing", {})
        self.T = float(t.get("control_period", 1 / 60))
        self.steps = int(t.get("steps", 360))
        self.substeps = int(t.get("substeps", 4))
        jt = traj.get("joints", {"type": "hold"})
        if jt.get("type") != "hold":
            fail(traj_path, "$.joints.type: expected hold")
        pt = traj.get("partner", {})
        if pt.get("type") != "lemniscate" or pt.get("shape") != "gerono" or pt.get("plane") != "xy":
            fail(traj_path, "$.partner: expected a gerono lemniscate in the xy plane")
        self.a = float(pt.get("size", 1.0))
        self.period = float(pt.get("period", 6.0))
        self.phase = float(pt.get("phase", 0.0))
        self.centre = pt.get("centre", [0, 0, 0])
        self.w = 2 * math.pi / self.period
        _, tip = arm.points(arm.q0)
        if abs(tip[0] - self.centre[0]) > 1e-9 or abs(tip[1] - self.centre[2]) > 1e-9:
            fail(traj_path, f"$.partner.centre: expected the end effector at the initial posture, "
                            f"[{tip[0]}, y, {tip[1]}] (the spring would be preloaded)")
        self.M = arm.mass_matrix(arm.q0)
        self.G = arm.gravity_stiffness(arm.q0)
        _, self.J = arm.jacobians(arm.q0)

    # Steady-state mean power, continuous time, with the learned joint at (kp, kd).
    def power(self, kp, kd):
        arm, n, w = self.arm, self.arm.n, self.w
        k, c = self.k, self.c
        Zc = k + 1j * w * c  # coupling spring, force per displacement
        X = self.a  # partner amplitude (phase irrelevant for the mean power)
        if self.body is not None:
            # partner mass mb, tied to the path by (kb, cb): seen from the coupling spring the
            # drive is the mass's displacement Xm = (Zb X + Zc x_ee) / (Zb + Zc - mb w^2).
            mb, kb, cb = self.body
            Zb = kb + 1j * w * cb
            Dm = Zb + Zc - mb * w * w
            Xs, Zs = Zb * X / Dm, Zc * (Zb - mb * w * w) / Dm  # Thevenin drive and stiffness
            # F_on_arm = Zc (Xm - x) = Zc Zb X / Dm - Zs' x with Zs' = Zc (Dm - Zc) / Dm
            drive, Zeff = Zc * Xs, Zs
        else:
            drive, Zeff = Zc * X, Zc
        A = zeros(n, n)
        for a_ in range(n):
            for b in range(n):
                A[a_][b] = complex(-w * w * self.M[a_][b] + self.G[a_][b])
        for i in range(n):
            kpi = kp if i == self.j else arm.kp[i]
            kdi = kd if i == self.j else arm.kd[i]
            A[i][i] += kpi + arm.ki[i] / (1j * w) * (0 if i == self.j else 1) + 1j * w * (kdi + arm.damping[i])
        # Spring along x and z (rest length 0): F = Zeff * (-J q) plus the drive along x.
        for a_ in range(n):
            for b in range(n):
                A[a_][b] += Zeff * (self.J[0][a_] * self.J[0][b] + self.J[1][a_] * self.J[1][b])
        rhs = [self.J[0][i] * drive for i in range(n)]
        q = solve(A, rhs)
        xe = [sum(self.J[r][i] * q[i] for i in range(n)) for r in range(2)]
        F = [drive - Zeff * xe[0], -Zeff * xe[1]]
        V = [1j * w * xe[0], 1j * w * xe[1]]
        return 0.5 * sum((F[r].conjugate() * V[r]).real for r in range(2))

    def closed_form(self):
        """Complex-conjugate matching of the arm as one rigid body about the learned joint (exact
        for a one-link arm; for more links it assumes the other joints locked): inertia M_jj,
        lever r = dx_ee/dq_j, gravity stiffness G_jj. kp = M_jj w^2 - k r^2 + (-G_jj),
        kd = c r^2 - joint damping."""
        if self.body is not None:
            return None
        j = self.j
        r = self.J[0][j]
        if abs(self.J[1][j]) > 1e-9:
            return None  # the spring's z part would act too: no scalar port
        kp = self.M[j][j] * self.w ** 2 - self.k * r * r - self.G[j][j]
        kd = self.c * r * r - self.arm.damping[j]
        return kp, kd

    def closed_form_body(self):
        """One-link arm with a partner body: match the Thevenin impedance at the end effector."""
        if self.arm.n != 1 or self.body is None:
            return None
        w, k, c = self.w, self.k, self.c
        mb, kb, cb = self.body
        Zc = c + k / (1j * w)       # mechanical impedances, force per velocity
        Zb = cb + kb / (1j * w)
        Zm = 1j * w * mb
        Zth = Zc * (Zm + Zb) / (Zm + Zb + Zc)
        L = self.arm.L[0]
        # arm: T = (kd + d + j(w J - (kp + G)/w)) qdot; at the end effector divide by L^2
        target = Zth.conjugate() * L * L
        kd = target.real - self.arm.damping[0]
        kp = (w * self.M[0][0] - target.imag) * w - self.G[0][0]
        return kp, kd

    # Energy transferred over the episode: the linear model, integrated like the runner does.
    def episode_energy(self, kp, kd, substeps=None, steady=False):
        """steady: run ten episodes' worth of steps and return the mean power over the last nine
        (the discrete model's steady state, without the transient)."""
        arm, n = self.arm, self.arm.n
        sub = substeps or self.substeps
        dt = self.T / sub
        Minv = inverse(self.M)
        K = [[self.G[a][b] for b in range(n)] for a in range(n)]
        kps = [kp if i == self.j else arm.kp[i] for i in range(n)]
        kds = [kd if i == self.j else arm.kd[i] for i in range(n)]
        kis = [0.0 if i == self.j else arm.ki[i] for i in range(n)]
        q, qd, integ = [0.0] * n, [0.0] * n, [0.0] * n
        # partner body (x relative to the centre), if any: starts on the path, moving with it
        xm, vm = self.a * math.cos(self.phase), -self.a * self.w * math.sin(self.phase)
        Jx, Jz = self.J
        w, a, ph = self.w, self.a, self.phase
        energy = 0.0
        total_steps = 10 * self.steps if steady else self.steps
        for k_ in range(total_steps):
            if steady and k_ == self.steps:
                energy = 0.0
            t0, t1 = k_ * self.T, (k_ + 1) * self.T
            p0, p1 = a * math.cos(w * t0 + ph), a * math.cos(w * t1 + ph)
            v0, v1 = -a * w * math.sin(w * t0 + ph), -a * w * math.sin(w * t1 + ph)
            for s in range(sub):
                al = s / sub
                px, pv = (1 - al) * p0 + al * p1, (1 - al) * v0 + al * v1
                xe = sum(Jx[i] * q[i] for i in range(n))
                ze = sum(Jz[i] * q[i] for i in range(n))
                ve = sum(Jx[i] * qd[i] for i in range(n))
                we = sum(Jz[i] * qd[i] for i in range(n))
                sx, sv = (xm, vm) if self.body else (px, pv)
                Fx = self.k * (sx - xe) + self.c * (sv - ve)
                Fz = -self.k * ze - self.c * we
                energy += (Fx * ve + Fz * we) * dt
                tau = []
                for i in range(n):
                    integ[i] += -q[i] * dt  # only the fixed joints use it (ki of the learned = 0)
                    t = -kps[i] * q[i] - kds[i] * qd[i] + kis[i] * integ[i] - arm.damping[i] * qd[i]
                    t -= sum(K[i][b] * q[b] for b in range(n))
                    t += Jx[i] * Fx + Jz[i] * Fz
                    tau.append(t)
                for i in range(n):
                    qd[i] += dt * sum(Minv[i][b] * tau[b] for b in range(n))
                for i in range(n):
                    q[i] += dt * qd[i]
                if self.body:
                    mb, kb, cb = self.body
                    fm = kb * (px - xm) + cb * (pv - vm) - Fx
                    vm += dt * fm / mb
                    xm += dt * vm
        if steady:
            return energy / (9 * self.steps * self.T)
        return energy


def nelder_mead(f, x0, scale=0.05, iters=400, tol=1e-10):
    """Maximise f over 2-D log-gains."""
    pts = [list(x0), [x0[0] + scale, x0[1]], [x0[0], x0[1] + scale]]
    vals = [f(p) for p in pts]
    for _ in range(iters):
        order = sorted(range(3), key=lambda i: -vals[i])
        pts = [pts[i] for i in order]
        vals = [vals[i] for i in order]
        if abs(vals[0] - vals[2]) <= tol * max(1e-300, abs(vals[0])) and \
                max(abs(pts[0][d] - pts[2][d]) for d in range(2)) < 1e-7:
            break
        cen = [(pts[0][d] + pts[1][d]) / 2 for d in range(2)]
        xr = [cen[d] + (cen[d] - pts[2][d]) for d in range(2)]
        fr = f(xr)
        if fr > vals[0]:
            xe = [cen[d] + 2 * (cen[d] - pts[2][d]) for d in range(2)]
            fe = f(xe)
            pts[2], vals[2] = (xe, fe) if fe > fr else (xr, fr)
        elif fr > vals[1]:
            pts[2], vals[2] = xr, fr
        else:
            xc = [cen[d] + 0.5 * (pts[2][d] - cen[d]) for d in range(2)]
            fc = f(xc)
            if fc > vals[2]:
                pts[2], vals[2] = xc, fc
            else:
                for i in (1, 2):
                    pts[i] = [pts[0][d] + 0.5 * (pts[i][d] - pts[0][d]) for d in range(2)]
                    vals[i] = f(pts[i])
    return pts[0], vals[0]


def maximise(f, kp, kd):
    x, v = nelder_mead(lambda u: f(math.exp(u[0]), math.exp(u[1])), [math.log(kp), math.log(kd)])
    return math.exp(x[0]), math.exp(x[1]), v


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("scene")
    ap.add_argument("trajectory")
    ap.add_argument("--joint", help="the learned joint (default: the only one)")
    ap.add_argument("--discrete", action="store_true",
                    help="also optimise the energy transferred of the discrete episode")
    ap.add_argument("--substeps", default="", help="extra substep counts for --discrete, e.g. 16,64")
    ap.add_argument("--steady", action="store_true",
                    help="with --discrete: also the discrete model's steady-state optimum (mean "
                         "power after the transient), which separates the time step's effect "
                         "from the finite episode's")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    try:
        pb = Problem(args.scene, args.trajectory, args.joint)
        out = {"joint": pb.arm.names[pb.j], "omega": pb.w,
               "inertia": pb.M[pb.j][pb.j], "gravity_stiffness": pb.G[pb.j][pb.j]}
        cf = pb.closed_form() or pb.closed_form_body()

        start = cf if cf and cf[0] > 0 and cf[1] > 0 else (pb.arm.kp[pb.j], pb.arm.kd[pb.j])
        kp, kd, p = maximise(pb.power, *start)

        out["continuous"] = {"kp": kp, "kd": kd, "mean_power": p}
        if cf:
            out["closed_form"] = {"kp": cf[0], "kd": cf[1], "mean_power": pb.power(*cf)}
        if args.discrete:
            out["discrete"] = []
            subs = [pb.substeps] + [int(s) for s in args.substeps.split(",") if s]
            for s in subs:
                dkp, dkd, e = maximise(lambda a, b: pb.episode_energy(a, b, s), kp, kd)
                row = {"substeps": s, "dt": pb.T / s, "kp": dkp, "kd": dkd, "energy": e}
                if args.steady:
                    skp, skd, sp = maximise(lambda a, b: pb.episode_energy(a, b, s, True), kp, kd)
                    row["steady"] = {"kp": skp, "kd": skd, "mean_power": sp}
                out["discrete"].append(row)
    except (ModelError, KeyError, TypeError, ValueError) as e:
        print(f"impedance_match: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"learned joint {out['joint']}: omega {pb.w:.6g} rad/s, inertia {out['inertia']:.6g} "
          f"kg m^2, gravity stiffness {out['gravity_stiffness']:.6g} N m/rad")
    if cf:
        c = out["closed_form"]
        label = "closed form, other joints locked:" if pb.arm.n > 1 else "closed form (conjugate match):"
        print(f"{label} kp {c['kp']:.6g}  kd {c['kd']:.6g}  "
              f"mean power {c['mean_power']:.6g} W")
    c = out["continuous"]
    print(f"linear model, steady state:    kp {c['kp']:.6g}  kd {c['kd']:.6g}  "
          f"mean power {c['mean_power']:.6g} W")
    for d in out.get("discrete", []):
        print(f"discrete episode, {d['substeps']:>3} substeps (dt {d['dt']:.4g} s): kp {d['kp']:.6g}"
              f"  kd {d['kd']:.6g}  energy {d['energy']:.6g} J")
        if "steady" in d:
            st = d["steady"]
            print(f"  steady state of the discrete model, {d['substeps']:>3} substeps: kp {st['kp']:.6g}"
                  f"  kd {st['kd']:.6g}  mean power {st['mean_power']:.6g} W")
    return 0


if __name__ == "__main__":
    sys.exit(main())
