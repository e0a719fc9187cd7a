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
  /// world: btMultiBodyDynamicsWorld::stepSimulation(dt, 1, dt) every step.
  /// direct: the btMultiBody is stepped by hand (gravity forces, ABA with the velocity
  ///   update, stepPositionsMultiDof, forwardKinematics), skipping the world's collision
  ///   detection, islands and constraint solver, while no joint is within `limit_margin` of a
  ///   limit (predicted one step ahead); a step near a limit falls back to stepSimulation.
  ///   A prototype for "what would make ours faster", see docs/benchmarks.md.
  enum class Mode { world, direct };

  /// Uses the scene's learner arm (single arm), its gains, the partner spring and the timing.
  explicit BareBulletArm(const imp::physics::Scene& scene, Mode mode = Mode::world);
  ~BareBulletArm();
  BareBulletArm(const BareBulletArm&) = delete;
  BareBulletArm& operator=(const BareBulletArm&) = delete;

  /// One episode from an exact reset. If q_log is given, appends the joint angles at the end
  /// of every control step (steps x joints).
  void run_episode(const imp::gen::SampledTrajectory& traj, std::vector<double>* q_log);

  /// direct mode: physics steps that fell back to stepSimulation since construction.
  std::size_t fallback_steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bench
