#include "imp/viewer/ws_server.hpp"

#include "imp/common/regular_file.hpp"
#include "imp/viewer/static_files.hpp"

#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <unistd.h>

namespace imp::viewer {

namespace {
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;
constexpr std::size_t max_http_file = 16u << 20;

struct Client {
  foxglove::Subscriptions subscriptions;
};

struct Latched {
  std::string payload;
  std::uint64_t time_ns = 0;
};
}  // namespace

struct ViewerServer::Impl {
  ServerOptions options;
  WsServer server;
  std::thread thread;
  std::uint16_t port = 0;
  // Only the network thread touches these two.
  std::map<Handle, Client, std::owner_less<Handle>> clients;
  std::map<std::uint32_t, Latched> latched;
  std::atomic<std::uint64_t> n_clients{0}, sent{0}, dropped{0}, http_requests{0};

  void log(const std::string& line) const {
    if (options.log) options.log(line);
  }

  void send(const Handle& h, const std::string& frame, websocketpp::frame::opcode::value op) {
    websocketpp::lib::error_code ec;
    server.send(h, frame, op, ec);
    if (ec) log("send failed: " + ec.message());
  }

  void send_message(const Handle& h, std::uint32_t sub, const std::string& payload,
                    std::uint64_t time_ns) {
    websocketpp::lib::error_code ec;
    auto con = server.get_con_from_hdl(h, ec);
    if (ec || !con) return;
    if (con->get_buffered_amount() > options.max_buffered_bytes) {
      ++dropped;
      return;
    }
    con->send(foxglove::message_data(sub, time_ns, payload), websocketpp::frame::opcode::binary);
    ++sent;
  }

  bool on_validate(Handle h) {
    auto con = server.get_con_from_hdl(h);
    const auto& offered = con->get_requested_subprotocols();
    if (std::find(offered.begin(), offered.end(), foxglove::subprotocol) == offered.end()) {
      log("refused a WebSocket client that does not offer " + std::string(foxglove::subprotocol));
      con->set_status(websocketpp::http::status_code::bad_request);
      return false;
    }
    if (clients.size() >= options.max_clients) {
      log("refused a client: " + std::to_string(options.max_clients) + " connected already");
      con->set_status(websocketpp::http::status_code::service_unavailable);
      return false;
    }
    con->select_subprotocol(foxglove::subprotocol);
    return true;
  }

  void on_open(Handle h) {
    clients[h];
    n_clients = clients.size();
    auto con = server.get_con_from_hdl(h);
    log("client connected from " + con->get_remote_endpoint());
    send(h, foxglove::server_info(options.name, std::to_string(::getpid())),
         websocketpp::frame::opcode::text);
    send(h, foxglove::advertise(options.channels), websocketpp::frame::opcode::text);
  }

  void on_close(Handle h) {
    clients.erase(h);
    n_clients = clients.size();
  }

  void on_message(Handle h, WsServer::message_ptr msg) {
    auto it = clients.find(h);
    if (it == clients.end()) return;
    if (msg->get_opcode() != websocketpp::frame::opcode::text) {
      send(h, foxglove::status(1, "binary client messages are not supported (no clientPublish)"),
           websocketpp::frame::opcode::text);
      return;
    }
    const auto before = it->second.subscriptions.all();
    for (const std::string& problem : it->second.subscriptions.apply(msg->get_payload(), options.channels)) {
      send(h, foxglove::status(2, problem), websocketpp::frame::opcode::text);
    }
    // New subscriptions of a latched channel get its message at once.
    for (const auto& [sub, channel] : it->second.subscriptions.all()) {
      if (before.count(sub)) continue;
      const auto l = latched.find(channel);
      if (l != latched.end()) send_message(h, sub, l->second.payload, l->second.time_ns);
    }
  }

