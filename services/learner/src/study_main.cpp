// imp-study: the science studies of issue 11 that need many episodes in one process.
//   imp-study heldout --network EXP --constant EXP --train 1-4 --test 101-110 [--grid 25]
//       the network policy (trained on the mean over training seeds) against the best
//       constant impedance of a grid (chosen on the same seeds), both judged on held-out seeds;
//       a seed replaces the trajectory's seeds and the scene's spring-modulation seed
//   imp-study online EXP [--duration 240] [--window 1] [--settle 0.25] [--seed 1]
//       online learning in one long run (SPSA pairs of windows) against episodic learning at
//       the same simulated time (the experiment's optimizer, one evaluation per episode-long
//       window) and the best constant impedance of a grid over the same run
// Both print a table and, with --json FILE, write every number (docs/non-stationary.md).

#include "imp/common/version.hpp"
#include "imp/common/random.hpp"
#include "imp/learner/blockwise.hpp"
#include "imp/learner/online_learning.hpp"
#include "imp/learner/seed_set.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using imp::learn::ExperimentSpec;
using imp::learn::SeedSet;

/// "1-4,7,9-10" -> {1,2,3,4,7,9,10}.
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  std::vector<std::uint64_t> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    const std::size_t dash = item.find('-');
    try {
      const std::uint64_t a = std::stoull(item.substr(0, dash));
      const std::uint64_t b = dash == std::string::npos ? a : std::stoull(item.substr(dash + 1));
      if (b < a || b - a > 10000) throw std::invalid_argument("range");
      for (std::uint64_t s = a; s <= b; ++s) out.push_back(s);
    } catch (const std::exception&) {
      throw std::invalid_argument("seed list '" + text + "': expected e.g. 1-4,7 (got '" + item +
                                  "')");
    }
    pos = comma + 1;
  }
  return out;
}

/// The experiment with its scene's spring-modulation seed set to `seed` (a partner whose
/// stiffness changes at times the seed draws, scene key partner.spring_modulation), so that a
/// seed is a new partner whether the trajectory or the scene draws its changes.
/// with_trajectory_seed sets only the trajectory's seeds.
ExperimentSpec with_scene_seed(const ExperimentSpec& spec, std::uint64_t seed) {
  ExperimentSpec out = spec;
  if (out.scene.contains("partner") && out.scene["partner"].contains("spring_modulation") &&
      out.scene["partner"]["spring_modulation"].value("type", "constant") != "constant") {
    out.scene["partner"]["spring_modulation"]["seed"] = seed;
    out.scene_origin = spec.scene_origin + " (seed " + std::to_string(seed) + ")";
  }
  return out;
}

/// SeedSet over both files' seeds: one SeedSet of one seed per seed, each on the experiment
/// with_scene_seed gives. Values and mean are computed as SeedSet's (same order, same sum).
class Seeds {
 public:
  Seeds(const ExperimentSpec& spec, const std::vector<std::uint64_t>& seeds) {
    for (std::uint64_t s : seeds) {
      sets_.push_back(std::make_unique<SeedSet>(with_scene_seed(spec, s),
                                                std::vector<std::uint64_t>{s}));
    }
  }
  std::vector<double> values(const std::vector<double>& weights) {
    std::vector<double> out;
    out.reserve(sets_.size());
    for (auto& set : sets_) out.push_back(set->values(weights).front());
    return out;
  }
  double mean(const std::vector<double>& weights) {
    const std::vector<double> v = values(weights);
    double sum = 0.0;
    for (double x : v) {
      if (!std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
      sum += x;
    }
    return v.empty() ? std::numeric_limits<double>::quiet_NaN()
                     : sum / static_cast<double>(v.size());
  }
  imp::learn::ExperimentSetup& setup(std::size_t i) { return sets_[i]->setup(0); }

 private:
  std::vector<std::unique_ptr<SeedSet>> sets_;
};

struct Stats {
  double median, worst, best, mean;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  double sum = 0.0;
  for (double x : v) sum += x;
  const double med = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return {med, v.front(), v.back(), sum / static_cast<double>(n)};
}

/// Every point of an N^d grid over the weight box (d <= 2).
std::vector<std::vector<double>> grid_points(const imp::learn::OptimizerSettings& box,
                                             std::size_t n) {
  const std::size_t d = box.lower.size();
  if (d < 1 || d > 2) throw std::invalid_argument("the constant policy must have 1 or 2 weights");
  auto node = [&](std::size_t dim, std::size_t i) {
    return box.lower[dim] + (box.upper[dim] - box.lower[dim]) * static_cast<double>(i) /
                                static_cast<double>(n - 1);
  };
  std::vector<std::vector<double>> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (d == 1) {
      out.push_back({node(0, i)});
      continue;
    }
    for (std::size_t j = 0; j < n; ++j) out.push_back({node(0, i), node(1, j)});
  }
  return out;
}

