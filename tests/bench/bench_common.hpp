#pragma once
// Shared by the physics_bench engines: the paper-config1 inputs and the PID/spring arithmetic
// that the bare loops repeat inline (the same operations, in the same order, as JointServo and
// spring_between, so that the bare Bullet loop reproduces our runner bit for bit).

#include "imp/generator/sampled_trajectory.hpp"
#include "imp/physics/scene.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace bench {

struct Inputs {
  imp::physics::Scene scene;
  imp::gen::SampledTrajectory trajectory;
};

/// deploy/scenes/paper-config1.json and deploy/trajectories/paper-config1.json under `root`.
Inputs load_paper_config1(const std::string& root);

/// Per-joint torque PID parameters of the learner arm (the scene's impedance).
struct Pid {
  double kp = 0.0, ki = 0.0, kd = 0.0, limit = 0.0;
};
std::vector<Pid> learner_pids(const imp::physics::Scene& scene);

/// tau = kp e + ki I + kd de, clamped, with JointServo's anti-windup (same arithmetic).
inline double pid_torque(const Pid& p, double& integral, double e, double de, double dt) {
  const double unintegrated = p.kp * e + p.kd * de;
  const double candidate = integral + e * dt;
  const double trial = unintegrated + p.ki * candidate;
  const bool winding_up = std::fabs(trial) > p.limit && (trial > 0.0) == (e > 0.0);
  if (!winding_up) integral = candidate;
  if (p.ki > 0.0) {
    const double max_integral = p.limit / p.ki;
    integral = std::clamp(integral, -max_integral, max_integral);
  }
  return std::clamp(unintegrated + p.ki * integral, -p.limit, p.limit);
}

/// RMS and max of the element-wise difference of two equally long logs (inf if sizes differ).
struct Diff {
  double rms = 0.0, max = 0.0;
};
Diff compare(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace bench
