// OrderedIds (the dispatcher's per-worker and delivered id sets) against std::set: the same
// answers and the same order under the learner's pattern (ids mostly rising, leaving mostly
// oldest first) and under a random one.
#include "imp/learner/ordered_ids.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <set>
#include <vector>

namespace {

using imp::learn::OrderedIds;

void expect_same(const OrderedIds& ids, const std::set<std::uint64_t>& want) {
  ASSERT_EQ(ids.size(), want.size());
  EXPECT_EQ(ids.empty(), want.empty());
  EXPECT_EQ(std::vector<std::uint64_t>(ids.begin(), ids.end()),
            std::vector<std::uint64_t>(want.begin(), want.end()));
  EXPECT_EQ(std::vector<std::uint64_t>(ids.rbegin(), ids.rend()),
            std::vector<std::uint64_t>(want.rbegin(), want.rend()));
  if (!want.empty()) EXPECT_EQ(ids.front(), *want.begin());
}

TEST(OrderedIds, AnswersAsAStdSetUnderRandomInsertsAndErases) {
  std::mt19937_64 rng(7);
  OrderedIds ids;
  std::set<std::uint64_t> want;
  for (int step = 0; step < 20000; ++step) {
    const std::uint64_t id = rng() % 300;  // small range: duplicates and misses are common
    switch (rng() % 4) {
      case 0:
      case 1:
        EXPECT_EQ(ids.insert(id), want.insert(id).second) << "insert " << id;
        break;
      case 2:
        EXPECT_EQ(ids.erase(id), want.erase(id) == 1) << "erase " << id;
        break;
      case 3:
        EXPECT_EQ(ids.count(id), want.count(id)) << "count " << id;
        if (!want.empty()) {
          EXPECT_EQ(ids.front(), *want.begin());
          ids.pop_front();
          want.erase(want.begin());
        }
        break;
    }
    if (step % 997 == 0) expect_same(ids, want);
  }
  expect_same(ids, want);
}

TEST(OrderedIds, KeepsOrderWhenIdsComeBackOutOfOrderAsRequeuedCandidatesDo) {
  OrderedIds ids;
  std::set<std::uint64_t> want;
  // Rising asks, then an older candidate sent again (lower id in the middle), then results
  // in a different order than sent.
  for (std::uint64_t id : {10, 11, 12, 13, 14, 20, 21}) {
    EXPECT_TRUE(ids.insert(id));
    want.insert(id);
  }
  EXPECT_TRUE(ids.insert(5));
  want.insert(5);
  EXPECT_TRUE(ids.insert(15));
  want.insert(15);
  EXPECT_FALSE(ids.insert(12));
  expect_same(ids, want);
  for (std::uint64_t id : {12, 5, 21, 10}) {
    EXPECT_TRUE(ids.erase(id));
    want.erase(id);
    expect_same(ids, want);
  }
  EXPECT_FALSE(ids.erase(12));
  EXPECT_FALSE(ids.erase(99));
  EXPECT_EQ(ids.count(13), 1u);
  EXPECT_EQ(ids.count(12), 0u);
  OrderedIds copy = ids;  // the dispatcher copies a worker's ids before requeueing them
  ids.erase(13);
  EXPECT_EQ(copy.count(13), 1u);
  EXPECT_EQ(ids.count(13), 0u);
}

}  // namespace
