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
