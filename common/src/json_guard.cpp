#include "json_guard.hpp"

#include "imp/common/input_limits.hpp"
#include "imp/common/json_config.hpp"
#include "imp/common/printable.hpp"

namespace imp::config::detail {

nlohmann::json::parser_callback_t GuardedParse::callback() {
  return [this](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    return on_event(depth, event, parsed);
  };
}

std::string GuardedParse::where() const {
  std::string out = "$";
  std::size_t shown = 0;
  for (const Frame& f : frames_) {
    if (++shown > 8) return out + "...";
    if (f.array) {
      out += "[" + std::to_string(f.index) + "]";
    } else if (f.has_key) {
      // A key is shown escaped: a control character in it must not end the error line.
      out += "." + text::printable(f.key, 64);
    }
  }
  return out;
}

void GuardedParse::element_done() {
  if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
}

bool GuardedParse::on_event(int depth, nlohmann::json::parse_event_t event,
                            const nlohmann::json& parsed) {
  using E = nlohmann::json::parse_event_t;
  switch (event) {
    case E::object_start:
    case E::array_start:
      // `depth` counts the containers already open around this one.
      if (static_cast<std::size_t>(depth) >= limits::kMaxJsonDepth) {
        throw ConfigError(origin_ + ": " + where() + ": nested deeper than " +
                          std::to_string(limits::kMaxJsonDepth) + " levels");
      }
      frames_.push_back(Frame{});
      frames_.back().array = event == E::array_start;
      break;
    case E::object_end:
    case E::array_end:
      if (!frames_.empty()) frames_.pop_back();
      element_done();
      break;
    case E::key: {
      Frame& f = frames_.back();
      const std::string& key = parsed.get_ref<const std::string&>();
      f.key = key;
      f.has_key = true;
      if (key.find('\0') != std::string::npos) {
        throw ConfigError(origin_ + ": " + where() + ": a key holds a NUL character (\\u0000)");
      }
      if (!f.keys.insert(key).second) {
        throw ConfigError(origin_ + ": " + where() + ": duplicate key '" + text::printable(key, 64) +
                          "' (each key may appear once in an object)");
      }
      break;
    }
    case E::value:
      element_done();
      break;
  }
  return true;
}

std::string without_prefix(const std::string& what) {
  if (what.rfind("[json.exception.", 0) == 0) {
    const auto end = what.find("] ");
    if (end != std::string::npos) return what.substr(end + 2);
  }
  return what;
}

}  // namespace imp::config::detail
