#include "imp/learner/seed_set.hpp"

#include <cmath>
#include <limits>

namespace imp::learn {

ExperimentSpec with_trajectory_seed(const ExperimentSpec& spec, std::uint64_t seed) {
  ExperimentSpec out = spec;
  nlohmann::json& t = out.trajectory;
  if (t.contains("joints") && t["joints"].value("type", "") == "random_interpolated") {
    t["joints"]["seed"] = seed;
  }
  if (t.contains("partner")) {
    nlohmann::json& p = t["partner"];
    if (p.value("type", "") == "lemniscate" && p.contains("modulation") &&
        p["modulation"].value("type", "constant") != "constant") {
      p["modulation"]["seed"] = seed;
    }
    if (p.value("type", "") == "force" && p.value("signal", "") == "prbs") p["seed"] = seed;
  }
  out.trajectory_origin = spec.trajectory_origin + " (seed " + std::to_string(seed) + ")";
  return out;
}

SeedSet::SeedSet(const ExperimentSpec& spec, const std::vector<std::uint64_t>& seeds)
    : seeds_(seeds) {
  for (std::uint64_t s : seeds_) {
    setups_.push_back(std::make_unique<ExperimentSetup>(with_trajectory_seed(spec, s)));
  }
}

std::vector<double> SeedSet::values(const std::vector<double>& weights) {
  std::vector<double> out;
  out.reserve(setups_.size());
  for (auto& s : setups_) out.push_back(s->evaluate(weights).value);
  return out;
}

double SeedSet::mean(const std::vector<double>& weights) {
  const std::vector<double> v = values(weights);
  double sum = 0.0;
  for (double x : v) {
    if (!std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
    sum += x;
  }
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : sum / static_cast<double>(v.size());
}

}  // namespace imp::learn
