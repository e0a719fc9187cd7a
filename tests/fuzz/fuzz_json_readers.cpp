// libFuzzer target: the JSON readers of every file the project reads (scene, trajectory spec,
// experiment, impedance, a checkpoint's optimizer state), through the one safe parsing path.
// Any input must parse or fail with config::ConfigError (or, for an optimizer state, the
// documented std::invalid_argument): another exception, a crash, a sanitizer report or a
// leak is a finding. The first input byte picks the reader.
#include "imp/common/json_config.hpp"
#include "imp/common/printable.hpp"
#include "imp/generator/trajectory_spec.hpp"
#include "imp/learner/experiment.hpp"
#include "imp/learner/optimizer.hpp"
#include "imp/physics/impedance.hpp"
#include "imp/physics/scene_file.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

using namespace imp;

[[noreturn]] void finding(const char* reader, const std::exception& e) {
  std::fprintf(stderr, "%s: unexpected %s: %s\n", reader, typeid(e).name(), e.what());
  std::abort();
}

void restore_optimizer(const config::Node& n, const char* algorithm) {
  learn::OptimizerSettings s;
  s.lower.assign(4, -1.0);
  s.upper.assign(4, 1.0);
  s.budget = 50;
  auto optimizer = learn::make_optimizer(algorithm, s);
  try {
    optimizer->restore(n.json());
  } catch (const std::invalid_argument&) {
  } catch (const nlohmann::json::exception&) {
    // type errors of a malformed state: learning_run turns them into a ConfigError
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const char* reader = "?";
  try {
    (void)text::printable(text, 4096);
    const nlohmann::json doc = config::parse_json_text(text, "fuzz.json");
    const config::Node n(doc, "fuzz.json");
    switch (data[0] % 6) {
      case 0: reader = "scene"; physics::parse_scene(n); break;
      case 1: reader = "trajectory spec"; gen::parse_trajectory_spec(n); break;
      case 2: reader = "experiment"; learn::parse_experiment(n, ""); break;
      case 3: reader = "impedance"; physics::parse_impedance(n, physics::scene_impedance(physics::default_scene())); break;
      case 4: reader = "dhc state"; restore_optimizer(n, "dhc"); break;
      default: reader = "cmaes state"; restore_optimizer(n, "cmaes"); break;
    }
  } catch (const config::ConfigError&) {
  } catch (const std::exception& e) {
    finding(reader, e);
  }
  return 0;
}
