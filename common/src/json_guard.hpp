#pragma once
// The checks made while nlohmann's parser runs (its callback sees every container and key
// before the document is complete): nesting depth, duplicate keys, NUL in keys. It also
// tracks the JSON path being parsed, so that an error (a syntax error, a number out of the
// double range) can say where it is.

#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <vector>

namespace imp::config::detail {

class GuardedParse {
 public:
  explicit GuardedParse(std::string origin) : origin_(std::move(origin)) {}
  GuardedParse(const GuardedParse&) = delete;
  GuardedParse& operator=(const GuardedParse&) = delete;

  /// The callback to hand to nlohmann::json::parse; refers to *this.
  nlohmann::json::parser_callback_t callback();
  /// The JSON path of the value being parsed ("$.timing.steps"), cut after 8 levels.
  std::string where() const;

 private:
  struct Frame {
    bool array = false;
    std::size_t index = 0;       // elements completed (arrays)
    std::string key;             // last key seen (objects)
    bool has_key = false;
    std::set<std::string> keys;  // every key seen (objects)
  };
  bool on_event(int depth, nlohmann::json::parse_event_t event, const nlohmann::json& parsed);
  void element_done();

  std::string origin_;
  std::vector<Frame> frames_;
};

/// An exception text without nlohmann's "[json.exception.parse_error.101] " prefix.
std::string without_prefix(const std::string& what);

}  // namespace imp::config::detail
