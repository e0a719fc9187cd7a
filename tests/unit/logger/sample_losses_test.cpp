// SampleLosses (services/logger/include/imp/logger/sample_losses.hpp): the samples a recording
// misses because their writers dropped them before the logger got them, warned about at most
// once per interval and summed up at the end.
#include "imp/logger/sample_losses.hpp"

#include <gtest/gtest.h>

namespace imp::logger {
namespace {

using namespace std::chrono_literals;
using Clock = SampleLosses::Clock;

TEST(SampleLosses, NoLossNoWarningAndASummaryThatSaysSo) {
  SampleLosses s;
  const TopicLosses none{{"imp/log", 0}, {"imp/episode/request", 0}};
  EXPECT_FALSE(s.poll(none, Clock::now()));
  EXPECT_EQ(SampleLosses::summary(none), "no sample of any topic lost on the way");
}

TEST(SampleLosses, NewLossesAreWarnedAtMostOncePerIntervalAndNamedByTopic) {
  SampleLosses s(10s);
  const auto t0 = Clock::now();
  TopicLosses totals{{"imp/log", 0}, {"imp/episode/request", 6}, {"imp/episode/result", 0}};
  const auto first = s.poll(totals, t0);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->rfind("6 sample(s) lost since the last report", 0), 0u) << *first;
  EXPECT_NE(first->find("in total imp/episode/request 6"), std::string::npos) << *first;
  EXPECT_EQ(first->find("imp/log"), std::string::npos) << "topics without losses are not named";
  EXPECT_FALSE(s.poll(totals, t0 + 1s)) << "nothing new";
  totals[2].second = 3;
  EXPECT_FALSE(s.poll(totals, t0 + 5s)) << "new, but within the interval";
  const auto second = s.poll(totals, t0 + 10s);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->rfind("3 sample(s) lost", 0), 0u) << *second;
  EXPECT_NE(second->find("imp/episode/request 6, imp/episode/result 3"), std::string::npos)
      << *second;
  EXPECT_EQ(SampleLosses::summary(totals),
            "9 sample(s) lost on the way, never recorded: imp/episode/request 6, "
            "imp/episode/result 3");
}

}  // namespace
}  // namespace imp::logger
