#pragma once
// A deterministic fuzzed byte stream for the parser (used by parser_fuzz_test and the parser
// benchmark): good packets with random ids and payloads rich in FF FF FD runs, and before some
// of them one bad packet of a known kind. A good packet always follows a bad one, so each bad
// packet is a separate run and the parser must count exactly the ones injected.

#include "imp/dynamixel/packet.hpp"
#include "imp/dynamixel/stream_parser.hpp"

#include <random>

namespace imp::dynamixel::fuzz {

struct Stream {
  Bytes bytes;
  std::vector<Packet> good;  // in stream order
  ParserStats expected;      // bad counts by reason; packets = good.size()
};

inline Bytes payload(std::mt19937& rng, std::size_t n) {
  Bytes b(n);
  for (auto& x : b) {
    const auto k = rng() % 10;
    x = k < 3 ? 0xFF : k < 5 ? 0xFD : k < 6 ? 0x00 : static_cast<std::uint8_t>(rng());
  }
  return b;
}

// A CRC byte that can neither be a header byte nor complete one with its neighbours.
inline std::uint8_t safe_byte(std::mt19937& rng, std::uint8_t avoid) {
  for (;;) {
    const auto b = static_cast<std::uint8_t>(rng());
    if (b != 0xFF && b != 0xFD && b != avoid) return b;
  }
}

/// `count` good packets; before each, with probability bad_fraction, one bad packet.
inline Stream make_stream(std::uint32_t seed, std::size_t count, double bad_fraction = 0.3,
                          std::size_t max_params = 60) {
  static const std::uint8_t kInstructions[] = {instruction::ping, instruction::read, instruction::write,
                                               instruction::sync_read, instruction::sync_write};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Stream s;
  s.bytes.reserve(count * (max_params / 2 + 16));
  for (std::size_t i = 0; i < count; ++i) {
    Packet p{static_cast<std::uint8_t>(rng() % 253), kInstructions[rng() % 5],
             payload(rng, rng() % (max_params + 1))};
    if (u(rng) < bad_fraction) {
      Packet q{static_cast<std::uint8_t>(rng() % 253), kInstructions[rng() % 5],
               payload(rng, 4 + rng() % (max_params + 1))};
      Bytes bad = encode(q);
      const std::size_t n = bad.size();
      switch (rng() % 5) {
        case 0:  // bad CRC
          bad[n - 2] = safe_byte(rng, bad[n - 2]);
          bad[n - 1] = safe_byte(rng, 0xFD);
          ++s.expected.bad_crc;
          break;
        case 1: {  // Reserved != 0 (0xFD would make it no header at all)
          std::uint8_t r = 0;
          while (r == 0 || r == 0xFD) r = static_cast<std::uint8_t>(rng());
          bad[3] = r;
          ++s.expected.bad_header;
          break;
        }
        case 2:  // Length > 1024
          bad[6] = static_cast<std::uint8_t>(5 + rng() % 0xE0);
          ++s.expected.oversize;
          break;
        case 3:  // Length < 3
          bad[5] = static_cast<std::uint8_t>(rng() % 3);
          bad[6] = 0;
          ++s.expected.bad_length;
          break;
        default:  // cut short by at least 4 bytes, keeping header, Length and instruction
          bad.resize(8 + rng() % (n - 11));
          ++s.expected.truncated;
          break;
      }
      s.bytes.insert(s.bytes.end(), bad.begin(), bad.end());
    }
    const Bytes wire = encode(p);
    s.bytes.insert(s.bytes.end(), wire.begin(), wire.end());
    s.good.push_back(std::move(p));
  }
  s.expected.packets = s.good.size();
  return s;
}

}  // namespace imp::dynamixel::fuzz