nlohmann::json impedance_json(const imp::learn::ExperimentSetup& setup,
                              const std::vector<double>& w) {
  if (w.empty()) return nullptr;  // no finite value was found
  const imp::physics::Impedance imp = setup.policy().impedance(w, setup.base_impedance());
  nlohmann::json j = nlohmann::json::array();
  for (const auto& joint : imp.joints) j.push_back({{"kp", joint.kp}, {"kd", joint.kd}});
  return j;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  if (path.empty()) return;
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << j.dump(2) << "\n";
}

int run_heldout(const std::string& network_path, const std::string& constant_path,
                const std::string& train_text, const std::string& test_text, std::size_t grid,
                const std::string& json_path, bool warm_start) {
  const std::vector<std::uint64_t> train = parse_seeds(train_text);
  const std::vector<std::uint64_t> test = parse_seeds(test_text);
  for (std::uint64_t s : test) {
    if (std::find(train.begin(), train.end(), s) != train.end()) {
      throw std::invalid_argument("seed " + std::to_string(s) + " is both a training and a test seed");
    }
  }
  const ExperimentSpec net_spec = imp::learn::load_experiment(network_path);
  const ExperimentSpec const_spec = imp::learn::load_experiment(constant_path);

  // The constant impedance: the grid node with the best mean over the training seeds.
  Seeds const_train(const_spec, train), const_test(const_spec, test);
  const auto box = const_train.setup(0).optimizer_settings();
  std::vector<double> best_const;
  double best_const_value = -INFINITY;
  const double sgn = box.goal == imp::policy::Goal::maximize ? 1.0 : -1.0;
  // Also the best node per held-out seed, in hindsight: the most any constant could get there.
  std::vector<double> oracle(test.size(), -INFINITY);
  for (const auto& w : grid_points(box, grid)) {
    const double v = const_train.mean(w);
    if (std::isfinite(v) && sgn * v > best_const_value) {
      best_const_value = sgn * v;
      best_const = w;
    }
    const std::vector<double> t = const_test.values(w);
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (std::isfinite(t[i])) oracle[i] = std::max(oracle[i], sgn * t[i]);
    }
  }
  if (best_const.empty()) throw std::runtime_error("every grid node failed");

  // The network: the experiment's optimizer on the mean over the training seeds.
  Seeds net_train(net_spec, train), net_test(net_spec, test);
  auto settings = net_train.setup(0).optimizer_settings();
  if (warm_start) {
    // The network starts as the grid's constant: each output's bias weight (the last of its
    // row when there is no hidden layer) set to the constant's, every input weight 0.
    if (!net_spec.policy.hidden.empty() || net_spec.policy.outputs.size() != best_const.size()) {
      throw std::invalid_argument("--warm-start needs a network without hidden layers and one "
                                  "output per weight of the constant policy");
    }
    const std::size_t row = settings.lower.size() / best_const.size();
    settings.start.assign(settings.lower.size(), 0.0);
    for (std::size_t k = 0; k < best_const.size(); ++k) settings.start[k * row + row - 1] = best_const[k];
  }
  auto optimizer = imp::learn::make_optimizer(net_spec.algorithm, settings);
  imp::learn::run_sequential(*optimizer, [&](const std::vector<double>& w) { return net_train.mean(w); });
  const std::vector<double> net_w = optimizer->best_x();

  const std::vector<double> net_values = net_test.values(net_w);
  const std::vector<double> const_values = const_test.values(best_const);
  std::vector<double> margin, margin_oracle;
  nlohmann::json rows = nlohmann::json::array();
  std::printf("%8s %14s %14s %14s %10s %12s\n", "seed", "network", "constant", "best const",
              "margin %", "vs best %");
  for (std::size_t i = 0; i < test.size(); ++i) {
    const double m = 100.0 * (net_values[i] - const_values[i]) / std::fabs(const_values[i]);
    const double mo = 100.0 * (net_values[i] - sgn * oracle[i]) / std::fabs(oracle[i]);
    margin.push_back(m);
    margin_oracle.push_back(mo);
    std::printf("%8llu %14.6g %14.6g %14.6g %10.2f %12.2f\n",
                static_cast<unsigned long long>(test[i]), net_values[i], const_values[i],
                sgn * oracle[i], m, mo);
    rows.push_back({{"seed", test[i]}, {"network", net_values[i]}, {"constant", const_values[i]},
                    {"best_constant_in_hindsight", sgn * oracle[i]}, {"margin_percent", m},
                    {"margin_vs_hindsight_percent", mo}});
  }
  const Stats s = stats(margin), so = stats(margin_oracle);
  std::printf("margin over the grid's constant (chosen on training seeds): median %.2f%%, worst %.2f%%, best %.2f%%\n",
              s.median, s.worst, s.best);
  std::printf("margin over the best constant per held-out seed (hindsight): median %.2f%%, worst %.2f%%, best %.2f%%\n",
              so.median, so.worst, so.best);
  std::printf("network: %s, %zu weights, train mean %.6g; constant: %s\n",
              net_spec.name.c_str(), net_w.size(), optimizer->best_value(),
              impedance_json(const_train.setup(0), best_const).dump().c_str());
  write_json(json_path,
             {{"network_experiment", network_path}, {"constant_experiment", constant_path},
              {"train_seeds", train}, {"test_seeds", test}, {"grid", grid}, {"warm_start", warm_start},
              {"network_weights", net_w}, {"network_train_mean", optimizer->best_value()},
              {"network_evaluations", optimizer->progress().evaluations},
              {"constant_weights", best_const}, {"constant_train_mean", sgn * best_const_value},
              {"constant_impedance", impedance_json(const_train.setup(0), best_const)},
              {"rows", rows},
              {"margin_percent", {{"median", s.median}, {"worst", s.worst}, {"best", s.best}}},
              {"margin_vs_hindsight_percent",
               {{"median", so.median}, {"worst", so.worst}, {"best", so.best}}}});
  return 0;
}

