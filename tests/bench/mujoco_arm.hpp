#pragma once
// "mujoco": the paper-config1 arm in MuJoCo 2.2 (MJCF written from the scene), stepped by a
// hand-written loop with the same inline torque PID (qfrc_applied) and the same spring
// (xfrc_applied at the end-effector body's COM: force plus the moment of the COM-to-tip
// offset). Only built with IMP_HAVE_MUJOCO.

#include "bench_common.hpp"

#include "imp/generator/sampled_trajectory.hpp"
#include "imp/physics/scene.hpp"

#include <memory>
#include <string>
#include <vector>

namespace bench {

/// The MJCF of the scene's (single) learner arm; see mujoco_arm.cpp for the choices.
/// contact = false adds <flag contact="disable"/>: MuJoCo then skips mj_collision (its
/// broadphase runs every step even when no geom can collide).
std::string mujoco_mjcf(const imp::physics::Scene& scene, bool contact = true);

class MujocoArm {
 public:
  /// Throws std::runtime_error. `contact` as in mujoco_mjcf.
  explicit MujocoArm(const imp::physics::Scene& scene, bool contact = true);
  ~MujocoArm();
  MujocoArm(const MujocoArm&) = delete;
  MujocoArm& operator=(const MujocoArm&) = delete;

  /// One episode from a hand reset. If q_log is given, appends the joint angles at the end of
  /// every control step (steps x joints).
  void run_episode(const imp::gen::SampledTrajectory& traj, std::vector<double>* q_log);

  /// Model checks: masses and inertias against the scene's boxes, the hinge sign (q0 > 0 must
  /// move the tip towards +x, as in the scene's convention), the data buffer size. One line
  /// each; an entry starting with "FAIL" is a mismatch.
  std::vector<std::string> check_model() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bench
