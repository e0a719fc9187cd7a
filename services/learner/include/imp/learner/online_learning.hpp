#pragma once
// Online learning (issue 11 item 6, the paper's future work): the impedance is learned during
// one long run, from the energy the partner transfers in short windows, instead of from whole
// episodes.
//
// The run is cut into windows of `window_s` seconds; the policy's weights change only at window
// boundaries. Windows come in pairs: the first runs the current point u + c D, the second
// u - c D (u in box-normalised coordinates, D a seeded random vector of +-1: a simultaneous
// perturbation), and each window's value is the partner's mean power after `settle_s` (the
// switching transient is not scored). After a pair every coordinate moves by its own step in
// the direction of sign((P+ - P-) D_i); a step grows by 1.2 when its sign repeats and halves
// when it flips (Rprop), within [min_step, max_step]. Sign steps make the rule independent of
// the power's scale, which changes with the partner's frequency. The two windows of a pair
// meet nearly the same partner, so a slow change of the partner does not bias the comparison.
//
// Deterministic: the same spec, start, settings and seed give the same run bit for bit.

#include "imp/learner/experiment.hpp"

#include <cstdint>
#include <vector>

namespace imp::learn {

/// How the weights change between windows: "spsa" (the pairs above) or "dhc" (each window is
/// one evaluation of the experiment's optimizer: episodic learning whose episodes are windows
/// of the same run, the arm not reset between them).
enum class OnlineMethod { spsa, optimizer };

struct OnlineSettings {
  OnlineMethod method = OnlineMethod::spsa;
  double duration_s = 120.0;   ///< simulated time of the one run (replaces the scene's steps)
  double window_s = 1.0;       ///< s, one candidate per window
  double settle_s = 0.25;      ///< s at the start of a window that is not scored
  double perturbation = 0.01;  ///< c, fraction of the weight box
  double initial_step = 0.02;  ///< fraction of the box
  double min_step = 0.001;
  double max_step = 0.1;
  std::uint64_t seed = 1;      ///< the perturbation directions
};

struct OnlineWindow {
  double start_time = 0.0;      ///< s
  std::vector<double> weights;  ///< what ran in this window
  double mean_power = 0.0;      ///< W, after the settling time
};

struct OnlineResult {
  std::vector<OnlineWindow> windows;
  std::vector<double> final_weights;  ///< the centre point after the last update
  physics::EpisodeSummary summary;    ///< of the whole run (energy_transferred: all of it)
};

/// Throws std::invalid_argument on settings out of range (window shorter than two control
/// steps, settle >= window, non-positive steps) or a start of the wrong size / outside the box.
OnlineResult run_online(const ExperimentSpec& spec, const std::vector<double>& start_weights,
                        const OnlineSettings& settings);

}  // namespace imp::learn
