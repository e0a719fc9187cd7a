// Byte stuffing (DYNAMIXEL-FACTS.md §1.4): round trips of random payloads rich in FF FF FD runs,
// through the whole encoder and the parser.
#include "imp/dynamixel/packet.hpp"
#include "imp/dynamixel/stream_parser.hpp"

#include <gtest/gtest.h>

#include <random>

namespace imp::dynamixel {
namespace {

// Random bytes drawn mostly from {FF, FD, 00} so that FF FF FD (and FF FF FD FD) runs are common.
Bytes nasty_payload(std::mt19937& rng, std::size_t n) {
  std::uniform_int_distribution<int> pick(0, 9);
  std::uniform_int_distribution<int> any(0, 255);
  Bytes b(n);
  for (auto& x : b) {
    const int k = pick(rng);
    x = k < 4 ? 0xFF : k < 7 ? 0xFD : k < 8 ? 0x00 : static_cast<std::uint8_t>(any(rng));
  }
  return b;
}

bool has_unstuffed_header(const Bytes& field) {
  for (std::size_t i = 0; i + 2 < field.size(); ++i) {
    if (field[i] == 0xFF && field[i + 1] == 0xFF && field[i + 2] == 0xFD &&
        (i + 3 >= field.size() || field[i + 3] != 0xFD)) {
      return true;
    }
  }
  return false;
}

TEST(Stuffing, KnownCases) {
  EXPECT_EQ(stuff({0xFF, 0xFF, 0xFD}), (Bytes{0xFF, 0xFF, 0xFD, 0xFD}));
  EXPECT_EQ(stuff({0xFF, 0xFF, 0xFF, 0xFD}), (Bytes{0xFF, 0xFF, 0xFF, 0xFD, 0xFD}));
  EXPECT_EQ(stuff({0xFF, 0xFF, 0xFD, 0xFD}), (Bytes{0xFF, 0xFF, 0xFD, 0xFD, 0xFD}));
  EXPECT_EQ(stuff({0xFF, 0xFF, 0xFD, 0xFF, 0xFF, 0xFD}), (Bytes{0xFF, 0xFF, 0xFD, 0xFD, 0xFF, 0xFF, 0xFD, 0xFD}));
  EXPECT_EQ(stuff({0xFF, 0xFD, 0xFF, 0xFD}), (Bytes{0xFF, 0xFD, 0xFF, 0xFD}));
  EXPECT_EQ(unstuff({0xFF, 0xFF, 0xFD, 0xFD, 0xFD}), (Bytes{0xFF, 0xFF, 0xFD, 0xFD}));
}

TEST(Stuffing, RandomRoundTripsKeepNoHeaderInsideTheField) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 5000; ++trial) {
    const Bytes raw = nasty_payload(rng, static_cast<std::size_t>(trial % 64));
    const Bytes s = stuff(raw);
    ASSERT_EQ(unstuff(s), raw) << "trial " << trial;
    // After stuffing, no FF FF FD inside the field may be taken for a header.
    Bytes field{instruction::write};
    field.insert(field.end(), s.begin(), s.end());
    ASSERT_FALSE(has_unstuffed_header(field)) << "trial " << trial;
  }
}

TEST(Stuffing, WholePacketsRoundTripThroughTheParser) {
  std::mt19937 rng(777);
  StreamParser parser;
  std::vector<Packet> sent, got;
  Bytes stream;
  for (int i = 0; i < 3000; ++i) {
    Packet p{static_cast<std::uint8_t>(rng() % 253), instruction::write,
             nasty_payload(rng, 1 + rng() % 80)};
    const Bytes wire = encode(p);
    // Length counts the inserted bytes: the whole packet is Length + 7.
    ASSERT_EQ(wire.size(), static_cast<std::size_t>(get_u16(wire.data() + 5)) + 7);
    stream.insert(stream.end(), wire.begin(), wire.end());
    sent.push_back(p);
  }
  // Feed in odd-sized chunks so packets straddle feed() calls.
  for (std::size_t off = 0; off < stream.size();) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 97, stream.size() - off);
    parser.feed(stream.data() + off, n, [&](const Packet& p) { got.push_back(p); });
    off += n;
  }
  EXPECT_EQ(parser.stats().bad_total(), 0u);
  EXPECT_EQ(parser.stats().noise_bytes, 0u);
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) ASSERT_EQ(got[i], sent[i]) << i;
}

}  // namespace
}  // namespace imp::dynamixel
