// A gcc-built mutation test of the JSON readers (no clang needed; tests/fuzz/ has the
// libFuzzer targets): the project's own scene, trajectory and experiment files, mutated with a
// fixed seed, must each either parse or fail with a ConfigError — never another exception, a
// crash or a hang.
#include "imp/common/json_config.hpp"
#include "imp/generator/trajectory_spec.hpp"
#include "imp/learner/experiment.hpp"
#include "imp/physics/scene_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

namespace imp {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Tokens that found bugs before (out-of-range numbers, deep nesting, NUL keys) or that shift
// the structure (brackets, quotes, commas).
const char* const kTokens[] = {"1e309", "-1e309", "1e308", "-1e308", "1e8", "100000000",
                               "18446744073709551616", "0", "-1", "0.5", "null", "true",
                               "\"\"", "\"\\u0000\"", "\"a\\u0000b\":1,", "{", "}", "[", "]",
                               ",", ":", "\"", "[[[[[[[[[[[[[[[[[[[[", "\"kp\": 1e9,",
                               "\"steps\": 1000000,", "\"substeps\": 1000,", "NaN", "\\"};

std::string mutate(std::string text, std::mt19937_64& rng) {
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int k = 0; k < edits && !text.empty(); ++k) {
    const std::size_t at = rng() % text.size();
    switch (rng() % 5) {
      case 0: text[at] = static_cast<char>(rng() % 256); break;
      case 1: text.insert(at, kTokens[rng() % (sizeof kTokens / sizeof kTokens[0])]); break;
      case 2: text.erase(at, 1 + rng() % 16); break;
      case 3: {  // a copy of one span somewhere else (duplicate keys, repeated objects)
        const std::size_t len = 1 + rng() % 64;
        text.insert(rng() % text.size(), text.substr(at, len));
        break;
      }
      default: {  // a number replaced by an extreme one
        const std::size_t digit = text.find_first_of("0123456789", at);
        if (digit != std::string::npos) text.replace(digit, 1, kTokens[rng() % 7]);
      }
    }
  }
  return text;
}

template <class Reader>
void fuzz_file(const std::string& path, Reader read_doc, int runs, std::uint64_t seed) {
  const std::string original = read(std::string(IMP_SOURCE_DIR) + "/" + path);
  ASSERT_FALSE(original.empty()) << path;
  std::mt19937_64 rng(seed);
  int accepted = 0;
  int rejected = 0;
  for (int i = 0; i < runs; ++i) {
    const std::string text = mutate(original, rng);
    try {
      const nlohmann::json doc = config::parse_json_text(text, path);
      read_doc(config::Node(doc, path));
      ++accepted;
    } catch (const config::ConfigError&) {
      ++rejected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << " mutation " << i << ": " << typeid(e).name() << ": " << e.what()
                    << "\n--- input (first 400 bytes) ---\n" << text.substr(0, 400);
      return;
    }
  }
  // Both outcomes must occur, or the mutations test nothing.
  EXPECT_GT(rejected, runs / 10) << path;
  EXPECT_GT(accepted, 0) << path;
}

TEST(JsonMutation, SceneReader) {
  for (const char* f : {"deploy/scenes/paper-config1.json", "deploy/scenes/paper-config3.json",
                        "deploy/scenes/match-1dof-body.json"}) {
    fuzz_file(f, [](const config::Node& n) { physics::parse_scene(n); }, 1500, 11);
  }
}

TEST(JsonMutation, TrajectorySpecReader) {
  for (const char* f : {"deploy/trajectories/paper-config1.json",
                        "deploy/trajectories/paper-config3.json",
                        "deploy/trajectories/match-3link.json"}) {
    fuzz_file(f, [](const config::Node& n) { gen::parse_trajectory_spec(n); }, 1500, 12);
  }
}

TEST(JsonMutation, ExperimentReader) {
  for (const std::string f : {"deploy/experiments/config1-kp.json",
                              "deploy/experiments/match-3link.json",
                              "tests/assets/experiments/tiny-config1.json"}) {
    const std::string dir = std::string(IMP_SOURCE_DIR) + "/" + f.substr(0, f.rfind('/'));
    fuzz_file(f, [&](const config::Node& n) { learn::parse_experiment(n, dir); }, 1500, 13);
  }
}

}  // namespace
}  // namespace imp
