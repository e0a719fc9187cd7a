#pragma once
// "bare": the paper-config1 arm as a btMultiBody in a btMultiBodyDynamicsWorld, stepped by a
// hand-written loop without our layers (no PhysicsWorld, no EpisodeRunner, no records, no
// checks): inline torque PID, inline spring at the end effector, stepSimulation(dt, 1, dt),
// forwardKinematics. The world is built here by hand with the same masses, inertias, offsets,
// gravity, limits and marker colliders as services/physics/src/physics_world.cpp.

#include "bench_common.hpp"

#include "imp/generator/sampled_trajectory.hpp"
#include "imp/physics/scene.hpp"

#include <memory>
#include <vector>

namespace bench {

class BareBulletArm {
 public:
  /// Uses the scene's learner arm (single arm), its gains, the partner spring and the timing.
  explicit BareBulletArm(const imp::physics::Scene& scene);
  ~BareBulletArm();
  BareBulletArm(const BareBulletArm&) = delete;
  BareBulletArm& operator=(const BareBulletArm&) = delete;

  /// One episode from an exact reset. If q_log is given, appends the joint angles at the end
  /// of every control step (steps x joints).
  void run_episode(const imp::gen::SampledTrajectory& traj, std::vector<double>* q_log);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bench
