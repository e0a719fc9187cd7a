// Scene files: the paper's arm as the default, the shipped scenes, and errors that name the
// file, the JSON path, what was expected and what was found.
#include "imp/physics/scene_file.hpp"
#include "imp_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::physics {
namespace {

TEST(Scene, DefaultIsThePapersArm) {
  const Scene s = default_scene();
  ASSERT_EQ(s.arms.size(), 1u);
  const ArmSpec& arm = s.arms[0];
  EXPECT_DOUBLE_EQ(arm.base_height, 3.0);  // S0
  ASSERT_EQ(arm.links.size(), 3u);
  const double lengths[3] = {6.0, 6.0, 3.0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(arm.links[i].length, lengths[i]);
    EXPECT_DOUBLE_EQ(arm.links[i].mass, 1.0);
    EXPECT_DOUBLE_EQ(arm.joints[i].lower, -M_PI / 2);
    EXPECT_DOUBLE_EQ(arm.joints[i].upper, M_PI / 2);
  }
  EXPECT_EQ(s.timing.steps, 360u);
  EXPECT_DOUBLE_EQ(s.timing.control_period, 1.0 / 60.0);
  EXPECT_EQ(s.timing.substeps, 4u);
}

TEST(Scene, EmptyFileGivesTheDefault) {
  const nlohmann::json empty = nlohmann::json::object();
  EXPECT_EQ(scene_to_json(parse_scene(config::Node(empty, "empty.json"))),
            scene_to_json(default_scene()));
}

TEST(Scene, ShippedScenesLoadAndRoundTrip) {
  for (const char* name : {"paper-config1", "paper-config2", "paper-config3"}) {
    SCOPED_TRACE(name);
    const Scene s = load_scene(test::source_path(std::string("deploy/scenes/") + name + ".json"));
    EXPECT_EQ(s.name, name);
    const nlohmann::json j = scene_to_json(s);
    EXPECT_EQ(scene_to_json(parse_scene(config::Node(j, "roundtrip.json"))), j);
  }
  const Scene c3 = load_scene(test::source_path("deploy/scenes/paper-config3.json"));
  EXPECT_EQ(c3.arms.size(), 2u);
  EXPECT_EQ(c3.arms[c3.learner_index()].name, "learner");
  EXPECT_EQ(c3.arms[c3.teacher_index()].name, "teacher");
}

struct BadScene {
  const char* file;
  const char* message;  // a substring the error must contain (after the file name)
};

void PrintTo(const BadScene& bad, std::ostream* out) { *out << bad.file; }

class BadSceneTest : public ::testing::TestWithParam<BadScene> {};

TEST_P(BadSceneTest, IsRejectedWithAMessageNamingFileAndPath) {
  const BadScene& bad = GetParam();
  const std::string path = test::asset_path(std::string("scenes/") + bad.file);
  try {
    load_scene(path);
    FAIL() << "accepted " << bad.file;
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path, 0), 0u) << what;  // starts with the file name
    EXPECT_NE(what.find(bad.message), std::string::npos) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Files, BadSceneTest,
    ::testing::Values(
        BadScene{"bad-unknown-key.json", "$.gravty: unknown key (expected one of 'name', 'gravity'"},
        BadScene{"bad-negative-length.json",
                 "$.arms[0].links[0].length: expected a number in [1e-06, 1000000], got -1"},
        BadScene{"bad-limits-order.json", "$.arms[0].joints[0].upper: expected upper > lower"},
        BadScene{"bad-substeps-type.json", "$.timing.substeps: expected an integer, got \"four\""},
        BadScene{"bad-actuation-mode.json",
                 "$.arms[0].joints[0].actuation.mode: expected one of 'none', 'torque_pid', "
                 "'velocity_motor', got \"servo\""},
        BadScene{"bad-no-learner.json", "$.arms: needs exactly one arm with role 'learner'"},
        BadScene{"bad-coupling-without-teacher.json",
                 "$.partner.type: 'arm_coupling' needs an arm with role 'teacher'"},
        BadScene{"bad-links-without-joints.json", "$.arms[0]: has 2 links but no 'joints'"},
        BadScene{"bad-initial-outside-limits.json",
                 "$.arms[0].joints[0].initial: expected an angle inside [lower, upper]"},
        BadScene{"bad-syntax.json", "not valid JSON"},
        BadScene{"bad-force-with-stiffness.json",
                 "$.partner.stiffness: only a spring partner takes this key"}),
    [](const ::testing::TestParamInfo<BadScene>& param) {
      std::string name = param.param.file;
      name = name.substr(4, name.size() - 9);  // strip "bad-" and ".json"
      for (char& c : name) c = c == '-' ? '_' : c;
      return name;
    });

