#include "imp/learner/online_learning.hpp"

#include "imp/common/random.hpp"
#include "imp/physics/episode_io.hpp"

#include <algorithm>
#include <memory>
#include <optional>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imp::learn {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("online learning: " + what);
}

double sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

}  // namespace

OnlineResult run_online(const ExperimentSpec& spec_in, const std::vector<double>& start,
                        const OnlineSettings& s) {
  ExperimentSpec spec = spec_in;
  const double period = spec.scene.at("timing").value("control_period", 1.0 / 60.0);
  require(s.duration_s > 0.0 && std::isfinite(s.duration_s) && s.duration_s <= 1.0e6,
          "duration must be in (0, 1e6] s");
  const auto steps = static_cast<std::size_t>(std::llround(s.duration_s / period));
  const auto window = static_cast<std::size_t>(std::llround(s.window_s / period));
  const auto settle = static_cast<std::size_t>(std::llround(s.settle_s / period));
  require(window >= 2, "window must be at least two control steps");
  require(settle < window, "settle time must be shorter than the window");
  require(steps >= 2 * window, "duration must hold at least one pair of windows");
  require(s.perturbation > 0.0 && s.perturbation < 0.5, "perturbation must be in (0, 0.5)");
  require(s.min_step > 0.0 && s.min_step <= s.initial_step && s.initial_step <= s.max_step &&
              s.max_step <= 1.0,
          "steps must satisfy 0 < min_step <= initial_step <= max_step <= 1");
  spec.scene["timing"]["steps"] = steps;

  ExperimentSetup setup(spec);
  const OptimizerSettings box = setup.optimizer_settings();
  const std::size_t n = box.lower.size();
  require(start.size() == n, "start has " + std::to_string(start.size()) + " weights, the policy " +
                                 std::to_string(n));
  std::vector<double> u(n), step(n, s.initial_step), last_sign(n, 0.0), delta(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    require(start[i] >= box.lower[i] && start[i] <= box.upper[i], "start outside the weight box");
    u[i] = (start[i] - box.lower[i]) / (box.upper[i] - box.lower[i]);
  }
  const double c = s.perturbation;
  auto clamp_centre = [&](double v) { return std::clamp(v, c, 1.0 - c); };
  for (double& v : u) v = clamp_centre(v);
  auto weights_at = [&](double side) {
    std::vector<double> w(n);
    for (std::size_t i = 0; i < n; ++i) {
      w[i] = box.lower[i] + (u[i] + side * c * delta[i]) * (box.upper[i] - box.lower[i]);
    }
    return w;
  };

  Xoshiro256 rng(s.seed);
  auto draw_directions = [&] {
    for (double& d : delta) d = (rng.next() >> 63) ? 1.0 : -1.0;
  };

  OnlineResult out;
  const Policy& policy = setup.policy();
  const physics::Impedance base = setup.base_impedance();
  policy::FeatureState features;
  std::vector<double> current;
  double mark = 0.0;        // energy at the end of the settling time
  double power_plus = 0.0;  // the pair's first window

  // Episodic learning inside the run: the experiment's optimizer, one window per evaluation.
  std::unique_ptr<Optimizer> optimizer;
  std::uint64_t asked = 0;
  if (s.method == OnlineMethod::optimizer) {
    OptimizerSettings os = box;
    os.start = start;
    os.budget = steps / window + 1;
    optimizer = make_optimizer(spec.algorithm, os);
  }

  auto begin_window = [&](std::size_t k) {
    if (optimizer) {
      std::optional<Candidate> cand = optimizer->ask();
      if (cand) {
        current = cand->x;
        asked = cand->id;
      } else {
        current = optimizer->best_x();
        asked = 0;
      }
      out.windows.push_back({static_cast<double>(k) * period, current, 0.0});
      return;
    }
    const bool first_of_pair = (out.windows.size() % 2) == 0;
    if (first_of_pair) draw_directions();
    current = weights_at(first_of_pair ? 1.0 : -1.0);
    out.windows.push_back({static_cast<double>(k) * period, current, 0.0});
  };
  auto end_window = [&](double energy_now) {
    OnlineWindow& w = out.windows.back();
    w.mean_power = (energy_now - mark) / (static_cast<double>(window - settle) * period);
    if (optimizer) {
      if (asked != 0) optimizer->tell(asked, w.mean_power);
      return;
    }
    if (out.windows.size() % 2 == 1) {
      power_plus = w.mean_power;
      return;
    }
    const double diff = power_plus - w.mean_power;  // maximise: energy taken from the partner
    const double goal = box.goal == policy::Goal::maximize ? 1.0 : -1.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double g = sign(goal * diff * delta[i]);
      if (g == 0.0) continue;
      if (last_sign[i] != 0.0) {
        step[i] = std::clamp(g == last_sign[i] ? step[i] * 1.2 : step[i] * 0.5, s.min_step,
                             s.max_step);
      }
      last_sign[i] = g;
      u[i] = clamp_centre(u[i] + g * step[i]);
    }
  };

  physics::EpisodeOptions options;
  options.record = false;
  options.on_step = [&](const physics::StepObservation& obs, physics::Impedance& imp) {
    const std::size_t k = obs.step;
    if (k % window == 0) {
      if (k > 0) end_window(obs.energy_transferred);
      begin_window(k);
    }
    if (k % window == settle) mark = obs.energy_transferred;
    imp = policy.state_dependent() ? policy.impedance(current, policy.features(obs, features), base)
                                   : policy.impedance(current, base);
  };
  physics::EpisodeRunner runner(setup.scene());
  const physics::EpisodeResult r =
      runner.run(setup.trajectory(), policy.impedance(weights_at(1.0), base), options);
  out.summary = r.summary;
  // The last window ends with the run: score it from the summary's total.
  if (r.summary.status == physics::EpisodeStatus::ok && steps % window == 0) {
    end_window(r.summary.energy_transferred);
  } else if (!out.windows.empty()) {
    out.windows.pop_back();  // cut short: not a whole window
  }
  out.final_weights = optimizer ? optimizer->best_x() : weights_at(0.0);
  return out;
}

}  // namespace imp::learn
