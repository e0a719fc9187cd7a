// A partner whose coupling spring changes its stiffness during the episode (scene key
// partner.spring_modulation, docs/non-stationary.md): the shipped step partner loads with its
// drawn step times, and an impedance that follows the matched kp of each phase
// (kp* = J w^2 - k(t) L^2) beats every constant impedance of a grid on the same episode, so
// there is something for a state-dependent policy to gain.

#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace imp::physics {
namespace {

const std::string kDeploy = std::string(IMP_SOURCE_DIR) + "/deploy/";

struct StepPartner {
  Scene scene;
  gen::SampledTrajectory trajectory;
  explicit StepPartner(std::uint64_t seed) {
    scene = load_scene(kDeploy + "scenes/stiffness-steps-1dof.json");
    scene.partner.modulation.seed = seed;  // what imp-study heldout does for each seed
    trajectory = gen::sample_trajectory(
        gen::load_trajectory_spec(kDeploy + "trajectories/match-1dof.json"),
        sampling_context(scene));
  }
};

TEST(StiffnessChange, ShippedStepPartnerHasItsDrawnStepTimes) {
  const StepPartner p(101);
  const SpringModulation& m = p.scene.partner.modulation;
  ASSERT_EQ(m.kind, SpringModulationKind::steps);
  EXPECT_EQ(m.stiffness_factors, (std::vector<double>{0.25, 0.6}));
  const std::vector<double> t = SpringSchedule(m).change_times();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_GE(t[0], 2.0);  // the scene's ranges: [2, 5) and [7, 10)
  EXPECT_LT(t[0], 5.0);
  EXPECT_GE(t[1], 7.0);
  EXPECT_LT(t[1], 10.0);
  EXPECT_NE(t, SpringSchedule([&] {
                 SpringModulation other = m;
                 other.seed = 102;
                 return other;
               }())
                   .change_times());
}

// The closed form of docs/impedance-matching.md at each phase's stiffness: kp* = J w^2 - k L^2,
// kd* = c L^2 (the damping does not change). The arm: 1 m, 1 kg, 0.1 m wide; w = 3 pi (1.5 Hz);
// k = 20, 5, 12 N/m, c = 0.5 N s/m. On each held-out seed of docs/non-stationary.md (101-110):
// switching to each phase's match (an oracle: it knows the drawn step times) against the best
// node of a grid of constant impedances on that seed (a constant chosen in hindsight).
TEST(StiffnessChange, FollowingEachPhasesMatchBeatsEveryConstantOfAGrid) {
  for (std::uint64_t seed = 101; seed <= 110; ++seed) {
    const StepPartner p(seed);
    const double J = 1.0 / 3.0 + 0.01 / 12.0, w = 3.0 * M_PI, L = 1.0;
    const double k0 = p.scene.partner.stiffness, c = p.scene.partner.damping;
    const SpringSchedule schedule(p.scene.partner.modulation);
    EpisodeRunner runner(p.scene);
    const Impedance base = scene_impedance(p.scene);
    EpisodeOptions options;
    options.record = false;
    options.on_step = [&](const StepObservation& obs, Impedance& imp) {
      // The control step spans [t, t + T): the stiffness in force for most of it.
      const double k = k0 * schedule.at(obs.time + 0.5 * p.scene.timing.control_period).stiffness;
      imp.joints[0].kp = J * w * w - k * L * L;
      imp.joints[0].kd = c * L * L;
    };
    const EpisodeSummary following = runner.run(p.trajectory, base, options).summary;
    ASSERT_EQ(following.status, EpisodeStatus::ok) << following.reason;

    // The constants: kp over the phases' matches and beyond (9.7, 24.7, 17.7), kd around 0.5.
    double best = -INFINITY, best_kp = 0.0, best_kd = 0.0;
    for (int i = 0; i <= 16; ++i) {
      for (int j = 0; j <= 6; ++j) {
        Impedance imp = base;
        imp.joints[0].kp = 2.0 * std::pow(20.0, i / 16.0);  // 2 .. 40
        imp.joints[0].kd = 0.25 * std::pow(4.0, j / 6.0);   // 0.25 .. 1
        EpisodeOptions plain;
        plain.record = false;
        const EpisodeSummary s = runner.run(p.trajectory, imp, plain).summary;
        ASSERT_EQ(s.status, EpisodeStatus::ok) << s.reason;
        if (s.energy_transferred > best) {
          best = s.energy_transferred;
          best_kp = imp.joints[0].kp;
          best_kd = imp.joints[0].kd;
        }
      }
    }
    std::printf("seed %llu: following the match %.6g J, the grid's best constant %.6g J "
                "(kp %.4g, kd %.4g): %+.1f%%\n",
                static_cast<unsigned long long>(seed), following.energy_transferred, best, best_kp,
                best_kd, 100.0 * (following.energy_transferred / best - 1.0));
    // Measured: +10.4% to +16.2%, median +13.6% (seed 101: 0.787 J against 0.694 J).
    EXPECT_GT(following.energy_transferred, 1.05 * best) << "seed " << seed;
  }
}

}  // namespace
}  // namespace imp::physics
