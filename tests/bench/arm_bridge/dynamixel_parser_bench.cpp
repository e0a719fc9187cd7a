// Stream parser throughput on >= 1 million fuzzed packets (30 % preceded by a bad one), fed in
// random chunks, against a bare CRC-16 pass over the same bytes (the least any parser must do).
// Prints the counts by reason next to what was injected. Usage: dynamixel_parser_bench [packets]
#include "fuzz_stream.hpp"

#include "imp/dynamixel/crc16.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace imp::dynamixel;

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--help") {
    std::printf("usage: dynamixel_parser_bench [PACKETS]  (default 1000000)\n");
    return 0;
  }
  const std::size_t count = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1000000;
  if (count == 0) {
    std::fprintf(stderr, "dynamixel_parser_bench: PACKETS must be a positive integer\n");
    return 2;
  }
  const fuzz::Stream s = fuzz::make_stream(1, count);
  std::mt19937 rng(5);
  std::vector<std::size_t> chunks;
  for (std::size_t off = 0; off < s.bytes.size();) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 512, s.bytes.size() - off);
    chunks.push_back(n);
    off += n;
  }
  using Clock = std::chrono::steady_clock;
  // Bare CRC over the stream, chunk by chunk.
  auto t0 = Clock::now();
  std::uint16_t crc = 0;
  std::size_t off = 0;
  for (std::size_t n : chunks) {
    crc = crc16(s.bytes.data() + off, n, crc);
    off += n;
  }
  const double crc_s = std::chrono::duration<double>(Clock::now() - t0).count();
  // The parser.
  StreamParser parser;
  std::size_t mismatches = 0, next = 0;
  t0 = Clock::now();
  off = 0;
  for (std::size_t n : chunks) {
    parser.feed(s.bytes.data() + off, n, [&](const Packet& p) {
      if (next >= s.good.size() || !(p == s.good[next])) ++mismatches;
      ++next;
    });
    off += n;
  }
  parser.finish();
  const double parse_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const ParserStats& st = parser.stats();
  const double mb = static_cast<double>(s.bytes.size()) / 1e6;
  std::printf("stream: %zu good packets, %llu bad injected, %.1f MB (crc %04x)\n", s.good.size(),
              static_cast<unsigned long long>(s.expected.bad_total()), mb, crc);
  std::printf("%-14s %12s %12s\n", "reason", "injected", "counted");
  auto row = [](const char* name, std::uint64_t a, std::uint64_t b) {
    std::printf("%-14s %12llu %12llu%s\n", name, static_cast<unsigned long long>(a), static_cast<unsigned long long>(b),
                a == b ? "" : "   MISMATCH");
  };
  row("good", s.expected.packets, st.packets);
  row("bad CRC", s.expected.bad_crc, st.bad_crc);
  row("bad header", s.expected.bad_header, st.bad_header);
  row("oversize", s.expected.oversize, st.oversize);
  row("bad length", s.expected.bad_length, st.bad_length);
  row("truncated", s.expected.truncated, st.truncated);
  std::printf("packets handed out that were not the next good one: %zu\n", mismatches);
  std::printf("(a bad packet whose bytes happen to pass CRC-16 is accepted: about 1 in 65536 of those that\n"
              " reach the CRC check; such a packet then stands in for the good one after it)\n\n");
  const double packets = static_cast<double>(s.good.size() + s.expected.bad_total());
  std::printf("%-22s %10s %12s %10s\n", "", "MB/s", "Mpackets/s", "ratio");
  std::printf("%-22s %10.1f %12.2f %10.2f\n", "bare CRC-16 pass", mb / crc_s, packets / crc_s / 1e6, 1.0);
  std::printf("%-22s %10.1f %12.2f %10.2f\n", "StreamParser", mb / parse_s, packets / parse_s / 1e6, parse_s / crc_s);
  std::printf("(ratio: time relative to the CRC pass; one 1 Mbps bus carries 0.1 MB/s)\n");
  // CRC-16 collisions aside (expected ~ bad / 65536), every count must match.
  const std::uint64_t tolerated = 1 + s.expected.bad_total() / 10000;
  return mismatches <= tolerated && s.expected.bad_total() - st.bad_total() <= tolerated ? 0 : 1;
}
