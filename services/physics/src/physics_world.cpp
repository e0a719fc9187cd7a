#include "imp/physics/physics_world.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace imp::physics {
namespace {

btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3{v.x(), v.y(), v.z()}; }
Eigen::Vector3d to_eigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

// Uniform box along the link's z axis.
btVector3 box_inertia(const LinkSpec& link) {
  const double m = link.mass;
  const double w2 = link.width * link.width;
  const double l2 = link.length * link.length;
  return btVector3{m / 12.0 * (w2 + l2), m / 12.0 * (w2 + l2), m / 12.0 * (2.0 * w2)};
}

// One arm: the multibody and the constraints that belong to it. Owned by the world's Impl,
// which removes them from the world before deleting them.
struct Arm {
  ArmSpec spec;
  btMultiBody* body = nullptr;
  bool has_motors = false;  // velocity motors are constraints: they need the world's solver
  std::vector<btMultiBodyJointLimitConstraint*> limits;
  std::vector<btMultiBodyJointMotor*> motors;  // nullptr for joints without a motor
  std::vector<double> joint_damping;           // N m s/rad
};

}  // namespace

struct PhysicsWorld::Impl {
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::vector<Arm> arms;
  // Bullet only solves a multibody's constraints (limits, motors) in the simulation island of
  // its colliders, so every link gets one; its filter mask is 0, so it never collides and the
  // broadphase never pairs it (the arm's links cannot touch each other in this model).
  btSphereShape marker_shape{0.01};
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  double last_dt = 0.0;
  bool last_step_direct = true;  // the solver did not run in the last step (or none yet)
  // Scratch for forwardKinematics and the articulated-body algorithm (no allocations per step).
  btAlignedObjectArray<btQuaternion> scratch_rot;
  btAlignedObjectArray<btVector3> scratch_pos;
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;

  explicit Impl(const Scene& scene) {
    world.setGravity(to_bt(scene.gravity));
    for (const ArmSpec& spec : scene.arms) add_arm(spec);
  }

  ~Impl() {
    for (Arm& arm : arms) {
      for (auto* c : arm.limits) {
        world.removeMultiBodyConstraint(c);
        delete c;
      }
      for (auto* m : arm.motors) {
        if (!m) continue;
        world.removeMultiBodyConstraint(m);
        delete m;
      }
      world.removeMultiBody(arm.body);
      delete arm.body;
    }
    for (auto& c : colliders) world.removeCollisionObject(c.get());
  }

