#include "imp/viewer/foxglove_protocol.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <limits>

namespace imp::viewer::foxglove {

using nlohmann::json;

std::string server_info(const std::string& name, const std::string& session_id) {
  return json{{"op", "serverInfo"},
              {"name", name},
              {"capabilities", json::array()},
              {"supportedEncodings", json::array()},
              {"metadata", json::object()},
              {"sessionId", session_id}}
      .dump();
}

std::string advertise(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const Channel& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string status(int level, const std::string& message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

std::string message_data(std::uint32_t subscription_id, std::uint64_t time_ns,
                         const std::string& payload) {
  std::string out;
  out.reserve(13 + payload.size());
  out.push_back(static_cast<char>(0x01));
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((subscription_id >> (8 * i)) & 0xff));
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((time_ns >> (8 * i)) & 0xff));
  out += payload;
  return out;
}

namespace {

// A JSON number that is an integer in [0, 2^32).
bool as_u32(const json& v, std::uint32_t& out) {
  if (!v.is_number_integer()) return false;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > std::numeric_limits<std::uint32_t>::max()) return false;
    out = static_cast<std::uint32_t>(u);
    return true;
  }
  const auto s = v.get<std::int64_t>();
  if (s < 0 || s > static_cast<std::int64_t>(std::numeric_limits<std::uint32_t>::max())) return false;
  out = static_cast<std::uint32_t>(s);
  return true;
}

}  // namespace

std::vector<std::string> Subscriptions::apply(const std::string& text,
                                              const std::vector<Channel>& channels) {
  std::vector<std::string> problems;
  if (text.size() > max_client_frame) {
    return {"frame of " + std::to_string(text.size()) + " bytes refused (at most " +
            std::to_string(max_client_frame) + ")"};
  }
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return {"frame is not a JSON object"};
  const auto op = doc.find("op");
  if (op == doc.end() || !op->is_string()) return {"frame has no string field 'op'"};
  if (*op == "subscribe") {
    const auto subs = doc.find("subscriptions");
    if (subs == doc.end() || !subs->is_array()) return {"subscribe: 'subscriptions' must be an array"};
    for (const json& s : *subs) {
      std::uint32_t id = 0, channel = 0;
      if (!s.is_object() || !s.contains("id") || !s.contains("channelId") ||
          !as_u32(s["id"], id) || !as_u32(s["channelId"], channel)) {
        problems.push_back("subscribe: each entry needs 'id' and 'channelId', integers in [0, 2^32)");
        continue;
      }
      const bool known = std::any_of(channels.begin(), channels.end(),
                                     [&](const Channel& c) { return c.id == channel; });
      if (!known) {
        problems.push_back("subscribe: no channel " + std::to_string(channel));
      } else if (by_id_.count(id)) {
        problems.push_back("subscribe: subscription id " + std::to_string(id) + " is in use");
      } else if (by_id_.size() >= max_subscriptions) {
        problems.push_back("subscribe: at most " + std::to_string(max_subscriptions) +
                           " subscriptions per client");
      } else {
        by_id_[id] = channel;
      }
    }
  } else if (*op == "unsubscribe") {
    const auto ids = doc.find("subscriptionIds");
    if (ids == doc.end() || !ids->is_array()) return {"unsubscribe: 'subscriptionIds' must be an array"};
    for (const json& v : *ids) {
      std::uint32_t id = 0;
      if (!as_u32(v, id)) {
        problems.push_back("unsubscribe: ids are integers in [0, 2^32)");
      } else if (by_id_.erase(id) == 0) {
        problems.push_back("unsubscribe: no subscription " + std::to_string(id));
      }
    }
  }
  return problems;
}

std::vector<std::uint32_t> Subscriptions::on_channel(std::uint32_t channel_id) const {
  std::vector<std::uint32_t> out;
  for (const auto& [sub, channel] : by_id_) {
    if (channel == channel_id) out.push_back(sub);
  }
  return out;
}

}  // namespace imp::viewer::foxglove
