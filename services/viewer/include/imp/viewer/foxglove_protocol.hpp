#pragma once
// The Foxglove WebSocket protocol (subprotocol "foxglove.websocket.v1", spec:
// github.com/foxglove/ws-protocol docs/spec.md), the part a server that only publishes needs:
// serverInfo and advertise (JSON text frames, server to client), subscribe and unsubscribe
// (client to server), Message Data binary frames (opcode 0x01, little endian). No sockets
// here: the WebSocket server (ws_server) feeds text in and sends what these functions build.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace imp::viewer::foxglove {

inline constexpr const char* subprotocol = "foxglove.websocket.v1";
/// A client's JSON frame longer than this is refused (subscribe requests are small).
inline constexpr std::size_t max_client_frame = 64 * 1024;
/// Subscriptions per client (each channel at most once is the normal case).
inline constexpr std::size_t max_subscriptions = 256;

struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         ///< "json", "cdr"
  std::string schema_name;
  std::string schema;           ///< JSON Schema text, or the IDL text
  std::string schema_encoding;  ///< "jsonschema", "omgidl"
};

std::string server_info(const std::string& name, const std::string& session_id);
std::string advertise(const std::vector<Channel>& channels);
/// A status frame: level 0 info, 1 warning, 2 error.
std::string status(int level, const std::string& message);

/// u8 0x01 | u32 subscription id | u64 receive time (ns) | payload.
std::string message_data(std::uint32_t subscription_id, std::uint64_t time_ns,
                         const std::string& payload);

/// One client's subscriptions: subscription id (chosen by the client) -> channel id.
class Subscriptions {
 public:
  /// Applies one client text frame. Returns the problems found, one line each, for a status
  /// frame (empty: all applied). Unknown ops are ignored, as the spec allows; a malformed
  /// frame (not JSON, missing or mistyped fields, unknown channel, a subscription id in use)
  /// changes nothing for that entry.
  std::vector<std::string> apply(const std::string& text, const std::vector<Channel>& channels);

  /// The subscription ids on `channel_id` (sorted).
  std::vector<std::uint32_t> on_channel(std::uint32_t channel_id) const;
  std::size_t size() const { return by_id_.size(); }
  const std::map<std::uint32_t, std::uint32_t>& all() const { return by_id_; }

 private:
  std::map<std::uint32_t, std::uint32_t> by_id_;
};

}  // namespace imp::viewer::foxglove