  void add_collider(btMultiBody* body, int link) {
    auto collider = std::make_unique<btMultiBodyLinkCollider>(body, link);
    collider->setCollisionShape(&marker_shape);
    world.addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter, 0);
    if (link < 0) {
      body->setBaseCollider(collider.get());
    } else {
      body->getLink(link).m_collider = collider.get();
    }
    colliders.push_back(std::move(collider));
  }

  void add_arm(const ArmSpec& spec) {
    Arm arm;
    arm.spec = spec;
    const int n = static_cast<int>(spec.links.size());
    // Fixed base (the pedestal S0), no sleeping: a sleeping arm would stop integrating.
    arm.body = new btMultiBody(n, 0.0, btVector3{0, 0, 0}, true, false);
    btTransform base;
    base.setIdentity();
    base.setOrigin(to_bt(spec.base_position));
    base.setRotation(btQuaternion(btVector3{0, 0, 1}, spec.base_yaw));
    arm.body->setBaseWorldTransform(base);
    for (int i = 0; i < n; ++i) {
      const LinkSpec& link = spec.links[i];
      const btVector3 parent_com_to_pivot =
          i == 0 ? btVector3{0, 0, spec.base_height}
                 : btVector3{0, 0, spec.links[i - 1].length / 2.0};
      arm.body->setupRevolute(i, link.mass, box_inertia(link), i - 1, btQuaternion::getIdentity(),
                              to_bt(spec.joints[i].axis), parent_com_to_pivot,
                              btVector3{0, 0, link.length / 2.0}, true);
    }
    arm.body->finalizeMultiDof();
    // Bullet's defaults change the physics (PHYSICS-PITFALLS.md): no artificial damping,
    // no velocity cap, no self collision.
    arm.body->setLinearDamping(0.0);
    arm.body->setAngularDamping(0.0);
    arm.body->setMaxCoordinateVelocity(1e6);
    arm.body->setHasSelfCollision(false);
    arm.body->setUseGyroTerm(true);
    world.addMultiBody(arm.body);
    add_collider(arm.body, -1);
    for (int i = 0; i < n; ++i) add_collider(arm.body, i);

    scratch_r.resize(n + 1);
    scratch_v.resize(n + 1);
    scratch_m.resize(n + 1);
    for (int i = 0; i < n; ++i) {
      const JointSpec& joint = spec.joints[i];
      auto* limit = new btMultiBodyJointLimitConstraint(arm.body, i, joint.lower, joint.upper);
      limit->finalizeMultiDof();
      world.addMultiBodyConstraint(limit);
      arm.limits.push_back(limit);
      btMultiBodyJointMotor* motor = nullptr;
      if (joint.actuation.mode == ActuationMode::velocity_motor) {
        motor = new btMultiBodyJointMotor(arm.body, i, 0, 0.0, 0.0);
        motor->finalizeMultiDof();
        world.addMultiBodyConstraint(motor);
        arm.has_motors = true;
      }
      arm.motors.push_back(motor);
      arm.joint_damping.push_back(joint.damping);
    }
    arms.push_back(arm);
    reset_arm(arms.back());
  }

  void reset_arm(Arm& arm) {
    btMultiBody* mb = arm.body;
    for (int i = 0; i < mb->getNumLinks(); ++i) {
      mb->setJointPos(i, arm.spec.joints[i].initial);
      mb->setJointVel(i, 0.0);
    }
    mb->setBaseVel(btVector3{0, 0, 0});
    mb->setBaseOmega(btVector3{0, 0, 0});
    mb->clearForcesAndTorques();
    mb->clearConstraintForces();
    for (auto* m : arm.motors) {
      if (!m) continue;
      m->setVelocityTarget(0.0, 1.0);
      m->setMaxAppliedImpulse(0.0);
      m->internalSetAppliedImpulse(0, 0.0);
    }
    clear_limit_impulses(arm);
    mb->forwardKinematics(scratch_rot, scratch_pos);
    mb->updateCollisionObjectWorldTransforms(scratch_rot, scratch_pos);
  }

  // The solver writes a constraint's applied impulse only for the rows it solved in a step;
  // a row it skipped keeps the value of an earlier step — of an earlier episode, even — and
  // limit_active read it as a hit (limit_hits then depended on what ran before). The solver
  // does not warm-start these rows from the stored value, so clearing it changes no motion.
  static void clear_limit_impulses(Arm& arm) {
    for (auto* l : arm.limits) {
      l->internalSetAppliedImpulse(0, 0.0);
      l->internalSetAppliedImpulse(1, 0.0);
    }
  }

  // True when no constraint could act during a step of dt: no velocity motors, and every
  // joint, now and after the step at its current speed, stays `margin` inside its limits.
  bool can_step_directly(double dt) const {
    constexpr double margin = 0.05;  // rad
    for (const Arm& arm : arms) {
      if (arm.has_motors) return false;
      for (int j = 0; j < arm.body->getNumLinks(); ++j) {
        const double q = arm.body->getJointPos(j);
        const double next = q + arm.body->getJointVel(j) * dt;
        const JointSpec& js = arm.spec.joints[j];
        if (std::min(q, next) < js.lower + margin || std::max(q, next) > js.upper - margin) {
          return false;
        }
      }
    }
    return true;
  }

  Arm& arm_at(std::size_t a) {
    if (a >= arms.size()) throw std::out_of_range("arm index " + std::to_string(a));
    return arms[a];
  }
  const Arm& arm_at(std::size_t a) const {
    if (a >= arms.size()) throw std::out_of_range("arm index " + std::to_string(a));
    return arms[a];
  }
};

