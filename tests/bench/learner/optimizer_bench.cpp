// optimizer_bench: DHC against NLopt's derivative-free optimizers (and, for the network,
// L-BFGS with exact back-propagated gradients), on the paper's function approximation and
// De Jong's F1-F5. Prints markdown tables, writes them to <out>/optimizer_bench.md, and
// plots the paper's Fig. 3 / Fig. 4 (and Fig. 5) with gnuplot. See docs/optimizer-benchmarks.md.
#include "bench_plots.hpp"
#include "bench_problems.hpp"
#include "bench_runner.hpp"

#include "imp/learner/optimizer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string out = "runs/bench";
  std::size_t seeds = 20;
  bool quick = false;
  std::string only;  // "", "timing", "network", "dejong"
};

void usage(const char* argv0) {
  std::printf(
      "usage: %s [--out DIR] [--seeds N] [--quick] [--only timing|network|dejong]\n"
      "  DHC (make_optimizer(\"dhc\")) vs NLopt Nelder-Mead, Subplex, BOBYQA, CRS2_LM, CMA-ES on\n"
      "  the paper's 1-5-1 function approximation (plus L-BFGS with exact gradients) and\n"
      "  De Jong's F1-F5: evaluations to target, median and worst over seeds, same start points.\n"
      "  --out DIR   output folder for .md, .dat, .gp, .png (default runs/bench)\n"
      "  --seeds N   runs per method and problem (default 20)\n"
      "  --quick     5 seeds, budgets / 4 (a smoke run, ~20 s)\n"
      "  --only S    one section\n"
      "  PNGs need gnuplot on PATH; without it the .dat/.gp files are still written.\n",
      argv0);
}

Options parse(int argc, char** argv) {
  Options o;
  bool seeds_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "optimizer_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(argv[0]);
      std::exit(0);
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--seeds") {
      o.seeds = std::stoul(value());
      seeds_given = true;
    } else if (a == "--quick") {
      o.quick = true;
    } else if (a == "--only") {
      o.only = value();
      if (o.only != "timing" && o.only != "network" && o.only != "dejong") {
        std::fprintf(stderr, "optimizer_bench: expected timing|network|dejong, got %s\n",
                     o.only.c_str());
        std::exit(2);
      }
    } else {
      std::fprintf(stderr, "optimizer_bench: unknown option %s (see --help)\n", a.c_str());
      std::exit(2);
    }
  }
  if (o.quick && !seeds_given) o.seeds = 5;
  if (o.seeds == 0) o.seeds = 1;
  return o;
}

std::vector<bench::Method> methods() {
  return {
      {"DHC", "dhc", nlohmann::json::object()},
      // Yuret's literal rules, the defaults before 2026-12-23 (docs/optimizer-benchmarks.md).
      {"DHC Yuret", "dhc", {{"restart", "diverse"}, {"min_step", 1e-7}, {"opposite", "halve"}}},
      // The bench restarts local methods itself (bench_runner.cpp), so make_optimizer's
      // restart wrapper is off here and the published tables stay reproducible.
      {"Nelder-Mead", "neldermead", {{"restart", false}}},
      {"Subplex", "sbplx", {{"restart", false}}},
      {"BOBYQA", "bobyqa", {{"restart", false}}},
      {"CRS2_LM", "crs2_lm", nlohmann::json::object()},
      {"CMA-ES", "cmaes", nlohmann::json::object()},
  };
}

