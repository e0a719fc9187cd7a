#pragma once
// Helpers shared by the unit tests: paths to the source tree and scenes built in code.

#include <nlohmann/json.hpp>

#include <chrono>
#include <string>
#include <thread>

namespace imp::test {

inline std::string source_path(const std::string& relative) {
  return std::string(IMP_SOURCE_DIR) + "/" + relative;
}

inline std::string asset_path(const std::string& relative) {
  return std::string(IMP_TEST_ASSETS) + "/" + relative;
}

/// Polls `done` every 20 ms until it holds or `timeout` passes (DDS discovery and matching in
/// tests with real participants); returns its last value.
template <class Done>
bool wait_until(Done done, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

}  // namespace imp::test
