#pragma once
// One-joint impedance matching as a test problem: the energy the oscillating partner
// transfers to the arm in one episode, as a function of the learned joint's (kp, kd), and the
// closed-form optimum of the linearised model (docs/impedance-matching.md).

#include "imp/generator/sampled_trajectory.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/scene.hpp"

#include <cstddef>
#include <string>

namespace imp::test {

struct Gains {
  double kp = 0.0;
  double kd = 0.0;
};

class MatchingProblem {
 public:
  /// Scene and trajectory file names under deploy/ (e.g. "match-1dof").
  MatchingProblem(const std::string& scene, const std::string& trajectory, std::size_t joint = 0);
  /// Energy transferred (J) with the learned joint at these gains; NaN if the episode failed.
  double energy(const Gains& g);
  /// Complex-conjugate match of a one-link arm (without a partner body: kd = c L^2,
  /// kp = J w^2 - k L^2 + m g L / 2).
  Gains analytic() const;
  const physics::Scene& scene() const { return scene_; }

 private:
  physics::Scene scene_;
  gen::SampledTrajectory trajectory_;
  double omega_ = 0.0;
  std::size_t joint_ = 0;
  physics::EpisodeRunner runner_;
};

}  // namespace imp::test
