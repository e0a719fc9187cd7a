// imp-link-emulator's logic without sockets (tools/netns/link_emulation.hpp): the delay line
// (release times, order, the limit), the loss (its rate, determinism per seed, per direction)
// and the command line (values, errors naming the option).
#include "link_emulation.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace imp::netns {
namespace {

constexpr std::int64_t kMs = 1000000;

std::vector<std::uint8_t> bytes(std::uint8_t tag, std::size_t n = 60) {
  return std::vector<std::uint8_t>(n, tag);
}

TEST(DelayLine, ReleasesEachFrameAtArrivalPlusDelayInOrder) {
  DelayLine line(20 * kMs, 0, 100, 1, 1);
  EXPECT_FALSE(line.next_release_ns().has_value());
  EXPECT_FALSE(line.due(0));
  auto f1 = bytes(1), f2 = bytes(2, 1514), f3 = bytes(3, 65535);
  EXPECT_EQ(line.offer(1000, f1.data(), f1.size()), Verdict::queued);
  EXPECT_EQ(line.offer(5 * kMs, f2.data(), f2.size()), Verdict::queued);
  EXPECT_EQ(line.offer(5 * kMs, f3.data(), f3.size()), Verdict::queued);
  ASSERT_EQ(line.next_release_ns(), 1000 + 20 * kMs);
  EXPECT_FALSE(line.due(1000 + 20 * kMs - 1));  // held for the whole delay
  EXPECT_TRUE(line.due(1000 + 20 * kMs));
  EXPECT_EQ(line.front().bytes, f1);
  line.pop(true);
  EXPECT_EQ(line.next_release_ns(), 25 * kMs);
  EXPECT_FALSE(line.due(25 * kMs - 1));
  EXPECT_EQ(line.front().bytes, f2);
  line.pop(true);
  EXPECT_TRUE(line.due(25 * kMs));  // same arrival, same release, still in order
  EXPECT_EQ(line.front().bytes.size(), 65535u);
  line.pop(false);  // a send that failed is not forwarded
  EXPECT_EQ(line.size(), 0u);
  EXPECT_EQ(line.counters().forwarded, 2u);
  EXPECT_EQ(line.counters().received, 3u);
}

TEST(DelayLine, ZeroDelayIsDueAtOnce) {
  DelayLine line(0, 0, 10, 1, 1);
  auto f = bytes(7);
  line.offer(42, f.data(), f.size());
  EXPECT_TRUE(line.due(42));
}

TEST(DelayLine, DropsOverTheLimitAndCountsThem) {
  DelayLine line(10 * kMs, 0, 3, 1, 1);
  auto f = bytes(9);
  for (int i = 0; i < 5; ++i) line.offer(i, f.data(), f.size());
  EXPECT_EQ(line.size(), 3u);
  EXPECT_EQ(line.counters().dropped_limit, 2u);
  line.pop(true);  // room again
  EXPECT_EQ(line.offer(10, f.data(), f.size()), Verdict::queued);
  EXPECT_EQ(line.counters().dropped_limit, 2u);
}

TEST(DelayLine, LossRateMatchesThePercentage) {
  for (double pct : {2.0, 10.0, 50.0}) {
    DelayLine line(0, pct, 1000000, 1, 1);
    auto f = bytes(1);
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      if (line.offer(i, f.data(), f.size()) == Verdict::queued) line.pop(true);
    }
    const double measured = 100.0 * static_cast<double>(line.counters().dropped_loss) / n;
    EXPECT_NEAR(measured, pct, 0.25) << pct;  // > 5 standard deviations at 50 %
    EXPECT_EQ(line.counters().forwarded + line.counters().dropped_loss,
              static_cast<std::uint64_t>(n));
  }
}

TEST(DelayLine, NoLossAndTotalLoss) {
  DelayLine none(0, 0, 1000000, 3, 1), all(0, 100, 1000000, 3, 1);
  auto f = bytes(1);
  for (int i = 0; i < 10000; ++i) {
    EXPECT_EQ(none.offer(i, f.data(), f.size()), Verdict::queued);
    EXPECT_EQ(all.offer(i, f.data(), f.size()), Verdict::dropped_loss);
  }
}

TEST(DelayLine, LossIsDecidedBeforeTheLimit) {
  DelayLine line(kMs, 100, 0 + 1, 1, 1);
  auto f = bytes(1);
  for (int i = 0; i < 10; ++i) line.offer(i, f.data(), f.size());
  EXPECT_EQ(line.counters().dropped_loss, 10u);
  EXPECT_EQ(line.counters().dropped_limit, 0u);
}

std::vector<Verdict> verdicts(std::uint64_t seed, std::uint64_t stream) {
  DelayLine line(0, 30, 1000000, seed, stream);
  auto f = bytes(1);
  std::vector<Verdict> v;
  for (int i = 0; i < 500; ++i) v.push_back(line.offer(i, f.data(), f.size()));
  return v;
}

TEST(DelayLine, LossIsDeterministicPerSeedAndDirection) {
  EXPECT_EQ(verdicts(1, 1), verdicts(1, 1));
  EXPECT_NE(verdicts(1, 1), verdicts(2, 1));
  EXPECT_NE(verdicts(1, 1), verdicts(1, 2));  // the two directions lose different frames
  EXPECT_NE(verdicts(0, 1), verdicts(0, 2));  // seed 0 works too
}

