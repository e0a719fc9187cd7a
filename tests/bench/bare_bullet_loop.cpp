#include "bare_bullet_loop.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <stdexcept>

namespace bench {

using imp::physics::ArmSpec;
using imp::physics::Scene;

struct BareBulletArm::Impl {
  // World, built in the same order and with the same objects as PhysicsWorld::Impl.
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  btSphereShape marker_shape{0.01};
  btMultiBody* body = nullptr;
  std::vector<btMultiBodyJointLimitConstraint*> limits;
  std::vector<btMultiBodyLinkCollider*> colliders;
  btAlignedObjectArray<btQuaternion> scratch_rot;
  btAlignedObjectArray<btVector3> scratch_pos;

  // Parameters copied out of the scene once.
  int n = 0;
  std::vector<double> initial, half_length;
  std::vector<btVector3> axis;  // link frame
  std::vector<Pid> pid;
  std::vector<double> integral;
  double stiffness = 0.0, damping = 0.0;
  double dt = 0.0;
  std::size_t steps = 0, substeps = 0;
  Mode mode = Mode::world;
  btVector3 gravity{0, 0, 0};
  std::vector<double> lower, upper;
  static constexpr double limit_margin = 0.05;  // rad
  std::size_t fallbacks = 0;
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;

  Impl(const Scene& scene, Mode how) : mode(how) {
    if (scene.arms.size() != 1) throw std::invalid_argument("bare loop: one arm only");
    if (scene.partner.type != imp::physics::PartnerType::spring_to_path ||
        scene.partner.rest_length != 0.0) {
      throw std::invalid_argument("bare loop: needs a zero-rest-length spring to a path");
    }
    const ArmSpec& arm = scene.arms[0];
    n = static_cast<int>(arm.links.size());
    pid = learner_pids(scene);
    integral.assign(n, 0.0);
    stiffness = scene.partner.stiffness;
    damping = scene.partner.damping;
    dt = scene.timing.physics_dt();
    steps = scene.timing.steps;
    substeps = scene.timing.substeps;

    gravity = btVector3{scene.gravity.x(), scene.gravity.y(), scene.gravity.z()};
    world.setGravity(gravity);
    scratch_r.resize(n + 1);
    scratch_v.resize(n + 1);
    scratch_m.resize(n + 1);
    body = new btMultiBody(n, 0.0, btVector3{0, 0, 0}, /*fixedBase=*/true, /*canSleep=*/false);
    btTransform base;
    base.setIdentity();
    base.setOrigin(btVector3{arm.base_position.x(), arm.base_position.y(), arm.base_position.z()});
    base.setRotation(btQuaternion(btVector3{0, 0, 1}, arm.base_yaw));
    body->setBaseWorldTransform(base);
    for (int i = 0; i < n; ++i) {
      const double m = arm.links[i].mass, w = arm.links[i].width, L = arm.links[i].length;
      const btVector3 inertia{m / 12.0 * (w * w + L * L), m / 12.0 * (w * w + L * L),
                              m / 12.0 * (2.0 * w * w)};
      const btVector3 parent_com_to_pivot =
          i == 0 ? btVector3{0, 0, arm.base_height} : btVector3{0, 0, arm.links[i - 1].length / 2.0};
      const Eigen::Vector3d& a = arm.joints[i].axis;
      axis.push_back(btVector3{a.x(), a.y(), a.z()});
      body->setupRevolute(i, m, inertia, i - 1, btQuaternion::getIdentity(), axis.back(),
                          parent_com_to_pivot, btVector3{0, 0, L / 2.0}, true);
      initial.push_back(arm.joints[i].initial);
      lower.push_back(arm.joints[i].lower);
      upper.push_back(arm.joints[i].upper);
      half_length.push_back(L / 2.0);
    }
    body->finalizeMultiDof();
    body->setLinearDamping(0.0);
    body->setAngularDamping(0.0);
    body->setMaxCoordinateVelocity(1e6);
    body->setHasSelfCollision(false);
    body->setUseGyroTerm(true);
    world.addMultiBody(body);
    // Marker colliders with mask 0: without an island of colliders Bullet skips the
    // multibody's constraints (the limits).
    for (int link = -1; link < n; ++link) {
      auto* c = new btMultiBodyLinkCollider(body, link);
      c->setCollisionShape(&marker_shape);
      world.addCollisionObject(c, btBroadphaseProxy::DefaultFilter, 0);
      if (link < 0) {
        body->setBaseCollider(c);
      } else {
        body->getLink(link).m_collider = c;
      }
      colliders.push_back(c);
    }
    for (int i = 0; i < n; ++i) {
      auto* limit =
          new btMultiBodyJointLimitConstraint(body, i, arm.joints[i].lower, arm.joints[i].upper);
      limit->finalizeMultiDof();
      world.addMultiBodyConstraint(limit);
      limits.push_back(limit);
    }
    reset();
  }

