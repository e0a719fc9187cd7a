// LogGapTracker and LossWarnings (services/logger/include/imp/logger/log_gaps.hpp): the
// records of each imp/log sender lost on the way, from the gaps in its seq.
#include "imp/logger/log_gaps.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <string>

namespace imp::logger {
namespace {

using namespace std::chrono_literals;
using Pairs = std::vector<std::pair<std::string, std::uint64_t>>;

TEST(LogGapTracker, ConsecutiveSeqLoseNothing) {
  LogGapTracker t;
  for (std::uint64_t s = 1; s <= 100; ++s) {
    EXPECT_EQ(t.observe("learner-a", s), 0u);
    EXPECT_EQ(t.observe("physics-b", s), 0u);
  }
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.senders(), 2u);
  EXPECT_TRUE(t.lost_by_sender().empty());
  EXPECT_EQ(t.summary(), "lost 0 imp/log records (no gap in the seq of any of 2 senders)");
}

TEST(LogGapTracker, GapsAreCountedPerSender) {
  LogGapTracker t;
  t.observe("real", 1);
  t.observe("rogue", 1);
  EXPECT_EQ(t.observe("rogue", 5), 3u);  // 2, 3, 4 lost
  t.observe("real", 2);
  EXPECT_EQ(t.observe("rogue", 6), 0u);
  EXPECT_EQ(t.observe("rogue", 106), 99u);
  t.observe("real", 3);
  EXPECT_EQ(t.lost(), 102u);
  EXPECT_EQ(t.senders_with_losses(), 1u);
  EXPECT_EQ(t.lost_by_sender(), (Pairs{{"rogue", 102}}));
  EXPECT_EQ(t.summary(), "lost 102 imp/log record(s) of 1 sender (gaps in their seq): rogue 102");
}

TEST(LogGapTracker, FirstRecordIsTheBaselineAndASmallerSeqIsARestart) {
  LogGapTracker t;
  EXPECT_EQ(t.observe("late", 500), 0u);  // records before the logger started: not lost here
  EXPECT_EQ(t.observe("late", 501), 0u);
  EXPECT_EQ(t.observe("late", 1), 0u);    // a new process under the same id
  EXPECT_EQ(t.restarts(), 1u);
  EXPECT_EQ(t.observe("late", 3), 1u);    // its 2 was lost
  EXPECT_EQ(t.observe("late", 3), 0u);    // a repeat: not a loss either
  EXPECT_EQ(t.lost(), 1u);
}

TEST(LogGapTracker, UnnumberedRecordsAreCountedApart) {
  LogGapTracker t;
  EXPECT_EQ(t.observe("old-sender", 0), 0u);
  EXPECT_EQ(t.observe("old-sender", 0), 0u);
  EXPECT_EQ(t.unnumbered(), 2u);
  EXPECT_EQ(t.senders(), 0u);
  EXPECT_EQ(t.lost(), 0u);
}

TEST(LogGapTracker, ManyInventedIdsStayBoundedAndForgetTheQuietestFirst) {
  LogGapTracker t(4);
  t.observe("real", 1);
  t.observe("rogue-0", 1);
  EXPECT_EQ(t.observe("rogue-0", 11), 9u);
  for (int i = 1; i < 1000; ++i) {
    t.observe("rogue-" + std::to_string(i), 1);
    t.observe("real", 1 + static_cast<std::uint64_t>(i));  // real stays recent
  }
  EXPECT_EQ(t.senders(), 4u);
  EXPECT_EQ(t.forgotten(), 997u);  // 1001 senders seen, 4 kept
  EXPECT_EQ(t.lost(), 9u);         // rogue-0 forgotten, its losses kept in the total
  EXPECT_EQ(t.senders_with_losses(), 1u);
  EXPECT_EQ(t.observe("real", 1001), 0u);  // still tracked: no false gap
  EXPECT_TRUE(t.lost_by_sender().empty());
  // A forgotten sender starts afresh: its next record is a baseline, not a gap from 11.
  EXPECT_EQ(t.observe("rogue-0", 50), 0u);
  EXPECT_NE(t.summary().find("forgotten past the table's 4"), std::string::npos);
}

TEST(LogGapTracker, HostileSeqSaturatesInsteadOfWrapping) {
  LogGapTracker t;
  const auto max = std::numeric_limits<std::uint64_t>::max();
  t.observe("x", 1);
  t.observe("x", max);
  t.observe("x", 1);  // restart
  t.observe("x", max);
  EXPECT_EQ(t.lost(), max);
}

TEST(LogGapTracker, SummaryNamesMostFirstAndAtMostN) {
  LogGapTracker t;
  for (int i = 0; i < 5; ++i) {
    const std::string id = "r" + std::to_string(i);
    t.observe(id, 1);
    t.observe(id, 3 + static_cast<std::uint64_t>(i));  // r_i lost i+1
  }
  EXPECT_EQ(t.summary(2),
            "lost 15 imp/log record(s) of 5 senders (gaps in their seq): r4 5, r3 4 (and 3 more)");
}

TEST(LossWarnings, AtMostOnePerIntervalNamingTheNewLosses) {
  LogGapTracker t;
  LossWarnings w(10s, 5);
  const auto t0 = LossWarnings::Clock::time_point{} + 100s;
  EXPECT_FALSE(w.poll(t, t0));  // nothing lost
  t.observe("rogue", 1);
  t.observe("rogue", 4);
  auto line = w.poll(t, t0);
  ASSERT_TRUE(line);
  EXPECT_EQ(*line, "lost 2 imp/log record(s) of rogue 2 since the last report (gaps in their seq; "
                   "2 in total of 1 sender)");
  t.observe("rogue", 10);
  EXPECT_FALSE(w.poll(t, t0 + 9s));  // rate-limited; the losses wait
  t.observe("other", 1);
  t.observe("other", 3);
  line = w.poll(t, t0 + 10s);
  ASSERT_TRUE(line);
  EXPECT_EQ(*line, "lost 6 imp/log record(s) of rogue 5, other 1 since the last report (gaps in "
                   "their seq; 8 in total of 2 senders)");
  EXPECT_FALSE(w.poll(t, t0 + 30s));  // nothing new
}

}  // namespace
}  // namespace imp::logger
