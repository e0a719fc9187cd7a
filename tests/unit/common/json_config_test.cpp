// The configuration reader: paths in errors, ranges, choices, unknown keys.
#include "imp/common/json_config.hpp"

#include <gtest/gtest.h>

namespace imp::config {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(JsonConfig, ReadsValuesAndFallsBack) {
  const nlohmann::json j = {{"a", 2.5}, {"n", 3}, {"s", "x"}, {"v", {1, 2, 3}}};
  const Node n(j, "f.json");
  EXPECT_DOUBLE_EQ(n.number("a"), 2.5);
  EXPECT_DOUBLE_EQ(n.number_or("missing", 7.0), 7.0);
  EXPECT_EQ(n.integer_in("n", 0, 10), 3);
  EXPECT_EQ(n.string("s"), "x");
  EXPECT_EQ(n.at("v").as_vector3(), Eigen::Vector3d(1, 2, 3));
}

TEST(JsonConfig, ErrorsNameFilePathExpectationAndValue) {
  const nlohmann::json j = {{"outer", {{"list", {1, "two", 3}}, {"x", 11}, {"c", "red"}}}};
  const Node n(j, "f.json");
  EXPECT_EQ(error_of([&] { n.at("outer").at("list").as_numbers(3); }),
            "f.json: $.outer.list[1]: expected a number, got \"two\"");
  EXPECT_EQ(error_of([&] { n.at("outer").number_in("x", 0, 10); }),
            "f.json: $.outer.x: expected a number in [0, 10], got 11");
  EXPECT_EQ(error_of([&] { n.at("outer").choice("c", {"blue", "green"}); }),
            "f.json: $.outer.c: expected one of 'blue', 'green', got \"red\"");
  EXPECT_EQ(error_of([&] { n.at("outer").at("y"); }),
            "f.json: $.outer: expected key 'y', got no such key");
  EXPECT_EQ(error_of([&] { n.at("outer").expect_keys({"list", "x"}); }),
            "f.json: $.outer.c: unknown key (expected one of 'list', 'x')");
}

TEST(JsonConfig, IntegersMustBeWhole) {
  const nlohmann::json j = {{"n", 2.5}, {"m", 4.0}};
  const Node n(j, "f.json");
  EXPECT_EQ(error_of([&] { n.integer_in("n", 0, 10); }),
            "f.json: $.n: expected an integer, got 2.5");
  EXPECT_EQ(n.integer_in("m", 0, 10), 4);
}

TEST(JsonConfig, SyntaxErrorsNameTheOrigin) {
  const std::string e = error_of([] { parse_json_text("{\"a\": ", "flag --x"); });
  EXPECT_EQ(e.rfind("flag --x: not valid JSON (at byte", 0), 0u) << e;
}

}  // namespace
}  // namespace imp::config