  void on_http(Handle h) {
    ++http_requests;
    auto con = server.get_con_from_hdl(h);
    const std::string resource = con->get_resource();
    const auto file = con->get_request().get_method() == "GET"
                          ? resolve_static(options.http_roots, resource)
                          : std::nullopt;
    std::string body;
    bool readable = false;
    if (file) {
      try {  // bounded before it is read, not after: a large file is not held to be refused
        body = files::read_regular_file(*file, max_http_file);
        readable = true;
      } catch (const std::exception&) {
      }
    }
    if (!readable) {
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found: " + resource.substr(0, 200) + "\n");
      con->append_header("Content-Type", "text/plain; charset=utf-8");
      return;
    }
    con->set_status(websocketpp::http::status_code::ok);
    con->append_header("Content-Type", content_type(*file));
    con->append_header("Cache-Control", "no-cache");
    con->set_body(body);
  }

  void deliver(std::uint32_t channel, const std::string& payload, std::uint64_t time_ns) {
    for (auto& [h, client] : clients) {
      for (std::uint32_t sub : client.subscriptions.on_channel(channel)) {
        send_message(h, sub, payload, time_ns);
      }
    }
  }
};

ViewerServer::ViewerServer(ServerOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  s.server.clear_access_channels(websocketpp::log::alevel::all);
  s.server.clear_error_channels(websocketpp::log::elevel::all);
  s.server.init_asio();
  s.server.set_reuse_addr(true);
  s.server.set_validate_handler([&s](Handle h) { return s.on_validate(h); });
  s.server.set_open_handler([&s](Handle h) { s.on_open(h); });
  s.server.set_close_handler([&s](Handle h) { s.on_close(h); });
  s.server.set_fail_handler([&s](Handle h) { s.on_close(h); });
  s.server.set_message_handler([&s](Handle h, WsServer::message_ptr m) { s.on_message(h, m); });
  s.server.set_http_handler([&s](Handle h) { s.on_http(h); });
  const std::string where = s.options.address + ":" + std::to_string(s.options.port);
  asio::error_code aec;
  const auto address = asio::ip::make_address(s.options.address, aec);
  if (aec) throw std::invalid_argument("listen address '" + s.options.address + "': " + aec.message());
  websocketpp::lib::error_code ec;
  s.server.listen(asio::ip::tcp::endpoint(address, s.options.port), ec);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
  s.server.start_accept(ec);
  if (ec) throw std::runtime_error("cannot accept on " + where + ": " + ec.message());
  s.port = s.server.get_local_endpoint(aec).port();
  s.thread = std::thread([&s] { s.server.run(); });
}

ViewerServer::~ViewerServer() {
  Impl& s = *impl_;
  asio::post(s.server.get_io_service(), [&s] {
    websocketpp::lib::error_code ec;
    s.server.stop_listening(ec);
    for (auto& [h, client] : s.clients) s.server.close(h, websocketpp::close::status::going_away, "", ec);
  });
  // Closing handshakes get a moment; then the loop is stopped regardless.
  for (int i = 0; i < 50 && s.n_clients.load() > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  s.server.stop();
  if (s.thread.joinable()) s.thread.join();
}

std::uint16_t ViewerServer::port() const { return impl_->port; }

void ViewerServer::publish(std::uint32_t channel_id, std::string payload, std::uint64_t time_ns) {
  Impl* s = impl_.get();
  asio::post(s->server.get_io_service(), [s, channel_id, payload = std::move(payload), time_ns] {
    s->deliver(channel_id, payload, time_ns);
  });
}

void ViewerServer::publish_latched(std::uint32_t channel_id, std::string payload,
                                   std::uint64_t time_ns) {
  Impl* s = impl_.get();
  asio::post(s->server.get_io_service(), [s, channel_id, payload = std::move(payload), time_ns] {
    s->latched[channel_id] = {payload, time_ns};
    s->deliver(channel_id, payload, time_ns);
  });
}

ServerStats ViewerServer::stats() const {
  return {impl_->n_clients.load(), impl_->sent.load(), impl_->dropped.load(),
          impl_->http_requests.load()};
}

}  // namespace imp::viewer
