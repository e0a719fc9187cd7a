#include "imp/dynamixel/bus.hpp"

#include "imp/dynamixel/errors.hpp"

#include <chrono>
#include <cstdio>

namespace imp::dynamixel {
namespace {

long long now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string format_ms(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f ms", ms);
  return buf;
}

std::string range(std::uint16_t address, std::uint16_t length) {
  return std::to_string(address) + " (" + std::to_string(length) + (length == 1 ? " byte)" : " bytes)");
}

}  // namespace

std::string describe_refusal(std::uint8_t id, const std::string& what, std::uint8_t error_byte) {
  return "servo " + std::to_string(id) + ": " + what + " refused: " + status_error_to_string(error_byte);
}

Bus::Bus(SerialPort& port, double latency_timer_ms)
    : port_(port), latency_timer_ms_(latency_timer_ms), parser_(ParserOptions{true, kMaxPacketLength}) {}

double Bus::packet_timeout_ms(std::size_t bytes) const {
  const double byte_time_ms = 10000.0 / port_.baud();
  return byte_time_ms * static_cast<double>(bytes) + 2.0 * latency_timer_ms_ + 2.0;
}

std::string Bus::send(const Bytes& packet) {
  port_.flush_input();
  parser_.finish();
  pending_.clear();
  tx_stats_ = parser_.stats();
  return port_.write_all(packet.data(), packet.size());
}

std::string Bus::receive(std::uint8_t id, long long deadline_us, double timeout_ms,
                         const std::string& what, Status& out) {
  std::uint8_t buf[512];
  for (;;) {
    while (!pending_.empty()) {
      Packet p = std::move(pending_.front());
      pending_.pop_front();
      if (p.id != id) continue;  // as the SDK: keep reading until the id matches
      const auto s = as_status(p);
      if (!s) continue;
      out = *s;
      return "";
    }
    const long long left = deadline_us - now_us();
    if (left <= 0) break;
    const long n = port_.read_some(buf, sizeof buf, static_cast<long>(left));
    if (n < 0) return "servo " + std::to_string(id) + ": " + what + ": " + port_.error();
    parser_.feed(buf, static_cast<std::size_t>(n), [this](const Packet& p) { pending_.push_back(p); });
  }
  parser_.finish();  // a packet still in progress is counted as truncated
  const ParserStats bad = parser_.stats() - tx_stats_;  // everything bad since this transmission
  std::string msg = "servo " + std::to_string(id) + ": no valid status packet for " + what + " within " +
                    format_ms(timeout_ms);
  if (bad.bad_total() > 0) msg += " (received " + bad.describe_bad() + ")";
  return msg;
}

std::string Bus::ping(std::uint8_t id, PingInfo& out) {
  if (auto e = send(make_ping(id)); !e.empty()) return e;
  const double t = packet_timeout_ms(14);
  Status s;
  if (auto e = receive(id, now_us() + static_cast<long long>(t * 1000), t, "Ping", s); !e.empty()) return e;
  const auto info = as_ping_info(s);
  if (!info) return "servo " + std::to_string(id) + ": Ping reply has " + std::to_string(s.data.size()) +
                    " data bytes, expected 3";
  out = *info;
  return "";
}

std::string Bus::read(std::uint8_t id, std::uint16_t address, std::uint16_t length, Status& out) {
  const std::string what = "Read " + range(address, length);
  if (auto e = send(make_read(id, address, length)); !e.empty()) return e;
  const double t = packet_timeout_ms(length + 11u);
  if (auto e = receive(id, now_us() + static_cast<long long>(t * 1000), t, what, out); !e.empty()) return e;
  if (out.error & 0x7F) return describe_refusal(id, what, out.error);
  if (out.data.size() != length) {
    return "servo " + std::to_string(id) + ": " + what + " returned " + std::to_string(out.data.size()) +
           " bytes";
  }
  return "";
}

std::string Bus::write(std::uint8_t id, std::uint16_t address, const Bytes& data) {
  const std::string what = "Write " + range(address, static_cast<std::uint16_t>(data.size()));
  if (auto e = send(make_write(id, address, data)); !e.empty()) return e;
  const double t = packet_timeout_ms(11);
  Status s;
  if (auto e = receive(id, now_us() + static_cast<long long>(t * 1000), t, what, s); !e.empty()) return e;
  if (s.error & 0x7F) return describe_refusal(id, what, s.error);
  return "";
}

std::string Bus::write_value(std::uint8_t id, Item item, std::int64_t value) {
  Bytes data;
  put_le(data, value, item.size);
  return write(id, item.address, data);
}

std::string Bus::reboot(std::uint8_t id) {
  if (auto e = send(make_reboot(id)); !e.empty()) return e;
  const double t = packet_timeout_ms(11);
  Status s;
  if (auto e = receive(id, now_us() + static_cast<long long>(t * 1000), t, "Reboot", s); !e.empty()) return e;
  if (s.error & 0x7F) return describe_refusal(id, "Reboot", s.error);
  return "";
}

std::string Bus::sync_read(std::uint16_t address, std::uint16_t length, const std::vector<std::uint8_t>& ids,
                           std::vector<Status>& out) {
  const std::string what = "Sync Read " + range(address, length);
  out.assign(ids.size(), Status{});
  if (auto e = send(make_sync_read(address, length, ids)); !e.empty()) return e;
  const double t = packet_timeout_ms((11u + length) * ids.size());
  const long long deadline = now_us() + static_cast<long long>(t * 1000);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (auto e = receive(ids[i], deadline, t, what, out[i]); !e.empty()) return e;
    if ((out[i].error & 0x7F) == 0 && out[i].data.size() != length) {
      return "servo " + std::to_string(ids[i]) + ": " + what + " returned " + std::to_string(out[i].data.size()) +
             " bytes";
    }
  }
  return "";
}

std::string Bus::sync_write(std::uint16_t address, std::uint16_t length, const std::vector<SyncWriteEntry>& entries) {
  return send(make_sync_write(address, length, entries));
}

}  // namespace imp::dynamixel