int run_online_study(const std::string& path, imp::learn::OnlineSettings s, double episode_s,
                     std::size_t grid, const std::string& start_text, const std::string& json_path,
                     long long trajectory_seed) {
  const ExperimentSpec spec =
      trajectory_seed < 0
          ? imp::learn::load_experiment(path)
          : with_scene_seed(imp::learn::with_trajectory_seed(
                                imp::learn::load_experiment(path),
                                static_cast<std::uint64_t>(trajectory_seed)),
                            static_cast<std::uint64_t>(trajectory_seed));
  ExperimentSpec long_spec = spec;
  const double period = spec.scene.at("timing").value("control_period", 1.0 / 60.0);
  long_spec.scene["timing"]["steps"] = static_cast<std::size_t>(std::llround(s.duration_s / period));
  imp::learn::ExperimentSetup long_setup(long_spec);
  const auto box = long_setup.optimizer_settings();
  std::vector<double> start(box.lower.size());
  for (std::size_t i = 0; i < start.size(); ++i) start[i] = 0.5 * (box.lower[i] + box.upper[i]);
  if (!start_text.empty()) {
    start.clear();
    std::size_t pos = 0;
    while (pos <= start_text.size()) {
      const std::size_t comma = std::min(start_text.find(',', pos), start_text.size());
      const std::string item = start_text.substr(pos, comma - pos);
      std::size_t used = 0;
      double v = NAN;
      try {
        v = std::stod(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != item.size() || !std::isfinite(v)) {
        throw std::invalid_argument("--start '" + start_text + "': expected finite numbers separated by commas (got '" + item + "')");
      }
      start.push_back(v);
      pos = comma + 1;
    }
  }
  auto mean_power = [&](const std::vector<double>& w) {
    return long_setup.evaluate(w).value / s.duration_s;
  };

  imp::learn::OnlineSettings online = s;
  online.method = imp::learn::OnlineMethod::spsa;
  const imp::learn::OnlineResult on = imp::learn::run_online(spec, start, online);
  imp::learn::OnlineSettings episodic = s;
  episodic.method = imp::learn::OnlineMethod::optimizer;
  episodic.window_s = episode_s;
  episodic.settle_s = 0.0;
  const imp::learn::OnlineResult ep = imp::learn::run_online(spec, start, episodic);

  double best = -INFINITY;
  std::vector<double> best_w;
  if (grid > 0 && box.lower.size() <= 2) {
    for (const auto& w : grid_points(box, grid)) {
      const double v = mean_power(w);
      if (std::isfinite(v) && v > best) {
        best = v;
        best_w = w;
      }
    }
  }
  const double p_online = on.summary.energy_transferred / s.duration_s;
  const double p_episodic = ep.summary.energy_transferred / s.duration_s;
  const double p_start = mean_power(start);
  // The last quarter of the run: what each has learned by then.
  auto tail_power = [&](const imp::learn::OnlineResult& r) {
    double sum = 0.0, n = 0.0;
    for (const auto& w : r.windows) {
      if (w.start_time >= 0.75 * s.duration_s) {
        sum += w.mean_power;
        n += 1.0;
      }
    }
    return n > 0 ? sum / n : NAN;
  };
  std::printf("%-44s %12s %14s\n", "", "mean power W", "last quarter W");
  std::printf("%-44s %12.6g %14s\n", "start impedance, held constant", p_start, "");
  std::printf("%-44s %12.6g %14.6g\n", "online (SPSA pairs of windows)", p_online, tail_power(on));
  std::printf("%-44s %12.6g %14.6g\n", ("episodic (" + spec.algorithm + ", " +
                                         std::to_string(ep.windows.size()) + " episodes)").c_str(),
              p_episodic, tail_power(ep));
  if (!best_w.empty()) {
    std::printf("%-44s %12.6g %14s\n", "best constant of the grid (hindsight)", best, "");
  }
  std::printf("online final: %s; episodic best: %s\n",
              impedance_json(long_setup, on.final_weights).dump().c_str(),
              impedance_json(long_setup, ep.final_weights).dump().c_str());
  nlohmann::json windows = nlohmann::json::array();
  for (const auto& w : on.windows) {
    windows.push_back({{"t", w.start_time}, {"power", w.mean_power},
                       {"impedance", impedance_json(long_setup, w.weights)}});
  }
  nlohmann::json ep_windows = nlohmann::json::array();
  for (const auto& w : ep.windows) {
    ep_windows.push_back({{"t", w.start_time}, {"power", w.mean_power},
                          {"impedance", impedance_json(long_setup, w.weights)}});
  }
  write_json(json_path,
             {{"experiment", path}, {"trajectory_seed", trajectory_seed}, {"duration_s", s.duration_s}, {"window_s", s.window_s},
              {"settle_s", s.settle_s}, {"episode_s", episode_s}, {"min_step", s.min_step},
              {"initial_step", s.initial_step}, {"max_step", s.max_step}, {"perturbation", s.perturbation}, {"seed", s.seed},
              {"start_power", p_start}, {"online_power", p_online},
              {"online_last_quarter_power", tail_power(on)}, {"episodic_power", p_episodic},
              {"episodic_last_quarter_power", tail_power(ep)},
              {"best_constant_power", best_w.empty() ? nlohmann::json() : nlohmann::json(best)},
              {"best_constant_impedance",
               best_w.empty() ? nlohmann::json() : impedance_json(long_setup, best_w)},
              {"online_final_impedance", impedance_json(long_setup, on.final_weights)},
              {"episodic_final_impedance", impedance_json(long_setup, ep.final_weights)},
              {"online_windows", windows}, {"episodic_windows", ep_windows}});
  return 0;
}

/// "0,1;2,3" -> {{0,1},{2,3}}.
std::vector<std::vector<std::size_t>> parse_blocks(const std::string& text) {
  std::vector<std::vector<std::size_t>> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t semi = std::min(text.find(';', pos), text.size());
    std::vector<std::size_t> block;
    for (std::uint64_t i : parse_seeds(text.substr(pos, semi - pos))) block.push_back(i);
    out.push_back(block);
    pos = semi + 1;
  }
  return out;
}