TEST(Rng, UniformIsInUnitInterval) {
  Rng r(0);
  double lo = 1, hi = 0, sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_LT(lo, 0.001);
  EXPECT_GT(hi, 0.999);
  EXPECT_NEAR(sum / 100000, 0.5, 0.01);
}

TEST(Counters, OneLineWithEveryCounter) {
  DelayLine line(kMs, 100, 1, 1, 1);
  auto f = bytes(1);
  line.offer(0, f.data(), f.size());
  EXPECT_EQ(format_counters("h2->e2", line),
            "h2->e2 forwarded=0 dropped-loss=1 dropped-limit=0 dropped-socket=0 send-errors=0 "
            "too-big=0 queued=0");
}

EmulatorOptions parse(std::vector<std::string> args) { return parse_options(args); }

std::string error_of(std::vector<std::string> args) {
  try {
    parse_options(args);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

TEST(Options, Values) {
  auto o = parse({"--a", "h2", "--b", "e2", "--delay-ms", "20", "--loss", "2"});
  EXPECT_EQ(o.a, "h2");
  EXPECT_EQ(o.b, "e2");
  EXPECT_EQ(o.delay_ns, 20 * kMs);
  EXPECT_DOUBLE_EQ(o.loss_pct, 2);
  EXPECT_EQ(o.seed, 1u);
  EXPECT_EQ(o.limit, 10000u);
  EXPECT_DOUBLE_EQ(o.max_seconds, 3600);
  EXPECT_FALSE(o.help);
  o = parse({"--a=x", "--b=y", "--delay-ms=0.5", "--loss=0", "--seed", "18446744073709551615",
             "--limit", "5", "--max-seconds", "2.5"});
  EXPECT_EQ(o.delay_ns, kMs / 2);
  EXPECT_EQ(o.seed, 18446744073709551615ULL);
  EXPECT_EQ(o.limit, 5u);
  EXPECT_DOUBLE_EQ(o.max_seconds, 2.5);
  EXPECT_TRUE(parse({"--help"}).help);
  EXPECT_TRUE(parse({"--a", "x", "-h"}).help);
}

TEST(Options, ErrorsNameTheOption) {
  const std::vector<std::string> base = {"--a",        "h2", "--b",    "e2",
                                         "--delay-ms", "20", "--loss", "2"};
  auto with = [&](std::vector<std::string> extra) {
    auto v = base;
    v.insert(v.end(), extra.begin(), extra.end());
    return error_of(v);
  };
  EXPECT_EQ(error_of(base), "");
  EXPECT_NE(with({"--delay-ms", "-1"}).find("--delay-ms"), std::string::npos);
  EXPECT_NE(with({"--delay-ms", "abc"}).find("'abc'"), std::string::npos);
  EXPECT_NE(with({"--delay-ms", "700000"}).find("--delay-ms"), std::string::npos);
  EXPECT_NE(with({"--loss", "101"}).find("--loss"), std::string::npos);
  EXPECT_NE(with({"--loss", "nan"}).find("--loss"), std::string::npos);
  EXPECT_NE(with({"--seed", "-3"}).find("--seed"), std::string::npos);
  EXPECT_NE(with({"--seed", "18446744073709551616"}).find("--seed"), std::string::npos);
  EXPECT_NE(with({"--limit", "0"}).find("--limit"), std::string::npos);
  EXPECT_NE(with({"--limit", "1.5"}).find("--limit"), std::string::npos);
  EXPECT_NE(with({"--max-seconds", "0"}).find("--max-seconds"), std::string::npos);
  EXPECT_NE(with({"--max-seconds"}).find("--max-seconds: missing value"), std::string::npos);
  EXPECT_NE(with({"--bogus", "1"}).find("'--bogus'"), std::string::npos);
  EXPECT_NE(with({"--help=1"}).find("--help"), std::string::npos);
  EXPECT_NE(error_of({"--b", "e2", "--delay-ms", "1", "--loss", "0"}).find("--a"),
            std::string::npos);
  EXPECT_NE(error_of({"--a", "e2", "--delay-ms", "1", "--loss", "0"}).find("--b"),
            std::string::npos);
  EXPECT_NE(error_of({"--a", "x", "--b", "y", "--loss", "0"}).find("--delay-ms"),
            std::string::npos);
  EXPECT_NE(error_of({"--a", "x", "--b", "y", "--delay-ms", "1"}).find("--loss"),
            std::string::npos);
  EXPECT_NE(error_of({"--a", "x", "--b", "x", "--delay-ms", "1", "--loss", "0"}).find("--b"),
            std::string::npos);
  EXPECT_NE(error_of({"--a", "name-longer-than-15", "--b", "y", "--delay-ms", "1", "--loss", "0"})
                .find("--a"),
            std::string::npos);
  EXPECT_NE(error_of({"--a", "", "--b", "y", "--delay-ms", "1", "--loss", "0"}).find("--a"),
            std::string::npos);
}

}  // namespace
}  // namespace imp::netns
