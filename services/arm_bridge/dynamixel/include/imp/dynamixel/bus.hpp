#pragma once
// One Protocol 2.0 transaction at a time on a serial line: send an instruction packet, collect
// the status packets it asks for, with the SDK's timeouts (DYNAMIXEL-FACTS.md §3.5):
//   timeout_ms = byte_time_ms x bytes + 2 x latency_timer_ms + 2,  byte_time_ms = 10000 / baud
// where bytes = 11 for a plain status, data + 11 for a Read, (data + 11) x N for a Sync Read.
// Before each transmission unread input is dropped (as the SDK's clearPort) and the parser is
// reset, so a late reply of an earlier cycle cannot be taken for this one.
//
// Every call returns "" or an error naming the servo id and what was asked; control-loop
// calls never throw.

#include "imp/dynamixel/control_table.hpp"
#include "imp/dynamixel/packet.hpp"
#include "imp/dynamixel/serial_port.hpp"
#include "imp/dynamixel/stream_parser.hpp"

#include <deque>
#include <string>
#include <vector>

namespace imp::dynamixel {

class Bus {
 public:
  /// latency_timer_ms: the USB adapter's latency timer the timeouts allow for (SDK: 16 ms;
  /// 1 ms with a tuned FTDI adapter; a pty has none, but keep some margin for scheduling).
  Bus(SerialPort& port, double latency_timer_ms);

  std::string ping(std::uint8_t id, PingInfo& out);
  /// Read; `out` is the status (its data = `length` bytes). A status error is an error.
  std::string read(std::uint8_t id, std::uint16_t address, std::uint16_t length, Status& out);
  /// Write and wait for its status (Status Return Level 2). A status error is an error.
  std::string write(std::uint8_t id, std::uint16_t address, const Bytes& data);
  std::string write_value(std::uint8_t id, Item item, std::int64_t value);
  /// Reboot and wait for its status.
  std::string reboot(std::uint8_t id);
  /// One Sync Read; out[i] is the status of ids[i]. Status errors are NOT errors here (the
  /// caller looks at each error byte); a missing or corrupt reply is.
  std::string sync_read(std::uint16_t address, std::uint16_t length,
                        const std::vector<std::uint8_t>& ids, std::vector<Status>& out);
  /// One Sync Write (no reply).
  std::string sync_write(std::uint16_t address, std::uint16_t length,
                         const std::vector<SyncWriteEntry>& entries);

  double packet_timeout_ms(std::size_t bytes) const;
  const ParserStats& parser_stats() const { return parser_.stats(); }
  SerialPort& port() { return port_; }

 private:
  std::string send(const Bytes& packet);
  /// Waits until `deadline_us` (steady clock) for a status packet from `id`; others are dropped.
  std::string receive(std::uint8_t id, long long deadline_us, double timeout_ms,
                      const std::string& what, Status& out);

  SerialPort& port_;
  double latency_timer_ms_;
  StreamParser parser_;
  std::deque<Packet> pending_;
  ParserStats tx_stats_;  // parser counts at the last transmission
};

/// "servo 3: Write 11 (1 byte) refused: Access Error".
std::string describe_refusal(std::uint8_t id, const std::string& what, std::uint8_t error_byte);

}  // namespace imp::dynamixel