PhysicsWorld::PhysicsWorld(const Scene& scene) : impl_(std::make_unique<Impl>(scene)) {}
PhysicsWorld::~PhysicsWorld() = default;

void PhysicsWorld::reset() {
  for (Arm& arm : impl_->arms) impl_->reset_arm(arm);
  impl_->last_dt = 0.0;
  impl_->last_step_direct = true;  // no solver impulses belong to the new episode yet
}

std::size_t PhysicsWorld::arm_count() const { return impl_->arms.size(); }

std::size_t PhysicsWorld::joint_count(std::size_t arm) const {
  return impl_->arm_at(arm).spec.joints.size();
}

double PhysicsWorld::q(std::size_t arm, std::size_t joint) const {
  return impl_->arm_at(arm).body->getJointPos(static_cast<int>(joint));
}

double PhysicsWorld::qd(std::size_t arm, std::size_t joint) const {
  return impl_->arm_at(arm).body->getJointVel(static_cast<int>(joint));
}

EndEffectorState PhysicsWorld::end_effector(std::size_t a) const {
  const Arm& arm = impl_->arm_at(a);
  const btMultiBody* mb = arm.body;
  const int last = mb->getNumLinks() - 1;
  const btTransform& tip_link = mb->getLink(last).m_cachedWorldTransform;
  const btVector3 tip = tip_link * btVector3{0, 0, arm.spec.links[last].length / 2.0};
  // v = sum_j qd_j axis_j x (tip - pivot_j): the revolute chain's Jacobian, from the link
  // transforms that forwardKinematics cached after the last step.
  btVector3 v{0, 0, 0};
  for (int j = 0; j <= last; ++j) {
    const btTransform& link = mb->getLink(j).m_cachedWorldTransform;
    const btVector3 pivot = link * btVector3{0, 0, -arm.spec.links[j].length / 2.0};
    const btVector3 axis = link.getBasis() * to_bt(arm.spec.joints[j].axis);
    v += mb->getJointVel(j) * axis.cross(tip - pivot);
  }
  return {to_eigen(tip), to_eigen(v)};
}

double PhysicsWorld::mechanical_energy(std::size_t a) const {
  const Arm& arm = impl_->arm_at(a);
  const btMultiBody* mb = arm.body;
  const btVector3 g = impl_->world.getGravity();
  double energy = 0.0;
  btVector3 omega{0, 0, 0};
  for (int i = 0; i < mb->getNumLinks(); ++i) {
    const btTransform& link = mb->getLink(i).m_cachedWorldTransform;
    const btVector3 com = link.getOrigin();
    btVector3 v{0, 0, 0};
    for (int j = 0; j <= i; ++j) {
      const btTransform& lj = mb->getLink(j).m_cachedWorldTransform;
      const btVector3 pivot = lj * btVector3{0, 0, -arm.spec.links[j].length / 2.0};
      const btVector3 axis = lj.getBasis() * to_bt(arm.spec.joints[j].axis);
      v += mb->getJointVel(j) * axis.cross(com - pivot);
    }
    omega += mb->getJointVel(i) * (link.getBasis() * to_bt(arm.spec.joints[i].axis));
    const btVector3 local_omega = link.getBasis().transpose() * omega;
    const btVector3 inertia = mb->getLinkInertia(i);
    const double m = mb->getLinkMass(i);
    energy += 0.5 * m * v.length2() +
              0.5 * (inertia * local_omega * local_omega).dot(btVector3{1, 1, 1}) - m * g.dot(com);
  }
  return energy;
}

void PhysicsWorld::add_joint_torque(std::size_t arm, std::size_t joint, double torque) {
  impl_->arm_at(arm).body->addJointTorque(static_cast<int>(joint), torque);
}