// A spring partner (k 10 N/m, c 2 N s/m) with `modulation` as its spring_modulation.
nlohmann::json scene_with_modulation(const nlohmann::json& modulation) {
  return {{"partner",
           {{"type", "spring_to_path"},
            {"stiffness", 10},
            {"damping", 2},
            {"spring_modulation", modulation}}}};
}

std::string scene_error(const nlohmann::json& doc) {
  try {
    parse_scene(config::Node(doc, "m.json"));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(SpringModulation, StepsAndRampAreParsedAndWrittenBack) {
  const nlohmann::json steps = {{"type", "steps"},
                                {"times", {2, {4, 6}}},
                                {"stiffness_factors", {3, 0.5}},
                                {"seed", 7}};
  const Scene s = parse_scene(config::Node(scene_with_modulation(steps), "m.json"));
  const SpringModulation& m = s.partner.modulation;
  ASSERT_EQ(m.kind, SpringModulationKind::steps);
  ASSERT_EQ(m.times.size(), 2u);
  EXPECT_EQ(m.times[0].lo, 2);
  EXPECT_EQ(m.times[0].hi, 2);
  EXPECT_EQ(m.times[1].lo, 4);
  EXPECT_EQ(m.times[1].hi, 6);
  EXPECT_EQ(m.stiffness_factors, (std::vector<double>{3, 0.5}));
  EXPECT_TRUE(m.damping_factors.empty());  // damping unchanged
  EXPECT_EQ(m.seed, 7u);
  const nlohmann::json j = scene_to_json(s);
  EXPECT_EQ(j["partner"]["spring_modulation"], steps);
  EXPECT_EQ(scene_to_json(parse_scene(config::Node(j, "roundtrip.json"))), j);

  const nlohmann::json ramp = {{"type", "ramp"},         {"start_time", {1, 3}},
                               {"duration", 4},          {"damping_factor", 2},
                               {"shape", "cosine"}};
  const Scene r = parse_scene(config::Node(scene_with_modulation(ramp), "m.json"));
  const SpringModulation& mr = r.partner.modulation;
  ASSERT_EQ(mr.kind, SpringModulationKind::ramp);
  EXPECT_EQ(mr.start_time.lo, 1);
  EXPECT_EQ(mr.start_time.hi, 3);
  EXPECT_EQ(mr.duration.lo, 4);
  EXPECT_EQ(mr.stiffness_factor, 1);  // not given: stiffness unchanged
  EXPECT_EQ(mr.damping_factor, 2);
  EXPECT_TRUE(mr.cosine);
  EXPECT_EQ(mr.seed, 1u);
  const nlohmann::json jr = scene_to_json(r);
  EXPECT_EQ(scene_to_json(parse_scene(config::Node(jr, "roundtrip.json"))), jr);

  // Absent or constant: nothing is written, the scene is the unmodulated one.
  const Scene c = parse_scene(config::Node(scene_with_modulation({{"type", "constant"}}), "m.json"));
  EXPECT_EQ(c.partner.modulation.kind, SpringModulationKind::constant);
  EXPECT_FALSE(scene_to_json(c)["partner"].contains("spring_modulation"));
}

TEST(SpringModulation, BadValuesAreRejectedNamingTheField) {
  const std::string p = "m.json: $.partner.spring_modulation";
  const std::pair<nlohmann::json, std::string> cases[] = {
      {{{"type", "wobble"}}, p + ".type: expected one of 'constant', 'steps', 'ramp'"},
      {{{"type", "steps"}, {"stiffness_factors", {2}}}, p + ": expected key 'times'"},
      {{{"type", "steps"}, {"times", nlohmann::json::array()}, {"stiffness_factors", {2}}},
       p + ".times: expected an array of 1 to 1000 times (s)"},
      {{{"type", "steps"}, {"times", {-1}}, {"stiffness_factors", {2}}},
       p + ".times[0]: expected a time in [0, 1e6] s or a range [lo, hi] of such times, got -1"},
      {{{"type", "steps"}, {"times", {2e6}}, {"stiffness_factors", {2}}},
       p + ".times[0]: expected a time in [0, 1e6] s"},
      {{{"type", "steps"}, {"times", {{5, 3}}}, {"stiffness_factors", {2}}},
       p + ".times[0]: expected a range [lo, hi] with lo <= hi"},
      {{{"type", "steps"}, {"times", {{2, 5}, 4}}, {"stiffness_factors", {2, 3}}},
       p + ".times[1]: expected a time not before the previous one (its latest is 5"},
      {{{"type", "steps"}, {"times", {2}}}, p + ": needs 'stiffness_factors' or 'damping_factors'"},
      {{{"type", "steps"}, {"times", {2, 3}}, {"stiffness_factors", {2}}},
       p + ".stiffness_factors: expected an array of 2 factors (one per time)"},
      {{{"type", "steps"}, {"times", {2}}, {"damping_factors", {-0.5}}},
       p + ".damping_factors[0]: expected a factor in [0, 1000], got -0.5"},
      {{{"type", "steps"}, {"times", {2}}, {"stiffness_factors", {2000}}},
       p + ".stiffness_factors[0]: expected a factor in [0, 1000]"},
      {{{"type", "steps"}, {"times", {2}}, {"stiffness_factors", {2}}, {"period", 1}},
       p + ".period: unknown key"},
      {{{"type", "ramp"}, {"stiffness_factor", 2}}, p + ": expected key 'duration'"},
      {{{"type", "ramp"}, {"duration", 0}, {"stiffness_factor", 2}},
       p + ".duration: expected a time in (0, 1e6] s"},
      {{{"type", "ramp"}, {"duration", 1}}, p + ": needs 'stiffness_factor' or 'damping_factor'"},
      {{{"type", "ramp"}, {"duration", 1}, {"stiffness_factor", 2}, {"shape", "square"}},
       p + ".shape: expected one of 'linear', 'cosine'"},
      {{{"type", "ramp"}, {"duration", 1}, {"stiffness_factor", 2}, {"seed", -1}},
       p + ".seed: expected an integer in [0, "},
      {{{"type", "constant"}, {"times", {1}}}, p + ".times: unknown key"},
      {nlohmann::json(3), p + ": expected an object, got 3"},
  };
  for (const auto& [modulation, message] : cases) {
    const std::string what = scene_error(scene_with_modulation(modulation));
    EXPECT_NE(what.find(message), std::string::npos) << modulation.dump() << "\n  " << what;
  }
  // Only a spring partner has a spring to modulate.
  const nlohmann::json force = {
      {"partner", {{"type", "force"}, {"spring_modulation", {{"type", "constant"}}}}}};
  EXPECT_NE(scene_error(force).find("$.partner.spring_modulation: only a spring partner takes this key"),
            std::string::npos)
      << scene_error(force);
  // The modulated stiffness stays within the gain bound.
  nlohmann::json stiff = scene_with_modulation(
      {{"type", "ramp"}, {"duration", 1}, {"stiffness_factor", 100}});
  stiff["partner"]["stiffness"] = 1e8;
  EXPECT_NE(scene_error(stiff).find(p + ".stiffness_factor: makes the spring's stiffness"),
            std::string::npos)
      << scene_error(stiff);
}

TEST(Scene, MissingFileIsAClearError) {
  try {
    load_scene("/nonexistent/scene.json");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/scene.json: cannot open file");
  }
}

}  // namespace
}  // namespace imp::physics
