#include "mujoco_arm.hpp"

#ifdef IMP_HAVE_MUJOCO

#include <mujoco/mujoco.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace bench {

using imp::physics::ArmSpec;
using imp::physics::Scene;

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

// One body per link. A body's frame sits at its joint's pivot (the parent's tip, or the top of
// the pedestal for L0); the box geom (half extents w/2, w/2, L/2, the link's mass, so MuJoCo's
// box inertia m/12 (w^2 + L^2) equals Bullet's) is centred at z = L/2. The pedestal is static
// and not modelled. Hinge axes are the scene's (link frame, default +y): rotating about +y by
// q > 0 takes +z towards +x, the scene's "positive q tips the link towards +x"; check_model
// verifies it with forward kinematics. No collisions (contype = conaffinity = 0), no joint
// damping or armature, limits as hard-ish MuJoCo range constraints (default solref/solimp).
// Euler integrator at the scene's physics dt; njmax/nconmax small (PHYSICS-PITFALLS.md:
// the default size makes mjData 3.1 MB).
std::string mujoco_mjcf(const Scene& scene, bool contact) {
  if (scene.arms.size() != 1) throw std::invalid_argument("mujoco: one arm only");
  const ArmSpec& arm = scene.arms[0];
  std::ostringstream x;
  x << "<mujoco model=\"" << scene.name << "\">\n"
    << "  <compiler angle=\"radian\"/>\n"
    << "  <option timestep=\"" << num(scene.timing.physics_dt())
    << "\" integrator=\"Euler\" gravity=\"" << num(scene.gravity.x()) << ' '
    << num(scene.gravity.y()) << ' ' << num(scene.gravity.z()) << "\">"
    << (contact ? "" : "<flag contact=\"disable\"/>") << "</option>\n"
    << "  <size njmax=\"16\" nconmax=\"4\"/>\n"
    << "  <worldbody>\n";
  std::string indent = "    ";
  const double c = std::cos(arm.base_yaw / 2.0), s = std::sin(arm.base_yaw / 2.0);
  for (std::size_t i = 0; i < arm.links.size(); ++i) {
    const auto& link = arm.links[i];
    const auto& joint = arm.joints[i];
    std::string pos;
    if (i == 0) {
      pos = num(arm.base_position.x()) + ' ' + num(arm.base_position.y()) + ' ' +
            num(arm.base_position.z() + arm.base_height);
    } else {
      pos = "0 0 " + num(arm.links[i - 1].length);
    }
    x << indent << "<body name=\"" << link.name << "\" pos=\"" << pos << "\"";
    if (i == 0) x << " quat=\"" << num(c) << " 0 0 " << num(s) << "\"";
    x << ">\n";
    x << indent << "  <joint name=\"" << joint.name << "\" type=\"hinge\" axis=\""
      << num(joint.axis.x()) << ' ' << num(joint.axis.y()) << ' ' << num(joint.axis.z())
      << "\" limited=\"true\" range=\"" << num(joint.lower) << ' ' << num(joint.upper)
      << "\" damping=\"0\" armature=\"0\"/>\n";
    x << indent << "  <geom type=\"box\" size=\"" << num(link.width / 2) << ' '
      << num(link.width / 2) << ' ' << num(link.length / 2) << "\" pos=\"0 0 "
      << num(link.length / 2) << "\" mass=\"" << num(link.mass)
      << "\" contype=\"0\" conaffinity=\"0\"/>\n";
    if (i + 1 == arm.links.size()) {
      x << indent << "  <site name=\"ee\" pos=\"0 0 " << num(link.length) << "\"/>\n";
    }
    indent += "  ";
  }
  for (std::size_t i = arm.links.size(); i-- > 0;) {
    indent.resize(indent.size() - 2);
    x << indent << "</body>\n";
  }
  x << "  </worldbody>\n</mujoco>\n";
  return x.str();
}

