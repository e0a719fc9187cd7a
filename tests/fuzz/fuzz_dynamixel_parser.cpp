// libFuzzer target: the Dynamixel Protocol 2.0 stream parser and the instruction decoders
// over arbitrary serial bytes, fed in chunks whose sizes come from the input too. Checks what
// must hold for any stream: every good packet re-encodes to bytes that parse back to itself,
// the parser's buffer stays within its capacity, and counters add up.
#include "imp/dynamixel/packet.hpp"
#include "imp/dynamixel/stream_parser.hpp"

#include <cstdint>
#include <cstdlib>
#include <vector>

using namespace imp::dynamixel;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  ParserOptions options;
  options.status_only = (data[0] & 1) != 0;
  const std::size_t chunk = 1 + (data[0] >> 1);  // 1..128 bytes per read()
  StreamParser parser(options);
  std::vector<Packet> packets;
  for (std::size_t at = 1; at < size; at += chunk) {
    const std::size_t n = std::min(chunk, size - at);
    parser.feed(data + at, n, [&](const Packet& p) { packets.push_back(p); });
    if (parser.buffered() > 2 * (options.max_length + 16)) std::abort();
  }
  parser.finish();
  if (parser.buffered() != 0) std::abort();
  if (parser.stats().packets != packets.size()) std::abort();
  for (const Packet& p : packets) {
    // Round trip: what the parser accepted, encoded again, parses to the same packet.
    const Bytes wire = encode(p);
    StreamParser again(options);
    std::vector<Packet> back;
    again.feed(wire.data(), wire.size(), [&](const Packet& q) { back.push_back(q); });
    if (back.size() != 1 || !(back[0] == p)) std::abort();
    // Decoders must accept or refuse any parameter bytes without reading past them.
    (void)decode_read(p.params);
    (void)decode_write(p.params);
    (void)decode_sync_read(p.params);
    (void)decode_sync_write(p.params);
    if (auto s = as_status(p)) (void)as_ping_info(*s);
  }
  (void)unstuff(Bytes(data, data + size));
  return 0;
}
