#pragma once
// Reading an optimizer's saved state (checkpoint.json's "optimizer"): outside input when a run
// is resumed. nlohmann's get<std::size_t>() of a number that is not an integer, or out of the
// type's range, converts a double without a check (undefined behaviour: "dimension":
// 4.1e102 found by tests/fuzz, fuzz_json_readers). These read integers only, in range, and
// name the key in the std::invalid_argument they throw otherwise.
#include "imp/common/random.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace imp::learn::saved {

/// `value` as a T: an integer in JSON (not 2.5, not 1e20) within T's range.
template <class T>
T as_integer(const nlohmann::json& value, const std::string& what) {
  static_assert(std::numeric_limits<T>::is_integer, "an integer type");
  const auto fail = [&] {
    throw std::invalid_argument("saved state: " + what + ": expected an integer in [" +
                                std::to_string(std::numeric_limits<T>::min()) + ", " +
                                std::to_string(std::numeric_limits<T>::max()) + "], got " +
                                value.dump().substr(0, 64));
  };
  if (value.is_number_unsigned()) {
    const std::uint64_t u = value.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) fail();
    return static_cast<T>(u);
  }
  if (value.is_number_integer()) {
    const std::int64_t i = value.get<std::int64_t>();
    if (i < 0 ? (!std::numeric_limits<T>::is_signed ||
                 i < static_cast<std::int64_t>(std::numeric_limits<T>::min()))
              : static_cast<std::uint64_t>(i) > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) {
      fail();
    }
    return static_cast<T>(i);
  }
  fail();
  return T{};
}

/// The integer member `key` of the state object `j` (missing: an error).
template <class T>
T integer(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) {
    throw std::invalid_argument(std::string("saved state: expected key '") + key + "'");
  }
  return as_integer<T>(j.at(key), key);
}

/// As integer(), but `fallback` when `key` is missing.
template <class T>
T integer_or(const nlohmann::json& j, const char* key, T fallback) {
  if (!j.is_object() || !j.contains(key)) return fallback;
  return as_integer<T>(j.at(key), key);
}

/// A random generator's state: four 64-bit words.
inline Xoshiro256::State rng(const nlohmann::json& j, const char* key = "rng") {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_array() || j.at(key).size() != 4) {
    throw std::invalid_argument(std::string("saved state: ") + key + ": expected 4 integers");
  }
  Xoshiro256::State s{};
  for (std::size_t k = 0; k < 4; ++k) {
    s[k] = as_integer<std::uint64_t>(j.at(key).at(k), std::string(key) + "[" + std::to_string(k) + "]");
  }
  return s;
}

}  // namespace imp::learn::saved
