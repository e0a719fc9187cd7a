#pragma once
// Reading configuration files (scenes, trajectory specs, impedance, experiments) with errors
// that name the file, the JSON path, what was expected and what was found.
//
// Policy (STYLE.md, "one error policy"): bad outside input is rejected with a ConfigError,
// never a silent default; unknown keys are errors so that a typo cannot go unnoticed.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace imp::config {

/// Thrown for any invalid input file. what() reads
/// "<file>: <json path>: expected <what>, got <found>".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses a JSON file: only a regular file of at most limits::kMaxJsonFileBytes (a FIFO,
/// device or directory is refused), then as parse_json_text. Every failure is a ConfigError
/// naming the file.
nlohmann::json load_json_file(const std::string& path);

/// Parses JSON text that came from `origin` (a file name, "scene <hash>" for a document from
/// the bus, ...). The one safe path for every JSON input: at most kMaxJsonFileBytes, nesting
/// at most kMaxJsonDepth (checked while parsing, before anything recursive runs), numbers
/// within the double range, no duplicate keys, no NUL in keys. Errors are ConfigErrors
/// "<origin>: <json path>: <what>".
nlohmann::json parse_json_text(const std::string& text, const std::string& origin);

/// A library exception's text without nlohmann's "[json.exception.type_error.302] " prefix.
std::string library_message(const std::string& what);

/// A view of one value inside a document, remembering where it is (file and JSON path) so
/// that every error can say so. Cheap to copy; refers to the document, which must outlive it.
class Node {
 public:
  Node(const nlohmann::json& value, std::string file, std::string path = "$");

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const nlohmann::json& json() const { return *value_; }

  bool is_object() const { return value_->is_object(); }
  bool is_array() const { return value_->is_array(); }
  bool is_string() const { return value_->is_string(); }
  bool is_number() const { return value_->is_number(); }

  // --- objects -------------------------------------------------------------------------
  /// Fails unless this is an object whose keys are all in `allowed`.
  void expect_keys(std::initializer_list<std::string_view> allowed) const;
  bool has(std::string_view key) const;
  /// The member `key`; a missing key is an error ("expected key 'x'").
  Node at(std::string_view key) const;
  std::optional<Node> find(std::string_view key) const;

  double number(std::string_view key) const { return at(key).as_number(); }
  double number_or(std::string_view key, double fallback) const;
  /// A number in [lo, hi]; out of range is an error naming the range.
  double number_in(std::string_view key, double lo, double hi) const;
  double number_in_or(std::string_view key, double lo, double hi, double fallback) const;
  long long integer_in(std::string_view key, long long lo, long long hi) const;
  long long integer_in_or(std::string_view key, long long lo, long long hi,
                          long long fallback) const;
  std::string string(std::string_view key) const { return at(key).as_string(); }
  std::string string_or(std::string_view key, std::string fallback) const;
  /// A string that must be one of `choices`.
  std::string choice(std::string_view key, std::initializer_list<std::string_view> choices) const;
  std::string choice_or(std::string_view key, std::initializer_list<std::string_view> choices,
                        std::string fallback) const;
  bool boolean_or(std::string_view key, bool fallback) const;

  // --- arrays --------------------------------------------------------------------------
  std::size_t size() const;  ///< array length (fails unless an array)
  Node operator[](std::size_t index) const;
  /// Array of numbers; `expected_size` 0 means any length.
  std::vector<double> as_numbers(std::size_t expected_size = 0) const;
  Eigen::Vector3d as_vector3() const;

  // --- scalars -------------------------------------------------------------------------
  double as_number() const;  ///< finite number
  long long as_integer() const;
  std::string as_string() const;
  bool as_bool() const;

  /// Throws ConfigError "<file>: <path>: expected <expected>, got <what is here>".
  [[noreturn]] void fail(std::string_view expected) const;
  /// Throws ConfigError "<file>: <path>: <message>".
  [[noreturn]] void fail_message(std::string_view message) const;

 private:
  const nlohmann::json* value_;
  std::string file_;
  std::string path_;
};

/// A short description of a JSON value for error messages: `"abc"`, `3.5`, `an object`.
std::string describe(const nlohmann::json& value);

}  // namespace imp::config
