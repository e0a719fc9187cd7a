#pragma once
// How an episode's record becomes its summary (EpisodeSummary), shared by the simulator
// (EpisodeRunner) and the hardware episodes of imp-arm-bridge --worker, so that both report
// the same quantities computed the same way, in the same floating-point order:
//   per control step k, at its end: joint spring energy sum_j 0.5 kp_j e_j^2 with
//   e_j = q_target_j(t_k+1) - q_j(t_k+1) and the step's kp; the interaction spring's energy;
//   the partner's work in the step; whether a joint touched a limit; |torque| for the peak;
//   at the end: means over the steps, per-joint RMSE of e, the total work.

#include "imp/physics/episode.hpp"

#include <cstddef>
#include <vector>

namespace imp::physics {

class SummaryAccumulator {
 public:
  explicit SummaryAccumulator(std::size_t learner_joints);
  /// Learner joint j at the end of a step: error e (rad), the step's kp. Returns 0.5 kp e^2.
  double joint(std::size_t j, double e, double kp);
  void torque(double tau);
  /// Closes a step: its joint spring energy (the sum of joint()'s returns), the interaction
  /// spring's energy, the partner's work in the step (J), whether a joint hit a limit.
  void end_step(double joint_energy, double spring_energy, double step_work, bool limit_hit);
  /// Means and RMSE over `steps` control steps (the episode's length, at least 1), written
  /// into `sum`'s quantities; status, reason and steps_completed are left to the caller.
  void finish(std::size_t steps, EpisodeSummary& sum) const;
  /// An episode that ended early (diverged): the peak torque and limit hits so far and the
  /// energies' running sums (not means), as the summary of a failed episode has always carried.
  void partial(EpisodeSummary& sum) const;

 private:
  std::vector<double> sq_error_;
  double spring_ = 0.0, joint_energy_ = 0.0, work_ = 0.0, peak_torque_ = 0.0;
  std::size_t limit_hits_ = 0;
};

}  // namespace imp::physics