void PhysicsWorld::set_motor(std::size_t a, std::size_t joint, double velocity,
                             double max_impulse) {
  btMultiBodyJointMotor* motor = impl_->arm_at(a).motors.at(joint);
  if (!motor) throw std::logic_error("joint " + std::to_string(joint) + " has no motor");
  motor->setVelocityTarget(velocity, 1.0);
  motor->setMaxAppliedImpulse(max_impulse);
}

void PhysicsWorld::add_end_effector_force(std::size_t a, const Eigen::Vector3d& force) {
  Arm& arm = impl_->arm_at(a);
  btMultiBody* mb = arm.body;
  const int last = mb->getNumLinks() - 1;
  const btTransform& link = mb->getLink(last).m_cachedWorldTransform;
  const btVector3 tip = link * btVector3{0, 0, arm.spec.links[last].length / 2.0};
  const btVector3 f = to_bt(force);
  // Bullet applies link forces at the centre of mass: add the moment of the offset.
  mb->addLinkForce(last, f);
  mb->addLinkTorque(last, (tip - link.getOrigin()).cross(f));
}

void PhysicsWorld::step(double dt) {
  for (Arm& arm : impl_->arms) {
    for (int j = 0; j < arm.body->getNumLinks(); ++j) {
      const double c = arm.joint_damping[j];
      if (c > 0.0) arm.body->addJointTorque(j, -c * arm.body->getJointVel(j));
    }
  }
  Impl& w = *impl_;
  if (w.can_step_directly(dt)) {
    // No constraint can act in this step (no motors, every joint clear of its limits), so
    // do only what the world's step does for a free multibody: gravity as link forces, the
    // articulated-body algorithm (qdd, qd += qdd dt), positions. Bit-identical to
    // stepSimulation here (physics_bench compares the two), and about half the
    // instructions: the collision pipeline, islands and constraint set-up are skipped.
    const btVector3 g = w.world.getGravity();
    for (Arm& arm : w.arms) {
      btMultiBody* mb = arm.body;
      for (int j = 0; j < mb->getNumLinks(); ++j) mb->addLinkForce(j, g * mb->getLinkMass(j));
      mb->computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt, w.scratch_r, w.scratch_v,
                                                               w.scratch_m, false, false, false);
      mb->clearForcesAndTorques();
      mb->stepPositionsMultiDof(dt);
    }
    w.last_step_direct = true;
  } else {
    for (Arm& arm : w.arms) {
      arm.body->updateCollisionObjectWorldTransforms(w.scratch_rot, w.scratch_pos);
      Impl::clear_limit_impulses(arm);
    }
    // Exactly one internal step of dt (maxSubSteps 1, fixedTimeStep dt): Bullet's defaults
    // would interpolate and drop the applied forces (PHYSICS-PITFALLS.md).
    w.world.stepSimulation(dt, 1, dt);
    w.last_step_direct = false;
  }
  w.last_dt = dt;
  for (Arm& arm : w.arms) arm.body->forwardKinematics(w.scratch_rot, w.scratch_pos);
}

double PhysicsWorld::motor_torque(std::size_t a, std::size_t joint) const {
  const btMultiBodyJointMotor* motor = impl_->arm_at(a).motors.at(joint);
  if (!motor || impl_->last_dt <= 0.0) return 0.0;
  return const_cast<btMultiBodyJointMotor*>(motor)->getAppliedImpulse(0) / impl_->last_dt;
}

bool PhysicsWorld::limit_active(std::size_t a, std::size_t joint) const {
  auto* limit = impl_->arm_at(a).limits.at(joint);
  if (impl_->last_step_direct) return false;  // the solver did not run: its impulses are stale
  return limit->getAppliedImpulse(0) != 0.0 || limit->getAppliedImpulse(1) != 0.0;
}

}  // namespace imp::physics
