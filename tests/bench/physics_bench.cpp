// physics_bench: cost of one paper-config1 episode (360 control steps x 4 physics substeps,
// dt 1/240 s, torque PID at every physics step, spring to a lemniscate body) in three engines:
//   ours    imp::physics::EpisodeRunner (PhysicsWorld on a Bullet btMultiBody), record = false
//   bare    a hand-written loop over the same btMultiBody (bare_bullet_loop.cpp)
//   mujoco  the same arm in MuJoCo 2.2 (mujoco_arm.cpp)
//   direct  prototype: the bare loop stepping the btMultiBody without the world (see
//           BareBulletArm::Mode::direct)
//   mujoco_nc  the same MuJoCo model with <flag contact="disable"/> (skips MuJoCo's broadphase)
// Prints episodes/s and microseconds per physics step (median of --reps repetitions of
// --episodes episodes after a warm-up) and the ratios. Not a test; see docs/benchmarks.md.
// --callgrind runs one engine once, without warm-up or checks, for tests/bench/callgrind_physics.sh.

#include "bare_bullet_loop.hpp"
#include "bench_common.hpp"
#include "mujoco_arm.hpp"

#include "imp/physics/episode.hpp"
#include "imp/physics/impedance.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#ifndef IMP_SOURCE_DIR
#define IMP_SOURCE_DIR "."
#endif

namespace {

struct Options {
  std::size_t episodes = 50;
  std::size_t reps = 5;
  std::size_t warmup = 10;
  std::string only;
  bool callgrind = false;
  std::string root = IMP_SOURCE_DIR;
};

void usage(const char* argv0) {
  std::printf(
      "usage: %s [--episodes N] [--reps R] [--warmup W] [--only ENGINE] [--callgrind]\n"
      "          [--root DIR]\n"
      "  Times paper-config1 episodes in our EpisodeRunner, a bare Bullet loop and MuJoCo.\n"
      "  --episodes N   episodes per repetition (default 50)\n"
      "  --reps R       timed repetitions, the median is reported (default 5)\n"
      "  --warmup W     untimed episodes per engine first (default 10)\n"
      "  --only ENGINE  run only ENGINE: ours, bare, direct (bare Bullet without the world,\n"
      "                 a prototype), mujoco or mujoco_nc (MuJoCo with contact disabled);\n"
      "                 no cross-engine checks\n"
      "  --callgrind    with --only: run N episodes once, no warm-up, no checks, no timing\n"
      "                 (used by tests/bench/callgrind_physics.sh)\n"
      "  --root DIR     source tree holding deploy/ (default: the build's source dir)\n",
      argv0);
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    auto count = [&](const char* name) -> std::size_t {
      const char* v = value(name);
      char* end = nullptr;
      const long n = std::strtol(v, &end, 10);
      if (*end != '\0' || n < 0) {
        std::fprintf(stderr, "%s: not a count: %s\n", name, v);
        std::exit(2);
      }
      return static_cast<std::size_t>(n);
    };
    if (a == "--help" || a == "-h") {
      usage(argv[0]);
      std::exit(0);
    } else if (a == "--episodes") {
      o.episodes = count("--episodes");
    } else if (a == "--reps") {
      o.reps = count("--reps");
    } else if (a == "--warmup") {
      o.warmup = count("--warmup");
    } else if (a == "--only") {
      o.only = value("--only");
      if (o.only != "ours" && o.only != "bare" && o.only != "direct" && o.only != "mujoco" &&
          o.only != "mujoco_nc") {
        std::fprintf(stderr, "--only: ours, bare, direct, mujoco or mujoco_nc, not %s\n",
                     o.only.c_str());
        return false;
      }
    } else if (a == "--callgrind") {
      o.callgrind = true;
    } else if (a == "--root") {
      o.root = value("--root");
    } else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return false;
    }
  }
  if (o.callgrind && o.only.empty()) {
    std::fprintf(stderr, "--callgrind needs --only\n");
    return false;
  }
  if (o.episodes == 0 || (!o.callgrind && o.reps == 0)) {
    std::fprintf(stderr, "--episodes and --reps must be positive\n");
    return false;
  }
  return true;
}