/// "median / worst (successes/N)" over the runs that reached the target; the worst is "-" when
/// some run did not reach it.
std::string cell(const std::vector<bench::RunResult>& runs, std::size_t target) {
  std::vector<std::size_t> ok;
  for (const auto& r : runs) {
    if (r.evaluations_to[target] != bench::kNotReached) ok.push_back(r.evaluations_to[target]);
  }
  std::ostringstream s;
  if (ok.empty()) {
    s << "- (0/" << runs.size() << ")";
  } else {
    std::sort(ok.begin(), ok.end());
    const std::size_t m = ok.size();
    const double median = m % 2 ? static_cast<double>(ok[m / 2])
                                : 0.5 * static_cast<double>(ok[m / 2 - 1] + ok[m / 2]);
    s << median << " / ";
    if (m == runs.size()) {
      s << ok.back();
    } else {
      s << "-";
    }
    s << " (" << m << "/" << runs.size() << ")";
  }
  return s.str();
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size();
  return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// ---- timing -------------------------------------------------------------------------------

std::string timing_section() {
  std::ostringstream md;
  const bench::FitData data;
  std::vector<double> w(16);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 0.1 * static_cast<double>(i) - 0.7;
  const std::vector<double> in = {0.3};
  const int reps = 200000;
  double sink = 0.0;
  auto t0 = Clock::now();
  for (int i = 0; i < reps; ++i) sink += data.net.forward(w, in)[0];
  const double ns_forward = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / reps;
  t0 = Clock::now();
  for (int i = 0; i < reps / 100; ++i) sink += data.mse(w);
  const double us_mse = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / (reps / 100);
  std::vector<double> g;
  t0 = Clock::now();
  for (int i = 0; i < reps / 100; ++i) sink += data.mse_gradient(w, g);
  const double us_grad = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / (reps / 100);

  md << "### Cost per evaluation\n\n| what | time |\n|---|---|\n";
  md << "| 1-5-1 forward, one input | " << fmt("%.0f ns", ns_forward) << " |\n";
  md << "| network MSE over 101 points | " << fmt("%.2f us", us_mse) << " |\n";
  md << "| MSE + exact gradient (back-propagation) | " << fmt("%.2f us", us_grad) << " |\n";
  for (const char* alg : {"dhc", "bobyqa", "crs2_lm"}) {
    imp::learn::OptimizerSettings s;
    s.lower.assign(10, -5.12);
    s.upper.assign(10, 5.12);
    s.budget = 5000;
    auto opt = imp::learn::make_optimizer(alg, s);
    std::size_t n = 0;
    t0 = Clock::now();
    imp::learn::run_sequential(*opt, [&](const std::vector<double>& x) {
      ++n;
      return bench::sphere(x);
    });
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() /
                      static_cast<double>(std::max<std::size_t>(n, 1));
    md << "| " << alg << " ask+tell overhead, sphere n=10 (" << n << " evaluations) | "
       << fmt("%.2f us", us) << " |\n";
  }
  md << "\n";
  if (sink == 42.0) md << " ";  // keep the loops
  return md.str();
}

// ---- network -------------------------------------------------------------------------------

std::string network_section(const Options& o, bench::Plotter& plot) {
  const bench::FitData data;
  const std::size_t budget = o.quick ? 5000 : 20000;
  const bench::Problem problem = bench::network_problem(data, budget);
  auto ms = methods();
  ms.push_back({"L-BFGS (exact gradient)", "lbfgs", nlohmann::json::object()});

  std::vector<std::vector<bench::RunResult>> runs(ms.size());
  std::vector<double> seconds(ms.size(), 0.0);
  for (std::uint64_t seed = 1; seed <= o.seeds; ++seed) {
    const auto start = bench::start_point(problem, seed);
    for (std::size_t m = 0; m < ms.size(); ++m) {
      const auto t0 = Clock::now();
      runs[m].push_back(ms[m].algorithm == "lbfgs"
                            ? bench::run_lbfgs(data, problem, seed, start, true)
                            : bench::run_method(ms[m], problem, seed, start, true));
      seconds[m] += std::chrono::duration<double>(Clock::now() - t0).count();
    }
  }

  std::ostringstream md;
  md << "### 1-5-1 network, f(x) = sin 2x + 2 exp(-16 x^2), 101 points\n\n"
     << "16 weights in [-10, 10], starts uniform in [-1, 1] (the same for every method), "
     << "budget " << budget << " evaluations per run, " << o.seeds << " seeds. "
     << "Cells: median / worst evaluations to the target over the runs that reached it "
     << "(successes/runs; worst \"-\" when some did not). L-BFGS counts objective+gradient evaluations.\n\n"
     << "| method | MSE < 1e-2 | MSE < 1e-3 | median best MSE | restarts (median) | "
     << "weights at a bound (median) | time (all runs) |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (std::size_t m = 0; m < ms.size(); ++m) {
    std::vector<double> best, restarts, at_bound;
    for (const auto& r : runs[m]) {
      best.push_back(r.best_score);
      restarts.push_back(static_cast<double>(r.restarts));
      double k = 0.0;
      for (std::size_t i = 0; i < r.best_x.size(); ++i) {
        if (r.best_x[i] <= problem.lower[i] || r.best_x[i] >= problem.upper[i]) k += 1.0;
      }
      at_bound.push_back(k);
    }
    md << "| " << ms[m].label << " | " << cell(runs[m], 0) << " | " << cell(runs[m], 1) << " | "
       << fmt("%.2e", median_of(best)) << " | " << median_of(restarts) << " | "
       << median_of(at_bound) << " | " << fmt("%.1f s", seconds[m]) << " |\n";
  }
  double overall = 1e300;
  for (const auto& rs : runs) {
    for (const auto& r : rs) overall = std::min(overall, r.best_score);
  }
  md << "\nBest MSE any run found: " << fmt("%.2e", overall)
     << ". Runs stop at MSE < 1e-3, so the median best MSE is capped there.\n\n";

  // Fig. 3: DHC's best MSE so far against evaluations, every seed and the median.
  std::vector<std::vector<double>> dhc_traces;
  for (const auto& r : runs[0]) dhc_traces.push_back(r.trace);
  plot.mse_curves("fig3_mse", "DHC on the 1-5-1 network (paper Fig. 3)", dhc_traces, budget);
  std::vector<std::string> labels;
  std::vector<std::vector<std::vector<double>>> all;
  for (std::size_t m = 0; m < ms.size(); ++m) {
    labels.push_back(ms[m].label);
    std::vector<std::vector<double>> t;
    for (const auto& r : runs[m]) t.push_back(r.trace);
    all.push_back(std::move(t));
  }
  plot.median_curves("fig3_compare", "median best MSE so far, " + std::to_string(o.seeds) + " seeds",
                     labels, all, budget);
  // Fig. 4: the fit of DHC's best run against the target.
  std::size_t best_run = 0;
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    if (runs[0][i].best_score < runs[0][best_run].best_score) best_run = i;
  }
  plot.fit("fig4_fit", data, runs[0][best_run].best_x,
           "DHC fit (seed " + std::to_string(best_run + 1) + ", MSE " +
               fmt("%.2e", runs[0][best_run].best_score) + ") vs target (paper Fig. 4)");
  return md.str();
}

