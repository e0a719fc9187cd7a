// Parser fuzz test (bounded, runs in CI): 50 000 packets with injected bad ones, fed in random
// chunks; then random and randomly mutated streams. No crash, no hang, bounded buffer, every
// injected bad packet counted under its reason, every good packet recovered in order.
#include "fuzz_stream.hpp"

#include <gtest/gtest.h>

namespace imp::dynamixel {
namespace {

TEST(ParserFuzz, InjectedBadPacketsCountedAndEveryGoodOneRecovered) {
  const fuzz::Stream s = fuzz::make_stream(2024, 50000);
  std::mt19937 rng(99);
  StreamParser parser;
  std::size_t next = 0;
  std::size_t mismatches = 0;
  std::size_t max_buffered = 0;
  for (std::size_t off = 0; off < s.bytes.size();) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 300, s.bytes.size() - off);
    parser.feed(s.bytes.data() + off, n, [&](const Packet& p) {
      if (next >= s.good.size() || !(p == s.good[next])) ++mismatches;
      ++next;
    });
    max_buffered = std::max(max_buffered, parser.buffered());
    off += n;
  }
  parser.finish();
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(next, s.good.size());
  const ParserStats& st = parser.stats();
  EXPECT_EQ(st.packets, s.expected.packets);
  EXPECT_EQ(st.bad_crc, s.expected.bad_crc);
  EXPECT_EQ(st.bad_header, s.expected.bad_header);
  EXPECT_EQ(st.oversize, s.expected.oversize);
  EXPECT_EQ(st.bad_length, s.expected.bad_length);
  EXPECT_EQ(st.truncated, s.expected.truncated);
  EXPECT_GT(s.expected.bad_total(), 10000u);  // the test injects what it claims
  EXPECT_LE(max_buffered, 2 * (kMaxPacketLength + kHeaderSize));
}

TEST(ParserFuzz, RandomAndMutatedStreamsNeverBreakIt) {
  std::mt19937 rng(4242);
  for (int round = 0; round < 40; ++round) {
    Bytes stream;
    if (round % 2 == 0) {  // pure noise, biased towards header bytes
      stream = fuzz::payload(rng, 20000);
    } else {  // real packets with random byte flips, drops and duplicates
      const fuzz::Stream s = fuzz::make_stream(static_cast<std::uint32_t>(round), 500, 0.1);
      for (std::size_t i = 0; i < s.bytes.size(); ++i) {
        const auto k = rng() % 200;
        if (k == 0) continue;                                        // drop
        stream.push_back(k == 1 ? static_cast<std::uint8_t>(rng()) : s.bytes[i]);  // corrupt
        if (k == 2) stream.push_back(s.bytes[i]);                    // duplicate
      }
    }
    for (int status_only = 0; status_only < 2; ++status_only) {
      StreamParser parser(ParserOptions{status_only == 1, kMaxPacketLength});
      std::uint64_t out = 0;
      for (std::size_t off = 0; off < stream.size();) {
        const std::size_t n = std::min<std::size_t>(1 + rng() % 2000, stream.size() - off);
        parser.feed(stream.data() + off, n, [&](const Packet& p) {
          ++out;
          // Whatever comes out re-encodes to a packet the parser accepts again.
          const Bytes again = encode(p);
          StreamParser check;
          std::size_t ok = 0;
          check.feed(again.data(), again.size(), [&](const Packet& q) { ok += (q == p); });
          EXPECT_EQ(ok, 1u);
        });
        ASSERT_LE(parser.buffered(), 2 * (kMaxPacketLength + kHeaderSize));
        off += n;
      }
      parser.finish();
      EXPECT_EQ(parser.stats().packets, out);
      EXPECT_EQ(parser.buffered(), 0u);
      if (round % 2 == 1 && status_only == 0) {
        EXPECT_GT(out, 200u);  // a packet of ~35 bytes survives 1.5 % byte faults ~60 % of the time
        EXPECT_GT(parser.stats().bad_total(), 0u);
      }
    }
  }
}

}  // namespace
}  // namespace imp::dynamixel