struct Engine {
  std::string name;
  std::function<void()> episode;  // one untraced episode
  std::vector<double> us_per_step;
  std::vector<double> episodes_per_s;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void print_diff(const char* what, const std::vector<double>& a, const std::vector<double>& b) {
  const bench::Diff d = bench::compare(a, b);
  std::printf("  q difference %-14s RMS %.3e rad, max %.3e rad%s\n", what, d.rms, d.max,
              d.max == 0.0 ? " (bit-identical)" : "");
}

int run(const Options& o) {
  const bench::Inputs in = bench::load_paper_config1(o.root);
  const imp::physics::Scene& scene = in.scene;
  const std::size_t steps_per_episode = scene.timing.steps * scene.timing.substeps;
  const bool all = o.only.empty();
  auto wanted = [&](const char* e) { return all || o.only == e; };

  std::vector<Engine> engines;
  imp::physics::EpisodeRunner runner(scene);
  const imp::physics::Impedance impedance = imp::physics::scene_impedance(scene);
  imp::physics::EpisodeOptions untraced;
  untraced.record = false;
  double sink = 0.0;
  if (wanted("ours")) {
    engines.push_back({"ours", [&] {
                         sink += runner.run(in.trajectory, impedance, untraced)
                                     .summary.mean_elastic_energy;
                       }, {}, {}});
  }
  std::unique_ptr<bench::BareBulletArm> bare;
  if (wanted("bare")) {
    bare = std::make_unique<bench::BareBulletArm>(scene);
    engines.push_back({"bare", [&] { bare->run_episode(in.trajectory, nullptr); }, {}, {}});
  }
  std::unique_ptr<bench::BareBulletArm> direct;
  if (wanted("direct")) {
    direct = std::make_unique<bench::BareBulletArm>(scene, bench::BareBulletArm::Mode::direct);
    engines.push_back({"direct", [&] { direct->run_episode(in.trajectory, nullptr); }, {}, {}});
  }
#ifdef IMP_HAVE_MUJOCO
  std::unique_ptr<bench::MujocoArm> mujoco;
  if (wanted("mujoco")) {
    mujoco = std::make_unique<bench::MujocoArm>(scene);
    engines.push_back({"mujoco", [&] { mujoco->run_episode(in.trajectory, nullptr); }, {}, {}});
  }
  std::unique_ptr<bench::MujocoArm> mujoco_nc;
  if (wanted("mujoco_nc")) {
    mujoco_nc = std::make_unique<bench::MujocoArm>(scene, /*contact=*/false);
    engines.push_back(
        {"mujoco_nc", [&] { mujoco_nc->run_episode(in.trajectory, nullptr); }, {}, {}});
  }
#else
#ifndef IMP_MUJOCO_SKIP_REASON
#define IMP_MUJOCO_SKIP_REASON "built without IMP_HAVE_MUJOCO"
#endif
  if (wanted("mujoco") || wanted("mujoco_nc")) {
    std::printf("mujoco: skipped (%s)\n", IMP_MUJOCO_SKIP_REASON);
    if (!all) return 1;
  }
#endif

  if (o.callgrind) {
    for (std::size_t i = 0; i < o.episodes; ++i) engines[0].episode();
    std::printf("%s: %zu episodes (%zu physics steps) done\n", engines[0].name.c_str(),
                o.episodes, o.episodes * steps_per_episode);
    return 0;
  }

  std::printf("paper-config1: %zu control steps x %zu substeps = %zu physics steps of %.6g s\n",
              scene.timing.steps, scene.timing.substeps, steps_per_episode,
              scene.timing.physics_dt());

  if (all) {
    // Cross-checks (untimed): our record, the bare loop's and MuJoCo's joint angles at the end
    // of every control step.
    std::printf("checks:\n");
    imp::physics::EpisodeOptions traced;
    traced.record = true;
    const imp::physics::EpisodeResult ours = runner.run(in.trajectory, impedance, traced);
    std::printf("  ours: status %s, mean elastic energy %.9g J, tracking RMSE",
                imp::physics::to_string(ours.summary.status), ours.summary.mean_elastic_energy);
    for (double e : ours.summary.tracking_rmse) std::printf(" %.3e", e);
    std::printf(" rad, limit hits %zu\n", ours.summary.limit_hits);
    std::vector<double> q_ours;
    for (const auto& row : ours.record.steps) q_ours.insert(q_ours.end(), row.q.begin(), row.q.end());
    {
      // Row k holds q at t_(k+1) and the target sample of t_k; the summary's tracking RMSE
      // compares those. The same RMSE against the sample at t_(k+1), for comparison.
      const std::size_t nj = in.trajectory.joints;
      std::printf("  tracking RMSE vs q_target(t_k+1):");
      for (std::size_t j = 0; j < nj; ++j) {
        double sq = 0.0;
        for (std::size_t k = 0; k < ours.record.steps.size(); ++k) {
          const double e = in.trajectory.target(k + 1, j) - ours.record.steps[k].q[j];
          sq += e * e;
        }
        std::printf(" %.3e", std::sqrt(sq / static_cast<double>(ours.record.steps.size())));
      }
      std::printf(" rad\n");
    }
    std::vector<double> q_bare;
    bare->run_episode(in.trajectory, &q_bare);
    print_diff("ours vs bare:", q_ours, q_bare);
    std::vector<double> q_direct;
    direct->run_episode(in.trajectory, &q_direct);
    print_diff("bare vs direct:", q_bare, q_direct);
    std::printf("  direct: %zu of %zu physics steps fell back to stepSimulation (near a limit)\n",
                direct->fallback_steps(), steps_per_episode);
    {
      // The fallback: limits at +-0.2 rad, which this trajectory runs into.
      imp::physics::Scene tight = scene;
      for (auto& j : tight.arms[0].joints) {
        j.lower = -0.2;
        j.upper = 0.2;
      }
      bench::BareBulletArm tight_bare(tight);
      bench::BareBulletArm tight_direct(tight, bench::BareBulletArm::Mode::direct);
      std::vector<double> qa, qb;
      tight_bare.run_episode(in.trajectory, &qa);
      tight_direct.run_episode(in.trajectory, &qb);
      double peak = 0.0;
      for (double q : qa) peak = std::max(peak, std::fabs(q));
      print_diff("limits 0.2:", qa, qb);
      std::printf("  (limits +-0.2 rad: max |q| %.4f rad, direct fell back on %zu of %zu steps)\n",
                  peak, tight_direct.fallback_steps(), steps_per_episode);
    }
#ifdef IMP_HAVE_MUJOCO
    for (const std::string& line : mujoco->check_model()) std::printf("  mujoco %s\n", line.c_str());
    std::vector<double> q_mj;
    mujoco->run_episode(in.trajectory, &q_mj);
    print_diff("ours vs mujoco:", q_ours, q_mj);
    const std::size_t nj = in.trajectory.joints;
    for (std::size_t j = 0; j < nj; ++j) {
      std::vector<double> a, b;
      for (std::size_t i = j; i < q_ours.size() && i < q_mj.size(); i += nj) {
        a.push_back(q_ours[i]);
        b.push_back(q_mj[i]);
      }
      const bench::Diff d = bench::compare(a, b);
      std::printf("    joint %zu: RMS %.3e rad, max %.3e rad\n", j, d.rms, d.max);
    }
    std::vector<double> q_nc;
    mujoco_nc->run_episode(in.trajectory, &q_nc);
    print_diff("mujoco vs _nc:", q_mj, q_nc);
#endif
    std::vector<double> zero(q_ours.size(), 0.0);
    std::printf("  (for scale: RMS of q itself %.3e rad)\n", bench::compare(q_ours, zero).rms);
  }

  for (Engine& e : engines) {
    for (std::size_t i = 0; i < o.warmup; ++i) e.episode();
  }
  // Repetitions interleave the engines so that a change in the machine's load hits all.
  using clock = std::chrono::steady_clock;
  for (std::size_t r = 0; r < o.reps; ++r) {
    for (Engine& e : engines) {
      const auto t0 = clock::now();
      for (std::size_t i = 0; i < o.episodes; ++i) e.episode();
      const double s = std::chrono::duration<double>(clock::now() - t0).count();
      e.us_per_step.push_back(1e6 * s / static_cast<double>(o.episodes * steps_per_episode));
      e.episodes_per_s.push_back(static_cast<double>(o.episodes) / s);
    }
  }

  std::printf("\n%zu reps x %zu episodes (warm-up %zu), median [min, max]:\n", o.reps, o.episodes,
              o.warmup);
  std::printf("  %-9s %12s %26s\n", "engine", "episodes/s", "us/physics step");
  std::map<std::string, double> us_of;
  for (Engine& e : engines) {
    const double us = median(e.us_per_step);
    std::printf("  %-9s %12.1f %10.3f [%.3f, %.3f]\n", e.name.c_str(), median(e.episodes_per_s),
                us, *std::min_element(e.us_per_step.begin(), e.us_per_step.end()),
                *std::max_element(e.us_per_step.begin(), e.us_per_step.end()));
    us_of[e.name] = us;
  }
  auto ratio = [&](const std::string& a, const std::string& b) {
    if (us_of.count(a) && us_of.count(b)) {
      std::printf("  %-16s %.3f\n", (a + "/" + b).c_str(), us_of[a] / us_of[b]);
    }
  };
  std::printf("ratios of us/step:\n");
  ratio("ours", "bare");
  ratio("ours", "mujoco");
  ratio("bare", "mujoco");
  ratio("ours", "mujoco_nc");
  ratio("direct", "mujoco");
  ratio("direct", "mujoco_nc");
  if (sink == 12345.678) std::printf("%g\n", sink);  // keeps the results alive
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    usage(argv[0]);
    return 2;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "physics_bench: %s\n", e.what());
    return 1;
  }
}
