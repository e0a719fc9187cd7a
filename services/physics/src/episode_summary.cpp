#include "imp/physics/episode_summary.hpp"

#include <algorithm>
#include <cmath>

namespace imp::physics {

SummaryAccumulator::SummaryAccumulator(std::size_t learner_joints) : sq_error_(learner_joints, 0.0) {}

double SummaryAccumulator::joint(std::size_t j, double e, double kp) {
  sq_error_[j] += e * e;
  return 0.5 * kp * e * e;
}

void SummaryAccumulator::torque(double tau) { peak_torque_ = std::max(peak_torque_, std::fabs(tau)); }

void SummaryAccumulator::end_step(double joint_energy, double spring_energy, double step_work,
                                  bool limit_hit) {
  work_ += step_work;
  limit_hits_ += limit_hit ? 1 : 0;
  spring_ += spring_energy;
  joint_energy_ += joint_energy;
}

void SummaryAccumulator::finish(std::size_t steps, EpisodeSummary& sum) const {
  const double n = static_cast<double>(std::max<std::size_t>(steps, 1));
  sum.mean_spring_energy = spring_ / n;
  sum.mean_joint_spring_energy = joint_energy_ / n;
  sum.mean_elastic_energy = sum.mean_spring_energy + sum.mean_joint_spring_energy;
  sum.tracking_rmse.resize(sq_error_.size());
  for (std::size_t j = 0; j < sq_error_.size(); ++j) sum.tracking_rmse[j] = std::sqrt(sq_error_[j] / n);
  sum.energy_transferred = work_;
  sum.peak_torque = peak_torque_;
  sum.limit_hits = limit_hits_;
}

void SummaryAccumulator::partial(EpisodeSummary& sum) const {
  sum.mean_spring_energy = spring_;
  sum.mean_joint_spring_energy = joint_energy_;
  sum.peak_torque = peak_torque_;
  sum.limit_hits = limit_hits_;
}

}  // namespace imp::physics