int run_blockwise_study(const std::string& path, const std::string& blocks_text, std::size_t budget,
                        std::size_t per_block, const std::string& seeds_text, double tolerance,
                        const std::string& json_path) {
  const ExperimentSpec spec = imp::learn::load_experiment(path);
  imp::learn::ExperimentSetup setup(spec);
  imp::learn::BlockwiseSettings b;
  b.blocks = parse_blocks(blocks_text);
  b.budget_per_block = per_block;
  auto f = [&](const std::vector<double>& w) { return setup.evaluate(w).value; };
  struct Run {
    std::uint64_t seed;
    imp::learn::LearningTrace all, blocks;
  };
  std::vector<Run> runs;
  double best = NAN;
  const auto base = setup.optimizer_settings();
  const double sgn = base.goal == imp::policy::Goal::maximize ? 1.0 : -1.0;
  for (std::uint64_t seed : parse_seeds(seeds_text)) {
    auto s = base;
    s.budget = budget;
    s.seed = seed;
    s.target.reset();
    // Both methods start at the same point, drawn from the seed (from one fixed start DHC's
    // first climb is the same for every seed).
    imp::Xoshiro256 rng(seed);
    s.start.assign(s.lower.size(), 0.0);
    for (std::size_t i = 0; i < s.start.size(); ++i) s.start[i] = rng.uniform(s.lower[i], s.upper[i]);
    Run r{seed, imp::learn::learn_all_at_once(spec.algorithm, s, f),
          imp::learn::learn_blockwise(spec.algorithm, s, b, f)};
    for (double v : {r.all.best_value, r.blocks.best_value}) {
      if (std::isfinite(v) && (!std::isfinite(best) || sgn * v > sgn * best)) best = v;
    }
    runs.push_back(r);
  }
  const double target = best - sgn * std::fabs(best) * tolerance / 100.0;
  std::printf("target: within %.3g%% of the best value any run found (%.6g): %.6g\n", tolerance,
              best, target);
  std::printf("%6s %16s %16s %14s %14s\n", "seed", "all at once", "block by block", "best (all)",
              "best (blocks)");
  nlohmann::json rows = nlohmann::json::array();
  for (const Run& r : runs) {
    const std::size_t ea = imp::learn::evaluations_to_reach(r.all, target, base.goal);
    const std::size_t eb = imp::learn::evaluations_to_reach(r.blocks, target, base.goal);
    auto shown = [](std::size_t e) { return e == 0 ? std::string("not reached") : std::to_string(e); };
    std::printf("%6llu %16s %16s %14.6g %14.6g\n", static_cast<unsigned long long>(r.seed),
                shown(ea).c_str(), shown(eb).c_str(), r.all.best_value, r.blocks.best_value);
    rows.push_back({{"seed", r.seed}, {"all_evaluations", ea}, {"blocks_evaluations", eb},
                    {"all_best", r.all.best_value}, {"blocks_best", r.blocks.best_value},
                    {"all_best_impedance", impedance_json(setup, r.all.best_x)},
                    {"blocks_best_impedance", impedance_json(setup, r.blocks.best_x)}});
  }
  write_json(json_path, {{"experiment", path}, {"blocks", blocks_text}, {"budget", budget},
                         {"budget_per_block", per_block}, {"tolerance_percent", tolerance},
                         {"best", best}, {"target", target}, {"rows", rows}});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"imp-study: held-out comparison of state-dependent and constant impedance, "
               "online against episodic learning (docs/non-stationary.md)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", imp::version_line("imp-study"));
  std::string network, constant, train = "1-4", test = "101-110", json;
  std::size_t grid = 25;
  auto* heldout = app.add_subcommand("heldout", "network policy vs the grid's best constant, held-out seeds");
  heldout->add_option("--network", network, "experiment whose policy has inputs")->required()->check(CLI::ExistingFile);
  heldout->add_option("--constant", constant, "experiment with a bias-only policy (1 or 2 weights)")->required()->check(CLI::ExistingFile);
  heldout->add_option("--train", train, "training seeds, e.g. 1-4")->capture_default_str();
  heldout->add_option("--test", test, "held-out seeds, e.g. 101-110")->capture_default_str();
  heldout->add_option("--grid", grid, "grid nodes per weight")->capture_default_str()->check(CLI::Range(2, 200));
  heldout->add_option("--json", json, "write the numbers here");
  bool warm_start = false;
  heldout->add_flag("--warm-start", warm_start, "start the network's search at the grid's constant (input weights 0)");

  std::string experiment, start;
  imp::learn::OnlineSettings os;
  double episode_s = 12.0;
  auto* online = app.add_subcommand("online", "online vs episodic learning in one long run");
  online->add_option("experiment", experiment, "experiment file")->required()->check(CLI::ExistingFile);
  online->add_option("--duration", os.duration_s, "simulated seconds")->capture_default_str()->check(CLI::Range(1.0, 1.0e5));
  online->add_option("--window", os.window_s, "online window, s")->capture_default_str()->check(CLI::Range(0.05, 1000.0));
  online->add_option("--settle", os.settle_s, "unscored start of a window, s")->capture_default_str()->check(CLI::Range(0.0, 1000.0));
  online->add_option("--perturbation", os.perturbation, "SPSA perturbation, fraction of the box")->capture_default_str()->check(CLI::Range(1e-6, 0.49));
  online->add_option("--min-step", os.min_step, "smallest SPSA step, fraction of the box")->capture_default_str()->check(CLI::Range(1e-6, 1.0));
  online->add_option("--initial-step", os.initial_step, "first SPSA step")->capture_default_str()->check(CLI::Range(1e-6, 1.0));
  online->add_option("--max-step", os.max_step, "largest SPSA step")->capture_default_str()->check(CLI::Range(1e-6, 1.0));
  online->add_option("--episode", episode_s, "episodic learner's episode, s")->capture_default_str()->check(CLI::Range(0.05, 1000.0));
  online->add_option("--seed", os.seed, "perturbation seed")->capture_default_str();
  online->add_option("--start", start, "start weights, comma-separated (default: the box centre)");
  online->add_option("--grid", grid, "grid nodes per weight for the best constant (0: none)")->capture_default_str()->check(CLI::Range(0, 200));
  online->add_option("--json", json, "write the numbers here");
  long long trajectory_seed = -1;
  online->add_option("--trajectory-seed", trajectory_seed, "replaces the trajectory's seeds and the scene's spring-modulation seed")->check(CLI::Range(0LL, 1LL << 62));
  std::string blocks = "0,1;2,3;4,5", seeds = "1-5";
  std::size_t budget = 600, per_block = 50;
  double tolerance = 1.0;
  auto* blockwise = app.add_subcommand("blockwise", "joints one after another (others frozen) vs all at once");
  blockwise->add_option("experiment", experiment, "experiment file")->required()->check(CLI::ExistingFile);
  blockwise->add_option("--blocks", blocks, "weight indices per block, e.g. 0,1;2,3")->capture_default_str();
  blockwise->add_option("--budget", budget, "evaluations per run")->capture_default_str()->check(CLI::Range(2, 1000000));
  blockwise->add_option("--per-block", per_block, "evaluations per block visit")->capture_default_str()->check(CLI::Range(2, 1000000));
  blockwise->add_option("--seeds", seeds, "optimizer seeds")->capture_default_str();
  blockwise->add_option("--tolerance", tolerance, "target: within this % of the best value found")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  blockwise->add_option("--json", json, "write the numbers here");
  CLI11_PARSE(app, argc, argv);
  try {
    if (blockwise->parsed()) {
      return run_blockwise_study(experiment, blocks, budget, per_block, seeds, tolerance, json);
    }
    if (heldout->parsed()) return run_heldout(network, constant, train, test, grid, json, warm_start);
    return run_online_study(experiment, os, episode_s, grid, start, json, trajectory_seed);
  } catch (const std::exception& e) {
    std::cerr << "imp-study: " << e.what() << "\n";
    return 2;
  }
}
