#pragma once
// One experiment over several trajectory seeds: the objective a policy is trained on (the mean
// over training seeds) and the values it is judged by (each held-out seed). A seed replaces
// every seed of the trajectory spec, as `imp episode --seed` does: the random joint targets,
// the partner's frequency modulation (chirp start and duration, step times), the PRBS force.

#include "imp/learner/experiment.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace imp::learn {

/// The experiment with every seed of its trajectory spec set to `seed`.
ExperimentSpec with_trajectory_seed(const ExperimentSpec& spec, std::uint64_t seed);

/// The experiment's policy evaluated on one episode per seed (one Bullet world per seed).
class SeedSet {
 public:
  SeedSet(const ExperimentSpec& spec, const std::vector<std::uint64_t>& seeds);
  const std::vector<std::uint64_t>& seeds() const { return seeds_; }
  /// The objective per seed, in the order of seeds(); NaN for a failed episode.
  std::vector<double> values(const std::vector<double>& weights);
  /// Their mean (NaN if any is NaN): the training objective.
  double mean(const std::vector<double>& weights);
  ExperimentSetup& setup(std::size_t i) { return *setups_[i]; }

 private:
  std::vector<std::uint64_t> seeds_;
  std::vector<std::unique_ptr<ExperimentSetup>> setups_;
};

}  // namespace imp::learn
