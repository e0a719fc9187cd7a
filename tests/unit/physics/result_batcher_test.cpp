// The worker's result batching (imp/physics/result_batcher.hpp): a request's answers leave
// together when its last one is given, answers held too long leave without the rest, and
// what a stopped or restarted learner was owed is handed out, not kept.
#include "imp/physics/result_batcher.hpp"

#include <gtest/gtest.h>

namespace imp::physics {
namespace {

using namespace std::chrono_literals;
using Clock = ResultBatcher::Clock;

WorkResult answer(const std::string& learner, std::uint64_t batch, std::uint64_t candidate,
                  const std::string& source = "src") {
  WorkResult r;
  r.source = source;
  r.learner_id = learner;
  r.incarnation = 1;
  r.batch = batch;
  r.candidate = candidate;
  return r;
}

std::vector<std::uint64_t> candidates(const ResultGroup& g) {
  std::vector<std::uint64_t> ids;
  for (const auto& r : g.results) ids.push_back(r.candidate);
  return ids;
}

TEST(ResultBatcher, ARequestsAnswersLeaveTogetherWhenTheLastIsGiven) {
  ResultBatcher b;
  const auto t = Clock::now();
  b.expect("src", "L", 1, 7, 3);
  EXPECT_TRUE(b.add(answer("L", 7, 10), false, t).empty());
  EXPECT_TRUE(b.add(answer("L", 7, 12), false, t).empty());
  const auto out = b.add(answer("L", 7, 11), false, t);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].learner_id, "L");
  EXPECT_EQ(out[0].incarnation, 1u);
  EXPECT_EQ(out[0].batch, 7u);
  EXPECT_EQ(candidates(out[0]), (std::vector<std::uint64_t>{10, 12, 11}));  // as given
  EXPECT_EQ(b.open_requests(), 0u);
}

TEST(ResultBatcher, AnAnswerNobodyExpectedLeavesAtOnce) {
  ResultBatcher b;
  const auto out = b.add(answer("L", 3, 1));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(candidates(out[0]), (std::vector<std::uint64_t>{1}));
}

TEST(ResultBatcher, AnswersHeldPastTheLimitLeaveAndTheRestFollowLater) {
  ResultBatcher b(20ms);
  const auto t = Clock::now();
  b.expect("src", "L", 1, 1, 3);
  EXPECT_TRUE(b.add(answer("L", 1, 1), false, t).empty());
  EXPECT_TRUE(b.take_stale(t + 19ms).empty());
  const auto stale = b.take_stale(t + 20ms);
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(candidates(stale[0]), (std::vector<std::uint64_t>{1}));
  EXPECT_TRUE(b.take_stale(t + 100ms).empty()) << "nothing held: nothing sent twice";
  EXPECT_TRUE(b.add(answer("L", 1, 2), false, t + 30ms).empty());
  const auto rest = b.add(answer("L", 1, 3), false, t + 31ms);
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(candidates(rest[0]), (std::vector<std::uint64_t>{2, 3}));
}

TEST(ResultBatcher, AWorkerRunningDryHandsOutEverythingHeld) {
  ResultBatcher b;
  b.expect("src", "L", 1, 1, 3);
  b.expect("src", "M", 1, 4, 2);
  EXPECT_TRUE(b.add(answer("L", 1, 1)).empty());
  EXPECT_TRUE(b.add(answer("M", 4, 7)).empty());
  const auto out = b.add(answer("L", 1, 2), true);
  ASSERT_EQ(out.size(), 2u) << "the learners must hear before the worker idles";
  EXPECT_EQ(b.open_requests(), 2u) << "the requests stay open for their last answers";
  const auto last = b.add(answer("L", 1, 3));
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(candidates(last[0]), (std::vector<std::uint64_t>{3}));
}

