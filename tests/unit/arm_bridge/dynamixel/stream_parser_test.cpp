// The stream parser's rules one by one: each kind of bad packet is counted under its reason,
// the good packet after it is still found, and the buffer stays bounded.
#include "imp/dynamixel/packet.hpp"
#include "imp/dynamixel/stream_parser.hpp"

#include <gtest/gtest.h>

namespace imp::dynamixel {
namespace {

struct Parsed {
  std::vector<Packet> packets;
  ParserStats stats;
};

Parsed run(const Bytes& stream, ParserOptions options = {}, bool finish = true) {
  StreamParser parser(options);
  Parsed r;
  parser.feed(stream.data(), stream.size(), [&](const Packet& p) { r.packets.push_back(p); });
  if (finish) parser.finish();
  r.stats = parser.stats();
  return r;
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

const Bytes kGood = make_write(1, 116, {0x00, 0x08, 0, 0});
const Bytes kGood2 = make_read(2, 132, 4);

TEST(StreamParser, BadCrcIsCountedAndTheNextPacketFound) {
  Bytes bad = kGood;
  bad[9] ^= 0x40;
  const Parsed r = run(cat({bad, kGood2}));
  EXPECT_EQ(r.stats.bad_crc, 1u);
  EXPECT_EQ(r.stats.bad_total(), 1u);
  ASSERT_EQ(r.packets.size(), 1u);
  EXPECT_EQ(r.packets[0].id, 2);
}

TEST(StreamParser, ReservedNotZeroIsABadHeader) {
  Bytes bad = kGood;
  bad[3] = 0x01;
  const Parsed r = run(cat({bad, kGood2}));
  EXPECT_EQ(r.stats.bad_header, 1u);
  EXPECT_EQ(r.stats.bad_total(), 1u);
  ASSERT_EQ(r.packets.size(), 1u);
}

TEST(StreamParser, StatusOnlyRefusesInstructionPackets) {
  const Parsed r = run(cat({kGood, make_status(1, 0)}), ParserOptions{true, kMaxPacketLength});
  EXPECT_EQ(r.stats.bad_header, 1u);
  ASSERT_EQ(r.packets.size(), 1u);
  EXPECT_EQ(r.packets[0].instruction, instruction::status);
}

TEST(StreamParser, LengthTooLargeIsOversizeAndTooSmallIsBadLength) {
  Bytes big = kGood;
  big[5] = 0x01;
  big[6] = 0x04;  // 1025 > 1024
  Parsed r = run(cat({big, kGood2}));
  EXPECT_EQ(r.stats.oversize, 1u);
  ASSERT_EQ(r.packets.size(), 1u);
  Bytes small = kGood;
  small[5] = 0x02;
  small[6] = 0x00;
  r = run(cat({small, kGood2}));
  EXPECT_EQ(r.stats.bad_length, 1u);
  ASSERT_EQ(r.packets.size(), 1u);
  // A lower limit is honoured too.
  r = run(kGood2, ParserOptions{false, 6});
  EXPECT_EQ(r.stats.oversize, 1u);
}

TEST(StreamParser, CutShortPacketIsTruncatedAndTheNextOneIsNotDelayed) {
  const Bytes cut(kGood.begin(), kGood.begin() + 9);
  StreamParser parser;
  std::vector<Packet> got;
  const Bytes stream = cat({cut, kGood2});
  parser.feed(stream.data(), stream.size(), [&](const Packet& p) { got.push_back(p); });
  // The good packet comes out at once, without waiting for the cut one's Length of bytes.
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 2);
  EXPECT_EQ(parser.stats().truncated, 1u);
  EXPECT_EQ(parser.buffered(), 0u);
}

TEST(StreamParser, StreamEndingInsideAPacketIsTruncated) {
  const Bytes cut(kGood.begin(), kGood.end() - 3);
  const Parsed r = run(cat({kGood2, cut}));
  EXPECT_EQ(r.packets.size(), 1u);
  EXPECT_EQ(r.stats.truncated, 1u);
}

TEST(StreamParser, NoiseIsSkippedAndCountedAsBytesNotPackets) {
  const Bytes noise{0x00, 0x12, 0xFF, 0xFD, 0xFF, 0x00};
  const Parsed r = run(cat({noise, kGood, noise, kGood2}));
  EXPECT_EQ(r.packets.size(), 2u);
  EXPECT_EQ(r.stats.bad_total(), 0u);
  EXPECT_EQ(r.stats.noise_bytes, 2 * noise.size());
}

TEST(StreamParser, ByteByByteFeedGivesTheSamePackets) {
  const Bytes stream = cat({kGood, kGood2, make_write(3, 116, {0xFF, 0xFF, 0xFD, 0x00})});
  StreamParser parser;
  std::vector<Packet> got;
  for (std::uint8_t b : stream) parser.feed(&b, 1, [&](const Packet& p) { got.push_back(p); });
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[2].params, (Bytes{0x74, 0, 0xFF, 0xFF, 0xFD, 0x00}));
}

TEST(StreamParser, BufferStaysBoundedUnderAFloodOfHeaders) {
  // A header promising a maximal packet, then a long run of FF: the parser must neither grow
  // nor stall forever; the good packet at the end still comes out.
  Bytes flood{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x00, 0x04, 0x03};
  flood.resize(100000, 0xAB);
  const Bytes stream = cat({flood, kGood2});
  StreamParser parser;
  std::vector<Packet> got;
  std::size_t max_buffered = 0;
  for (std::size_t off = 0; off < stream.size(); off += 4096) {
    const std::size_t n = std::min<std::size_t>(4096, stream.size() - off);
    parser.feed(stream.data() + off, n, [&](const Packet& p) { got.push_back(p); });
    max_buffered = std::max(max_buffered, parser.buffered());
  }
  EXPECT_LE(max_buffered, 2 * (kMaxPacketLength + kHeaderSize));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(parser.stats().bad_crc, 1u);
}

TEST(StreamParser, DescribeBadNamesTheReasons) {
  ParserStats s;
  EXPECT_EQ(s.describe_bad(), "no bad packets");
  s.bad_crc = 1;
  s.truncated = 2;
  EXPECT_EQ(s.describe_bad(), "3 bad packets (bad CRC 1, truncated 2)");
}

}  // namespace
}  // namespace imp::dynamixel
