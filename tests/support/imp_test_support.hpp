#pragma once
// Helpers shared by the unit tests: paths to the source tree and scenes built in code.

#include <nlohmann/json.hpp>

#include <string>

namespace imp::test {

inline std::string source_path(const std::string& relative) {
  return std::string(IMP_SOURCE_DIR) + "/" + relative;
}

inline std::string asset_path(const std::string& relative) {
  return std::string(IMP_TEST_ASSETS) + "/" + relative;
}

}  // namespace imp::test
