#include "imp/common/json_config.hpp"

#include "imp/common/input_limits.hpp"
#include "imp/common/printable.hpp"
#include "imp/common/regular_file.hpp"
#include "json_guard.hpp"

#include <cmath>
#include <sstream>

namespace imp::config {
namespace {

std::string join_choices(std::initializer_list<std::string_view> choices) {
  std::string out;
  for (auto c : choices) {
    if (!out.empty()) out += ", ";
    out += "'";
    out += c;
    out += "'";
  }
  return out;
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace

nlohmann::json parse_json_text(const std::string& text, const std::string& origin) {
  if (text.size() > limits::kMaxJsonFileBytes) {
    throw ConfigError(origin + ": too large (" + std::to_string(text.size()) +
                      " bytes of JSON, at most " + std::to_string(limits::kMaxJsonFileBytes) +
                      ")");
  }
  detail::GuardedParse guard(origin);
  try {
    return nlohmann::json::parse(text, guard.callback());
  } catch (const nlohmann::json::parse_error& e) {
    throw ConfigError(origin + ": not valid JSON (at byte " + std::to_string(e.byte) + ", in " +
                      guard.where() + "): " + detail::without_prefix(e.what()));
  } catch (const nlohmann::json::exception& e) {
    // out_of_range 406: a number past the double range (1e309)
    throw ConfigError(origin + ": " + guard.where() + ": " + detail::without_prefix(e.what()) +
                      " (expected a number within the double range)");
  }
}

nlohmann::json load_json_file(const std::string& path) {
  return parse_json_text(files::read_regular_file(path, limits::kMaxJsonFileBytes), path);
}

std::string library_message(const std::string& what) { return detail::without_prefix(what); }

std::string describe(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::array: return "an array of " + std::to_string(value.size());
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::discarded: return "nothing";
    default: {
      std::string text = value.dump();
      if (text.size() > 40) text = text.substr(0, 37) + "...";
      return text;
    }
  }
}

Node::Node(const nlohmann::json& value, std::string file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

void Node::fail(std::string_view expected) const {
  throw ConfigError(file_ + ": " + path_ + ": expected " + std::string(expected) + ", got " +
                    describe(*value_));
}

void Node::fail_message(std::string_view message) const {
  throw ConfigError(file_ + ": " + path_ + ": " + std::string(message));
}

void Node::expect_keys(std::initializer_list<std::string_view> allowed) const {
  if (!value_->is_object()) fail("an object");
  for (const auto& item : value_->items()) {
    bool known = false;
    for (auto a : allowed) known = known || item.key() == a;
    if (!known) {
      throw ConfigError(file_ + ": " + path_ + "." + text::printable(item.key(), 64) + ": unknown key (expected one of " +
                        join_choices(allowed) + ")");
    }
  }
}

bool Node::has(std::string_view key) const {
  return value_->is_object() && value_->contains(key);
}

Node Node::at(std::string_view key) const {
  if (!value_->is_object()) fail("an object");
  auto it = value_->find(key);
  if (it == value_->end()) {
    throw ConfigError(file_ + ": " + path_ + ": expected key '" + std::string(key) +
                      "', got no such key");
  }
  return Node(*it, file_, path_ + "." + std::string(key));
}

std::optional<Node> Node::find(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return at(key);
}

double Node::number_or(std::string_view key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

double Node::number_in(std::string_view key, double lo, double hi) const {
  Node n = at(key);
  double v = n.as_number();
  if (v < lo || v > hi) {
    n.fail("a number in [" + format_number(lo) + ", " + format_number(hi) + "]");
  }
  return v;
}

double Node::number_in_or(std::string_view key, double lo, double hi, double fallback) const {
  return has(key) ? number_in(key, lo, hi) : fallback;
}

long long Node::integer_in(std::string_view key, long long lo, long long hi) const {
  Node n = at(key);
  long long v = n.as_integer();
  if (v < lo || v > hi) {
    n.fail("an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

long long Node::integer_in_or(std::string_view key, long long lo, long long hi,
                              long long fallback) const {
  return has(key) ? integer_in(key, lo, hi) : fallback;
}

std::string Node::string_or(std::string_view key, std::string fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string Node::choice(std::string_view key,
                         std::initializer_list<std::string_view> choices) const {
  Node n = at(key);
  std::string v = n.as_string();
  for (auto c : choices) {
    if (v == c) return v;
  }
  n.fail("one of " + join_choices(choices));
}

std::string Node::choice_or(std::string_view key, std::initializer_list<std::string_view> choices,
                            std::string fallback) const {
  return has(key) ? choice(key, choices) : fallback;
}

bool Node::boolean_or(std::string_view key, bool fallback) const {
  return has(key) ? at(key).as_bool() : fallback;
}

std::size_t Node::size() const {
  if (!value_->is_array()) fail("an array");
  return value_->size();
}

Node Node::operator[](std::size_t index) const {
  if (index >= size()) fail("an array with more than " + std::to_string(index) + " elements");
  return Node((*value_)[index], file_, path_ + "[" + std::to_string(index) + "]");
}

std::vector<double> Node::as_numbers(std::size_t expected_size) const {
  if (!value_->is_array()) {
    fail(expected_size ? "an array of " + std::to_string(expected_size) + " numbers"
                       : std::string("an array of numbers"));
  }
  if (expected_size != 0 && value_->size() != expected_size) {
    fail("an array of " + std::to_string(expected_size) + " numbers");
  }
  std::vector<double> out;
  out.reserve(value_->size());
  for (std::size_t i = 0; i < value_->size(); ++i) out.push_back((*this)[i].as_number());
  return out;
}

Eigen::Vector3d Node::as_vector3() const {
  auto v = as_numbers(3);
  return {v[0], v[1], v[2]};
}

double Node::as_number() const {
  if (!value_->is_number()) fail("a number");
  double v = value_->get<double>();
  if (!std::isfinite(v)) fail("a finite number");
  return v;
}

long long Node::as_integer() const {
  if (value_->is_number_integer()) return value_->get<long long>();
  if (value_->is_number_float()) {
    double v = value_->get<double>();
    if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9.0e15) {
      return static_cast<long long>(v);
    }
  }
  fail("an integer");
}

std::string Node::as_string() const {
  if (!value_->is_string()) fail("a string");
  return value_->get<std::string>();
}

bool Node::as_bool() const {
  if (!value_->is_boolean()) fail("true or false");
  return value_->get<bool>();
}

}  // namespace imp::config