  ~Impl() {
    for (auto* c : limits) {
      world.removeMultiBodyConstraint(c);
      delete c;
    }
    world.removeMultiBody(body);
    delete body;
    for (auto* c : colliders) {
      world.removeCollisionObject(c);
      delete c;
    }
  }

  void reset() {
    for (int i = 0; i < n; ++i) {
      body->setJointPos(i, initial[i]);
      body->setJointVel(i, 0.0);
      integral[i] = 0.0;
    }
    body->setBaseVel(btVector3{0, 0, 0});
    body->setBaseOmega(btVector3{0, 0, 0});
    body->clearForcesAndTorques();
    body->clearConstraintForces();
    body->forwardKinematics(scratch_rot, scratch_pos);
    body->updateCollisionObjectWorldTransforms(scratch_rot, scratch_pos);
  }

  bool far_from_limits() const {
    for (int j = 0; j < n; ++j) {
      const double q = body->getJointPos(j);
      const double q_next = q + body->getJointVel(j) * dt;
      if (std::min(q, q_next) < lower[j] + limit_margin ||
          std::max(q, q_next) > upper[j] - limit_margin) {
        return false;
      }
    }
    return true;
  }

  void run(const imp::gen::SampledTrajectory& traj, std::vector<double>* q_log) {
    reset();
    const int last = n - 1;
    const std::size_t nj = traj.joints;
    for (std::size_t k = 0; k < steps; ++k) {
      const double* target = &traj.q_target[k * nj];
      const double* target_vel = &traj.qd_target[k * nj];
      const Eigen::Vector3d& p0 = traj.partner_position[k];
      const Eigen::Vector3d& p1 = traj.partner_position[k + 1];
      const Eigen::Vector3d& v0 = traj.partner_velocity[k];
      const Eigen::Vector3d& v1 = traj.partner_velocity[k + 1];
      for (std::size_t s = 0; s < substeps; ++s) {
        for (int j = 0; j < n; ++j) {
          // First-order hold inside the control step, as EpisodeRunner (same arithmetic).
          const double e = target[j] + target_vel[j] * (static_cast<double>(s) * dt) - body->getJointPos(j);
          const double de = target_vel[j] - body->getJointVel(j);
          body->addJointTorque(j, pid_torque(pid[j], integral[j], e, de, dt));
        }
        // End effector from the link transforms that forwardKinematics cached, its velocity
        // from the revolute chain's Jacobian.
        const btTransform& tip_link = body->getLink(last).m_cachedWorldTransform;
        const btVector3 tip = tip_link * btVector3{0, 0, half_length[last]};
        btVector3 vel{0, 0, 0};
        for (int j = 0; j <= last; ++j) {
          const btTransform& link = body->getLink(j).m_cachedWorldTransform;
          const btVector3 pivot = link * btVector3{0, 0, -half_length[j]};
          vel += body->getJointVel(j) * (link.getBasis() * axis[j]).cross(tip - pivot);
        }
        const double alpha = static_cast<double>(s) / static_cast<double>(substeps);
        const double beta = 1 - alpha;
        btVector3 f;
        for (int c = 0; c < 3; ++c) {
          const double p = beta * p0[c] + alpha * p1[c];
          const double v = beta * v0[c] + alpha * v1[c];
          f[c] = stiffness * (p - tip[c]) + damping * (v - vel[c]);
        }
        body->addLinkForce(last, f);
        body->addLinkTorque(last, (tip - tip_link.getOrigin()).cross(f));
        if (mode == Mode::direct && far_from_limits()) {
          // What stepSimulation does for this body when no constraint pushes: gravity as link
          // forces, ABA (qdd, then qd += qdd dt), positions, link transforms.
          for (int j = 0; j < n; ++j) body->addLinkForce(j, gravity * body->getLinkMass(j));
          body->computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt, scratch_r, scratch_v,
                                                                     scratch_m, false, false, false);
          body->clearForcesAndTorques();
          body->stepPositionsMultiDof(dt);
        } else {
          if (mode == Mode::direct) {
            ++fallbacks;
            body->updateCollisionObjectWorldTransforms(scratch_rot, scratch_pos);
          }
          world.stepSimulation(dt, 1, dt);
        }
        body->forwardKinematics(scratch_rot, scratch_pos);
      }
      if (q_log) {
        for (int j = 0; j < n; ++j) q_log->push_back(body->getJointPos(j));
      }
    }
  }
};

BareBulletArm::BareBulletArm(const Scene& scene, Mode mode)
    : impl_(std::make_unique<Impl>(scene, mode)) {}
std::size_t BareBulletArm::fallback_steps() const { return impl_->fallbacks; }
BareBulletArm::~BareBulletArm() = default;

void BareBulletArm::run_episode(const imp::gen::SampledTrajectory& traj,
                                std::vector<double>* q_log) {
  impl_->run(traj, q_log);
}

}  // namespace bench
