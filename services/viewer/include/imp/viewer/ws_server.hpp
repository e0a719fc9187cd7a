#pragma once
// imp-viewer's server: one TCP port for both the Foxglove WebSocket protocol (clients that
// offer the subprotocol foxglove.websocket.v1) and plain HTTP GET of the page's files.
// websocketpp on standalone asio, one network thread; publish() may be called from any thread
// (it hands the frame to the network thread). A client that does not keep up loses messages
// (counted) instead of growing the server's memory.

#include "imp/viewer/foxglove_protocol.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace imp::viewer {

struct ServerOptions {
  std::string address = "127.0.0.1";  ///< listen address; loopback unless asked otherwise
  std::uint16_t port = 8765;          ///< 0: any free port (see ViewerServer::port)
  std::string name = "imp-viewer";    ///< serverInfo's name
  std::vector<foxglove::Channel> channels;
  std::map<std::string, std::string> http_roots;  ///< URL prefix -> directory (static_files.hpp)
  std::size_t max_clients = 16;
  std::size_t max_buffered_bytes = 4u << 20;  ///< per client; beyond it messages are dropped
  std::function<void(const std::string&)> log;  ///< one line per event (connect, errors)
};

struct ServerStats {
  std::uint64_t clients = 0;     ///< connected now
  std::uint64_t sent = 0;        ///< message frames sent
  std::uint64_t dropped = 0;     ///< message frames dropped for slow clients
  std::uint64_t http_requests = 0;
};

class ViewerServer {
 public:
  /// Binds and starts serving. Throws std::invalid_argument for an address that is not an IP
  /// address, std::runtime_error naming address:port when it cannot listen there.
  explicit ViewerServer(ServerOptions options);
  ~ViewerServer();
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  std::uint16_t port() const;
  /// Sends `payload` on `channel_id` to every subscription of it.
  void publish(std::uint32_t channel_id, std::string payload, std::uint64_t time_ns);
  /// As publish, and also kept: each later subscription of the channel gets it first
  /// (the scene, which does not change).
  void publish_latched(std::uint32_t channel_id, std::string payload, std::uint64_t time_ns);
  ServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imp::viewer