struct MujocoArm::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int n = 0;
  int ee_site = -1, ee_body = -1;
  std::vector<int> jid, qadr, vadr;
  std::vector<double> initial;
  std::vector<Pid> pid;
  std::vector<double> integral;
  std::vector<double> box_mass, box_ixx, box_izz;
  double stiffness = 0.0, damping = 0.0, dt = 0.0;
  std::size_t steps = 0, substeps = 0;

  Impl(const Scene& scene, bool contact) {
    if (scene.partner.type != imp::physics::PartnerType::spring_to_path ||
        scene.partner.rest_length != 0.0) {
      throw std::invalid_argument("mujoco: needs a zero-rest-length spring to a path");
    }
    const std::string xml = mujoco_mjcf(scene, contact);
    // mj_loadXML wants a file: write a temporary one and unlink it.
    char path[] = "/tmp/imp_physics_bench_XXXXXX.xml";
    const int fd = mkstemps(path, 4);
    if (fd < 0) throw std::runtime_error("mujoco: cannot create a temporary MJCF file");
    const bool written = write(fd, xml.data(), xml.size()) == static_cast<ssize_t>(xml.size());
    close(fd);
    char error[1000] = "";
    m = written ? mj_loadXML(path, nullptr, error, sizeof error) : nullptr;
    unlink(path);
    if (!m) throw std::runtime_error(std::string("mujoco: mj_loadXML failed: ") + error);
    d = mj_makeData(m);

    const ArmSpec& arm = scene.arms[0];
    n = static_cast<int>(arm.joints.size());
    for (const auto& j : arm.joints) {
      const int id = mj_name2id(m, mjOBJ_JOINT, j.name.c_str());
      if (id < 0) throw std::runtime_error("mujoco: no joint " + j.name);
      jid.push_back(id);
      qadr.push_back(m->jnt_qposadr[id]);
      vadr.push_back(m->jnt_dofadr[id]);
      initial.push_back(j.initial);
    }
    for (const auto& l : arm.links) {
      box_mass.push_back(l.mass);
      box_ixx.push_back(l.mass / 12.0 * (l.width * l.width + l.length * l.length));
      box_izz.push_back(l.mass / 12.0 * (2.0 * l.width * l.width));
    }
    ee_site = mj_name2id(m, mjOBJ_SITE, "ee");
    ee_body = m->site_bodyid[ee_site];
    pid = learner_pids(scene);
    integral.assign(n, 0.0);
    stiffness = scene.partner.stiffness;
    damping = scene.partner.damping;
    dt = scene.timing.physics_dt();
    steps = scene.timing.steps;
    substeps = scene.timing.substeps;
    reset();
  }

  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  // Hand reset (PHYSICS-PITFALLS.md: mj_resetData memsets the whole buffer).
  void reset() {
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i];
    for (int j = 0; j < n; ++j) d->qpos[qadr[j]] = initial[j];
    for (int i = 0; i < m->nv; ++i) {
      d->qvel[i] = 0.0;
      d->qacc_warmstart[i] = 0.0;
      d->qfrc_applied[i] = 0.0;
    }
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = 0.0;
    for (int i = 0; i < m->na; ++i) d->act[i] = 0.0;
    for (int i = 0; i < 6 * m->nbody; ++i) d->xfrc_applied[i] = 0.0;
    d->time = 0.0;
    for (int j = 0; j < n; ++j) integral[j] = 0.0;
  }

  void run(const imp::gen::SampledTrajectory& traj, std::vector<double>* q_log) {
    reset();
    const std::size_t nj = traj.joints;
    double* xfrc = d->xfrc_applied + 6 * ee_body;
    for (std::size_t k = 0; k < steps; ++k) {
      const double* target = &traj.q_target[k * nj];
      const double* target_vel = &traj.qd_target[k * nj];
      const Eigen::Vector3d& p0 = traj.partner_position[k];
      const Eigen::Vector3d& p1 = traj.partner_position[k + 1];
      const Eigen::Vector3d& v0 = traj.partner_velocity[k];
      const Eigen::Vector3d& v1 = traj.partner_velocity[k + 1];
      for (std::size_t s = 0; s < substeps; ++s) {
        // mj_step1: kinematics and velocities of the current state, so site_xpos, xanchor
        // and xaxis are up to date (after mj_step they are one step stale).
        mj_step1(m, d);
        for (int j = 0; j < n; ++j) {
          // First-order hold inside the control step, as EpisodeRunner (same arithmetic).
          const double e = target[j] + target_vel[j] * (static_cast<double>(s) * dt) - d->qpos[qadr[j]];
          const double de = target_vel[j] - d->qvel[vadr[j]];
          d->qfrc_applied[vadr[j]] = pid_torque(pid[j], integral[j], e, de, dt);
        }
        const double* tip = d->site_xpos + 3 * ee_site;
        double vel[3] = {0, 0, 0};
        for (int j = 0; j < n; ++j) {
          const double* a = d->xaxis + 3 * jid[j];
          const double* o = d->xanchor + 3 * jid[j];
          const double r[3] = {tip[0] - o[0], tip[1] - o[1], tip[2] - o[2]};
          const double w = d->qvel[vadr[j]];
          vel[0] += w * (a[1] * r[2] - a[2] * r[1]);
          vel[1] += w * (a[2] * r[0] - a[0] * r[2]);
          vel[2] += w * (a[0] * r[1] - a[1] * r[0]);
        }
        const double alpha = static_cast<double>(s) / static_cast<double>(substeps);
        const double beta = 1 - alpha;
        double f[3];
        for (int c = 0; c < 3; ++c) {
          const double p = beta * p0[c] + alpha * p1[c];
          const double v = beta * v0[c] + alpha * v1[c];
          f[c] = stiffness * (p - tip[c]) + damping * (v - vel[c]);
        }
        // Wrench at the body COM (xipos): the force and the moment of the COM-to-tip offset.
        const double* com = d->xipos + 3 * ee_body;
        const double r[3] = {tip[0] - com[0], tip[1] - com[1], tip[2] - com[2]};
        xfrc[0] = f[0];
        xfrc[1] = f[1];
        xfrc[2] = f[2];
        xfrc[3] = r[1] * f[2] - r[2] * f[1];
        xfrc[4] = r[2] * f[0] - r[0] * f[2];
        xfrc[5] = r[0] * f[1] - r[1] * f[0];
        mj_step2(m, d);
      }
      if (q_log) {
        for (int j = 0; j < n; ++j) q_log->push_back(d->qpos[qadr[j]]);
      }
    }
  }

  std::vector<std::string> check() const {
    std::vector<std::string> out;
    char line[256];
    for (int i = 0; i < n; ++i) {
      const int b = m->jnt_bodyid[jid[i]];
      const double* I = m->body_inertia + 3 * b;
      const double err = std::fabs(m->body_mass[b] - box_mass[i]) + std::fabs(I[0] - box_ixx[i]) +
                         std::fabs(I[1] - box_ixx[i]) + std::fabs(I[2] - box_izz[i]);
      std::snprintf(line, sizeof line, "%s body %d: mass %.6g inertia %.6g %.6g %.6g (box %.6g %.6g)",
                    err < 1e-9 ? "ok  " : "FAIL", b, m->body_mass[b], I[0], I[1], I[2], box_ixx[i],
                    box_izz[i]);
      out.emplace_back(line);
    }
    // Hinge sign: q0 = +0.1 must tip the arm towards +x (tip x = (6+6+3) sin 0.1 > 0).
    mjData* t = mj_makeData(m);
    for (int i = 0; i < m->nq; ++i) t->qpos[i] = 0.0;
    t->qpos[qadr[0]] = 0.1;
    mj_kinematics(m, t);
    const double* tip = t->site_xpos + 3 * ee_site;
    std::snprintf(line, sizeof line, "%s hinge sign: q0 = +0.1 puts the tip at x = %.6f, z = %.6f",
                  tip[0] > 0 ? "ok  " : "FAIL", tip[0], tip[2]);
    out.emplace_back(line);
    mj_deleteData(t);
    std::snprintf(line, sizeof line, "ok   mjData buffer %zu bytes, stack %zu doubles (njmax %d)",
                  static_cast<std::size_t>(m->nbuffer), static_cast<std::size_t>(m->nstack),
                  m->njmax);
    out.emplace_back(line);
    return out;
  }
};

MujocoArm::MujocoArm(const Scene& scene, bool contact)
    : impl_(std::make_unique<Impl>(scene, contact)) {}
MujocoArm::~MujocoArm() = default;
void MujocoArm::run_episode(const imp::gen::SampledTrajectory& traj, std::vector<double>* q_log) {
  impl_->run(traj, q_log);
}
std::vector<std::string> MujocoArm::check_model() const { return impl_->check(); }

}  // namespace bench

#endif  // IMP_HAVE_MUJOCO