TEST(ResultBatcher, AWholeRequestWaitsForItsLastAnswerEvenWhenTheWorkerRunsDry) {
  ResultBatcher b(20ms);
  const auto t = Clock::now();
  b.expect("src", "P", 1, 1, 3, /*whole=*/true);  // a population's share
  b.expect("src", "L", 1, 2, 2);                  // a sequential learner's request
  EXPECT_TRUE(b.add(answer("P", 1, 1), false, t).empty());
  EXPECT_TRUE(b.add(answer("L", 2, 5), false, t).empty());
  const auto dry = b.add(answer("P", 1, 2), true, t);
  ASSERT_EQ(dry.size(), 1u) << "only the request that may be refilled early leaves";
  EXPECT_EQ(dry[0].learner_id, "L");
  const auto last = b.add(answer("P", 1, 3), true, t);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(candidates(last[0]), (std::vector<std::uint64_t>{1, 2, 3})) << "one sample";
  // Still bounded in time: a whole request held past max_hold_whole (500 ms; a plain request's
  // 20 ms do not apply to it) reports what it has.
  b.expect("src", "P", 1, 3, 2, true);
  EXPECT_TRUE(b.add(answer("P", 3, 8), true, t).empty());
  EXPECT_TRUE(b.take_stale(t + 20ms).empty());
  EXPECT_TRUE(b.take_stale(t + 499ms).empty());
  const auto stale = b.take_stale(t + 500ms);
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(candidates(stale[0]), (std::vector<std::uint64_t>{8}));
}

TEST(ResultBatcher, RequestsOfOtherSourcesAndLearnersDoNotMix) {
  ResultBatcher b;
  b.expect("src", "L", 1, 1, 2);
  b.expect("rogue", "L", 1, 1, 5);  // same learner and batch, another participant
  b.expect("src", "M", 1, 1, 1);
  EXPECT_TRUE(b.add(answer("L", 1, 1)).empty());
  const auto m = b.add(answer("M", 1, 9));
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].learner_id, "M");
  const auto l = b.add(answer("L", 1, 2));
  ASSERT_EQ(l.size(), 1u) << "the rogue's five expected answers must not hold the learner back";
  EXPECT_EQ(candidates(l[0]), (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(b.open_requests(), 1u);
}

TEST(ResultBatcher, ForgettingHandsOutWhatWasHeldAndFreesTheRequests) {
  ResultBatcher b;
  b.expect("src", "L", 1, 1, 2);
  b.expect("src", "L", 1, 2, 2);
  b.expect("src", "L", 5, 3, 1);  // a newer incarnation stays
  b.expect("gone", "X", 1, 1, 4);
  EXPECT_TRUE(b.add(answer("L", 1, 1)).empty());
  const auto old = b.forget("src", "L", 5);
  ASSERT_EQ(old.size(), 1u) << "batch 2 held nothing: nothing to send for it";
  EXPECT_EQ(candidates(old[0]), (std::vector<std::uint64_t>{1}));
  EXPECT_EQ(b.open_requests(), 2u);
  EXPECT_TRUE(b.add(answer("X", 1, 4, "gone")).empty());
  EXPECT_EQ(b.forget("gone").size(), 1u);
  EXPECT_EQ(b.open_requests(), 1u);
  EXPECT_TRUE(b.take_all().empty());
  EXPECT_EQ(b.open_requests(), 0u);
}


WorkItem evicted_item(const std::string& learner, std::uint64_t batch, std::uint64_t candidate) {
  WorkItem i;
  i.source = "src";
  i.learner_id = learner;
  i.incarnation = 1;
  i.batch = batch;
  i.candidate = candidate;
  return i;
}

// An item evicted from a full queue is never answered: its request must still complete (and
// be forgotten), or every evicted flood request would stay open for ever.
TEST(ResultBatcher, AnAbandonedAnswerCompletesItsRequest) {
  ResultBatcher b;
  const auto t = Clock::now();
  b.expect("src", "L", 1, 3, 2);
  EXPECT_TRUE(b.add(answer("L", 3, 1), false, t).empty());
  const auto out = b.abandon(evicted_item("L", 3, 2));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(candidates(out[0]), (std::vector<std::uint64_t>{1}));
  EXPECT_EQ(b.open_requests(), 0u);

  b.expect("src", "L", 1, 4, 1);  // nothing held: abandoned, nothing to send, nothing kept
  EXPECT_TRUE(b.abandon(evicted_item("L", 4, 9)).empty());
  EXPECT_EQ(b.open_requests(), 0u);
  EXPECT_TRUE(b.abandon(evicted_item("L", 5, 9)).empty());  // unknown request: no effect
}

}  // namespace
}  // namespace imp::physics
