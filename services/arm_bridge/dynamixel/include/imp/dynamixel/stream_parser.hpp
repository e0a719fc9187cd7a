#pragma once
// Incremental Protocol 2.0 stream parser: feed it bytes in any chunks, it hands back every
// complete, CRC-checked, unstuffed packet and counts what was not one. Never throws, never
// waits for more than one packet's worth of bytes, holds at most 2 x (kMaxPacketLength + 7)
// bytes however much is fed.
//
// Receive hygiene as in the SDK (DYNAMIXEL-FACTS.md §1.4, §8): a header is FF FF FD not
// followed by FD; Reserved must be 00; Length within [min, max]; the CRC is checked over the
// bytes as received, before unstuffing. A rejected candidate drops one byte and the scan
// resumes, so a real packet is never swallowed by a bad one.
//
// Counting: a run of bytes between two good packets that held one or more rejected candidates
// counts as ONE bad packet, under the reason of its first rejection (rescanning the inside of a
// bad packet finds more false candidates; they are not new packets). Bytes skipped without any
// candidate are counted separately as noise.

#include "imp/dynamixel/packet.hpp"

#include <cstdint>
#include <functional>

namespace imp::dynamixel {

enum class BadPacket {
  bad_crc,     ///< the CRC does not match
  bad_length,  ///< Length below the smallest packet (3, or 4 for status packets)
  bad_header,  ///< Reserved != 0, an ID of 0xFD/0xFF, or (status_only) an instruction != 0x55
  oversize,    ///< Length above max_length
  truncated,   ///< cut short: a new header began inside it, or the stream ended/reset inside it
};
const char* to_string(BadPacket reason);

struct ParserStats {
  std::uint64_t packets = 0;        ///< good packets handed out
  std::uint64_t bad_crc = 0;
  std::uint64_t bad_length = 0;
  std::uint64_t bad_header = 0;
  std::uint64_t oversize = 0;
  std::uint64_t truncated = 0;
  std::uint64_t noise_bytes = 0;    ///< bytes dropped while looking for a header
  std::uint64_t bad_total() const { return bad_crc + bad_length + bad_header + oversize + truncated; }
  /// "2 bad packets (bad CRC 1, truncated 1)" or "no bad packets".
  std::string describe_bad() const;
};
/// b - a, field by field (what happened between two snapshots).
ParserStats operator-(const ParserStats& b, const ParserStats& a);

struct ParserOptions {
  bool status_only = false;                 ///< a host: accept only status packets (0x55)
  std::size_t max_length = kMaxPacketLength;  ///< largest accepted Length field
};

class StreamParser {
 public:
  using Sink = std::function<void(const Packet&)>;
  explicit StreamParser(ParserOptions options = {});

  /// Consumes all n bytes; calls sink once per good packet, in stream order.
  void feed(const std::uint8_t* data, std::size_t n, const Sink& sink);
  /// The stream ended (or the host gave up waiting): a packet in progress is truncated.
  /// Leaves the parser empty, ready for a new stream.
  void finish();
  const ParserStats& stats() const { return stats_; }
  std::size_t buffered() const { return size_ - start_; }

 private:
  void parse(const Sink& sink);
  void reject(BadPacket reason, std::size_t drop);
  void drop(std::size_t n);

  ParserOptions options_;
  ParserStats stats_;
  std::vector<std::uint8_t> buf_;  // fixed capacity; live bytes are [start_, size_)
  std::size_t start_ = 0;
  std::size_t size_ = 0;
  std::size_t scanned_ = 0;        // candidate offsets below this were checked for a header
  bool in_bad_run_ = false;        // a rejection since the last good packet (counted once)
};

}  // namespace imp::dynamixel
