// The partner with its own mass (scene key partner.body): parsed and checked, written back,
// and physically a generalisation of the kinematic partner.
#include "matching_problem.hpp"

#include "imp/common/json_config.hpp"
#include "imp/physics/scene_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace imp::test {
namespace {

physics::Scene parse(const nlohmann::json& partner) {
  const nlohmann::json doc = {{"partner", partner}};
  return physics::parse_scene(config::Node(doc, "scene.json"));
}

TEST(PartnerBody, ParsedCheckedAndWrittenBack) {
  const physics::Scene s = parse({{"type", "spring_to_path"}, {"stiffness", 10},
                                  {"body", {{"mass", 0.5}, {"stiffness", 20}, {"damping", 4}}}});
  EXPECT_EQ(s.partner.body.mass, 0.5);
  EXPECT_EQ(s.partner.body.stiffness, 20);
  EXPECT_EQ(s.partner.body.damping, 4);
  const physics::Scene again =
      physics::parse_scene(config::Node(physics::scene_to_json(s), "again.json"));
  EXPECT_EQ(again.partner.body.mass, 0.5);
  EXPECT_EQ(again.partner.body.damping, 4);
  EXPECT_FALSE(physics::scene_to_json(physics::default_scene()).at("partner").contains("body"));

  auto message = [](const nlohmann::json& partner) {
    try {
      parse(partner);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{"type", "arm_coupling"}, {"stiffness", 1}, {"body", {{"mass", 1}, {"stiffness", 1}}}})
                .find("$.partner.body"),
            std::string::npos);
  EXPECT_NE(message({{"type", "force"}, {"body", {{"mass", 1}}}}).find("$.partner.body"), std::string::npos);
  EXPECT_NE(message({{"type", "spring_to_path"}, {"stiffness", 1}, {"body", {{"mass", 0}, {"stiffness", 1}}}})
                .find("$.partner.body.mass"),
            std::string::npos);
  EXPECT_NE(message({{"type", "spring_to_path"}, {"stiffness", 1},
                     {"body", {{"mass", 1}, {"stiffness", 1}, {"inertia", 2}}}})
                .find("inertia"),
            std::string::npos);
}

// The body changes the optimum (27.0 against 19.7 N m/rad for kp): the arm now matches the
// partner's whole impedance, mass and muscles included, not only the coupling spring.
TEST(PartnerBody, MovesTheOptimumAsTheTheveninImpedanceSays) {
  const MatchingProblem without("match-1dof", "match-1dof");
  const MatchingProblem with("match-1dof-body", "match-1dof");
  EXPECT_NEAR(without.analytic().kp, 19.6828, 1e-4);
  EXPECT_NEAR(with.analytic().kp, 27.0234, 1e-4);  // tools/impedance_match.py
  EXPECT_NEAR(with.analytic().kd, 1.71948, 1e-5);
}

}  // namespace
}  // namespace imp::test