// ---- De Jong -------------------------------------------------------------------------------

std::string dejong_section(const Options& o, bench::Plotter& plot) {
  const auto problems = bench::de_jong_problems(o.quick ? 0.25 : 1.0);
  auto ms = methods();
  // DHC.md: "without the ridge (extra) vector Rosenbrock is solved 0/20".
  ms.insert(ms.begin() + 2, bench::Method{"DHC no diagonal", "dhc", {{"diagonal", false}}});
  std::ostringstream md;
  md << "### De Jong F1-F5: evaluations to target\n\n"
     << "Median / worst over the runs that reached the target (successes/" << o.seeds
     << "; worst \"-\" when some did not), same start points (uniform in the box) for every method. Local NLopt methods are "
     << "restarted at a uniform random point when they stop before the budget.\n\n"
     << "| problem | target | budget |";
  for (const auto& m : ms) md << " " << m.label << " |";
  md << "\n|---|---|---|";
  for (std::size_t m = 0; m < ms.size(); ++m) md << "---|";
  md << "\n";
  std::vector<std::vector<double>> sphere_traces;
  std::vector<std::string> sphere_labels;
  double total_seconds = 0.0;
  for (const auto& p : problems) {
    const auto t0 = Clock::now();
    std::vector<std::vector<bench::RunResult>> runs(ms.size());
    for (std::uint64_t seed = 1; seed <= o.seeds; ++seed) {
      const auto start = bench::start_point(p, seed);
      for (std::size_t m = 0; m < ms.size(); ++m) {
        const bool trace = m == 0 && seed == 1 && p.key.rfind("f1_", 0) == 0;
        runs[m].push_back(bench::run_method(ms[m], p, seed, start, trace));
        if (trace) {
          sphere_traces.push_back(runs[m].back().trace);
          sphere_labels.push_back(p.name);
        }
      }
    }
    const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
    total_seconds += secs;
    std::string target = p.noisy ? "noise-free < " + fmt("%g", p.targets.back())
                                 : "<= " + fmt("%.7g", p.targets.back());
    md << "| " << p.name << " | " << target << " | " << p.budget << " |";
    for (std::size_t m = 0; m < ms.size(); ++m) md << " " << cell(runs[m], 0) << " |";
    md << "\n";
    std::fprintf(stderr, "  %s: %.1f s\n", p.name.c_str(), secs);
  }
  md << "\nTime for this table: " << fmt("%.1f s", total_seconds) << ".\n\n";
  plot.named_curves("fig5_sphere", "DHC on De Jong F1 (seed 1, paper Fig. 5)", sphere_labels,
                    sphere_traces);
  return md.str();
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::filesystem::create_directories(o.out);
  bench::Plotter plot(o.out);
  std::ostringstream md;
  md << "## optimizer_bench results\n\n"
     << "Seeds: " << o.seeds << (o.quick ? " (quick run: budgets / 4)" : "") << ".\n\n";
  const auto t0 = Clock::now();
  if (o.only.empty() || o.only == "timing") md << timing_section();
  std::cout << md.str() << std::flush;
  std::string part;
  if (o.only.empty() || o.only == "network") {
    part = network_section(o, plot);
    std::cout << part << std::flush;
    md << part;
  }
  if (o.only.empty() || o.only == "dejong") {
    part = dejong_section(o, plot);
    std::cout << part << std::flush;
    md << part;
  }
  const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  std::ostringstream tail;
  tail << "Total time " << fmt("%.1f s", secs) << ". Files in " << o.out << ": "
       << plot.summary() << "\n";
  std::cout << tail.str();
  md << tail.str();
  std::ofstream(o.out + "/optimizer_bench.md") << md.str();
  return 0;
}
