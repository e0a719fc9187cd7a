// Experiment files and the policy mapping: errors that name file and path, ranges, features.
#include "imp/learner/experiment.hpp"
#include "imp_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::learn {
namespace {

nlohmann::json valid() {
  return {{"name", "t"},
          {"scene", "../../deploy/scenes/paper-config1.json"},
          {"trajectory", "../../deploy/trajectories/paper-config1.json"},
          {"policy",
           {{"outputs",
             {{{"param", "kp"}, {"range", {100, 10000}}, {"scale", "log"}},
              {{"param", "kd"}, {"joints", {2}}, {"range", {10, 90}}}}}}},
          {"budget", 50}};
}

// The base dir makes the relative paths above resolve from tests/assets.
ExperimentSpec parse(const nlohmann::json& j) {
  return parse_experiment(config::Node(j, "exp.json"), IMP_TEST_ASSETS);
}

std::string error_of(const nlohmann::json& j) {
  try {
    parse(j);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Experiment, ValidFileParsesWithDefaults) {
  const ExperimentSpec e = parse(valid());
  EXPECT_EQ(e.name, "t");
  EXPECT_EQ(e.algorithm, "dhc");
  EXPECT_EQ(e.objective.kind, ObjectiveKind::mean_elastic_energy);
  EXPECT_EQ(e.objective.goal, Goal::maximize);
  ASSERT_EQ(e.policy.outputs.size(), 4u);  // kp for 3 joints, kd for joint 2
  EXPECT_EQ(e.policy.outputs[3].param, ImpedanceParam::kd);
  EXPECT_EQ(e.policy.outputs[3].joint, 2u);
  EXPECT_TRUE(e.policy.outputs[0].log_scale);
  EXPECT_EQ(e.budget, 50u);
}

TEST(Experiment, SelfContainedCopyParsesToTheSameSpec) {
  const ExperimentSpec e = parse(valid());
  const nlohmann::json copy = experiment_to_json(e);
  const ExperimentSpec again = parse_experiment(config::Node(copy, "copy.json"), "/nonexistent");
  EXPECT_EQ(experiment_to_json(again), copy);
}

TEST(Experiment, ErrorsNameThePathAndTheExpectation) {
  auto j = valid();
  j["budgett"] = 5;
  EXPECT_NE(error_of(j).find("exp.json: $.budgett: unknown key"), std::string::npos);

  j = valid();
  j["policy"]["outputs"][0]["param"] = "stiffness";
  EXPECT_NE(error_of(j).find("$.policy.outputs[0].param: expected one of 'kp', 'ki', 'kd', "
                             "'max_impulse', got \"stiffness\""),
            std::string::npos)
      << error_of(j);

  j = valid();
  j["policy"]["outputs"][1]["joints"] = {5};
  EXPECT_NE(error_of(j).find("$.policy.outputs[1].joints[0]: expected a joint index in [0, 2]"),
            std::string::npos)
      << error_of(j);

  j = valid();
  j["policy"]["outputs"][0]["range"] = {0, 100};
  EXPECT_NE(error_of(j).find("expected lower > 0 for a log scale"), std::string::npos);

  j = valid();
  j["objective"] = "joy";
  EXPECT_NE(error_of(j).find("$.objective: expected one of 'mean_elastic_energy'"),
            std::string::npos);

  j = valid();
  j["scene"] = "missing.json";
  EXPECT_NE(error_of(j).find("missing.json: cannot open file"), std::string::npos);

  j = valid();
  j["scene"] = {{"timing", {{"steps", -1}}}};  // inline scene: errors point into it
  EXPECT_NE(error_of(j).find("exp.json: $.scene.timing.steps: expected an integer in"),
            std::string::npos)
      << error_of(j);

  j = valid();
  j["optimizer"] = {{"algorithm", "sgd"}};
  EXPECT_NE(error_of(j).find("$.optimizer.algorithm"), std::string::npos);
}

// Found by mutating the shipped experiments (README, "Input limits and fuzzing"): each of these
// was accepted and then aborted the program or ran a budget of failed episodes.
TEST(Experiment, RefusesOutputsThatSetNothingOverflowOrSetAParameterTwice) {
  auto j = valid();
  j["policy"]["outputs"] = {{{"param", "kd"}, {"joints", nlohmann::json::array()}, {"range", {1, 9}}}};
  // Was: a network with no output layer, std::invalid_argument out of main (abort).
  EXPECT_NE(error_of(j).find("$.policy.outputs[0].joints: expected a non-empty array of joint "
                             "indices"),
            std::string::npos)
      << error_of(j);

  j = valid();
  j["policy"]["outputs"][0]["range"] = {1e-308, 60000};
  // Was: 60000 / 1e-308 is infinite, so every kp was inf and every episode invalid.
  EXPECT_NE(error_of(j).find("$.policy.outputs[0].range: expected a log-scale [lower, upper] "
                             "whose ratio upper / lower is a finite number"),
            std::string::npos)
      << error_of(j);
  j["policy"]["outputs"][0]["range"] = {1e-300, 60000};  // tiny but representable: accepted
  EXPECT_EQ(error_of(j), "(accepted)");

  j = valid();
  j["policy"]["outputs"].push_back({{"param", "kd"}, {"joints", {0, 2}}, {"range", {1, 9}}});
  EXPECT_NE(error_of(j).find("$.policy.outputs[2]: sets kd of joint 2, which an earlier output "
                             "already sets"),
            std::string::npos)
      << error_of(j);
}

TEST(Experiment, ANameThatCannotNameADirectoryIsRefused) {
  // A NUL (accepted by JSON) made every mkdir fail: "no free run directory name", exit 1.
  for (const std::string& name : {std::string("a\0b", 3), std::string("line\nbreak"),
                                  std::string(201, 'x'), std::string("a/b"), std::string()}) {
    auto j = valid();
    j["name"] = name;
    EXPECT_NE(error_of(j).find("$.name: expected a name of 1 to 200 characters without '/' or "
                               "control characters"),
              std::string::npos)
        << error_of(j);
  }
  auto j = valid();
  j["name"] = std::string(200, 'x');
  EXPECT_EQ(error_of(j), "(accepted)");
}

TEST(Experiment, ATrajectoryWithoutThePartnerTheSceneNeedsIsAUsageError) {
  auto j = valid();  // paper-config1: a spring to a partner path
  j["trajectory"] = "../../deploy/trajectories/paper-config2.json";  // a partner force
  try {
    ExperimentSetup setup(parse(j));
    FAIL() << "accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit the scene"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("needs a trajectory with a partner path"),
              std::string::npos)
        << e.what();
  }
}

TEST(Policy, MapsOutputsIntoTheirRanges) {
  const ExperimentSpec e = parse(valid());
  ExperimentSetup setup(e);
  const Policy& p = setup.policy();
  EXPECT_EQ(p.weight_count(), 4u);  // bias only: one weight per output
  // Weight 0 -> output 0.5 -> geometric mean of a log range, midpoint of a linear one.
  const physics::Impedance mid = p.impedance({0, 0, 0, 0}, setup.base_impedance());
  EXPECT_NEAR(mid.joints[0].kp, 1000.0, 1e-9);
  EXPECT_NEAR(mid.joints[2].kd, 50.0, 1e-12);
  EXPECT_EQ(mid.joints[0].kd, setup.base_impedance().joints[0].kd);  // not learned: scene's
  const physics::Impedance high = p.impedance({20, 0, 0, 20}, setup.base_impedance());
  EXPECT_NEAR(high.joints[0].kp, 10000.0, 1e-6);
  EXPECT_NEAR(high.joints[2].kd, 90.0, 1e-9);
}

TEST(Policy, StateDependentPolicyRunsInTheControlLoopDeterministically) {
  auto j = valid();
  j["policy"]["inputs"] = {"joint_error", "spring_energy"};
  j["policy"]["hidden"] = {3};
  ExperimentSetup setup(parse(j));
  EXPECT_TRUE(setup.policy().state_dependent());
  EXPECT_EQ(setup.policy().weight_count(), (3u + 1 + 1) * 3 + (3 + 1) * 4);
  std::vector<double> w(setup.policy().weight_count(), 0.3);
  const PolicyEvaluation a = setup.evaluate(w, true);
  ASSERT_EQ(a.episode.summary.status, physics::EpisodeStatus::ok) << a.episode.summary.reason;
  EXPECT_TRUE(std::isfinite(a.value));
  // Same weights, same result (the callback is deterministic too).
  EXPECT_EQ(setup.evaluate(w).value, a.value);
}

TEST(Objective, FailedEpisodesAreNaN) {
  physics::EpisodeSummary s;
  s.status = physics::EpisodeStatus::diverged;
  EXPECT_TRUE(std::isnan(objective_value({}, s)));
  s.status = physics::EpisodeStatus::ok;
  s.tracking_rmse = {0.1, 0.3};
  EXPECT_DOUBLE_EQ(objective_value({ObjectiveKind::tracking_error, Goal::minimize}, s), 0.2);
}

}  // namespace
}  // namespace imp::learn
