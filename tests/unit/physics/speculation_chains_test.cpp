// A worker's record of speculation chains: which queued candidates it may answer moot.
#include "imp/physics/speculation_chains.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace imp::physics {
namespace {

WorkItem item(std::uint64_t candidate, std::uint64_t chain, double beat, bool maximize = true,
              const std::string& source = "source-a", const std::string& learner = "learner") {
  WorkItem i;
  i.source = source;
  i.learner_id = learner;
  i.incarnation = 7;
  i.candidate = candidate;
  i.chain = chain;
  i.chain_beat = beat;
  i.chain_maximize = maximize;
  return i;
}

WorkResult ok(const WorkItem& i, double value) {
  WorkResult r = answer_to(i);
  r.status = WorkStatus::ok;
  r.value = value;
  return r;
}

TEST(SpeculationChains, LaterCandidatesOfAChainAreMootOnceOneBeatsItsValue) {
  SpeculationChains chains;
  const WorkItem a = item(10, 1, 5.0), b = item(11, 1, 5.0), c = item(12, 1, 5.0);
  EXPECT_FALSE(chains.moot(a));
  chains.finished(a, ok(a, 4.0));  // not better: the chain goes on
  EXPECT_FALSE(chains.moot(b));
  chains.finished(b, ok(b, 6.0));  // better: what follows it is moot
  EXPECT_TRUE(chains.moot(c));
  EXPECT_FALSE(chains.moot(item(9, 1, 5.0))) << "a candidate before the winner is not moot";
  EXPECT_FALSE(chains.moot(item(13, 2, 6.0))) << "another chain is not touched";
  EXPECT_EQ(chains.skipped(), 1u);
  const WorkResult answer = moot_answer(c);
  EXPECT_EQ(answer.status, WorkStatus::moot);
  EXPECT_EQ(answer.candidate, 12u);
  EXPECT_TRUE(std::isnan(answer.value));
}

TEST(SpeculationChains, MinimisingChainsAndEqualValuesFollowTheOptimizersRule) {
  SpeculationChains chains;
  const WorkItem a = item(1, 3, 2.0, /*maximize=*/false);
  chains.finished(a, ok(a, 2.0));  // equal is no improvement (DHC: cost < current)
  EXPECT_FALSE(chains.moot(item(2, 3, 2.0, false)));
  chains.finished(a, ok(a, 1.5));
  EXPECT_TRUE(chains.moot(item(2, 3, 2.0, false)));
}

TEST(SpeculationChains, FailuresNonFiniteValuesAndUnchainedItemsNeverMakeAnythingMoot) {
  SpeculationChains chains;
  const double inf = std::numeric_limits<double>::infinity();
  const WorkItem a = item(1, 4, -inf);  // a point without a value yet: any finite value beats it
  WorkResult diverged = ok(a, 100.0);
  diverged.status = WorkStatus::diverged;
  chains.finished(a, diverged);
  chains.finished(a, ok(a, inf));
  chains.finished(a, ok(a, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(chains.moot(item(2, 4, -inf)));
  const WorkItem nan_bar = item(1, 5, std::numeric_limits<double>::quiet_NaN());
  chains.finished(nan_bar, ok(nan_bar, 1.0));
  EXPECT_FALSE(chains.moot(item(2, 5, std::numeric_limits<double>::quiet_NaN())));
  const WorkItem unchained = item(1, 0, 0.0);
  chains.finished(unchained, ok(unchained, 1.0));
  EXPECT_FALSE(chains.moot(item(2, 0, 0.0)));
  chains.finished(a, ok(a, 0.0));
  EXPECT_TRUE(chains.moot(item(2, 4, -inf)));
}

TEST(SpeculationChains, AnotherSourceOrLearnerRunCannotMakeAChainMoot) {
  SpeculationChains chains;
  const WorkItem forged = item(1, 1, 0.0, true, "source-b");
  chains.finished(forged, ok(forged, 1.0));
  EXPECT_FALSE(chains.moot(item(2, 1, 0.0, true, "source-a")));
  const WorkItem other_learner = item(1, 1, 0.0, true, "source-a", "other");
  chains.finished(other_learner, ok(other_learner, 1.0));
  EXPECT_FALSE(chains.moot(item(2, 1, 0.0)));
  WorkItem old_run = item(1, 1, 0.0);
  old_run.incarnation = 6;
  chains.finished(old_run, ok(old_run, 1.0));
  EXPECT_FALSE(chains.moot(item(2, 1, 0.0)));
}

TEST(SpeculationChains, ALearnersNoticeOfASuccessElsewhereMakesTheRestMoot) {
  SpeculationChains chains;
  WorkItem scope = item(0, 0, 0.0);
  chains.notice(scope, 6, 20);  // candidate 20 of chain 6 did better on another worker
  EXPECT_TRUE(chains.moot(item(21, 6, 1.0)));
  EXPECT_FALSE(chains.moot(item(19, 6, 1.0)));
  EXPECT_FALSE(chains.moot(item(21, 7, 1.0)));
  chains.notice(scope, 0, 5);  // chain 0 is "not speculative": never moot
  EXPECT_FALSE(chains.moot(item(6, 0, 1.0)));
  scope.source = "source-b";  // a notice from another participant touches only its own items
  chains.notice(scope, 8, 1);
  EXPECT_FALSE(chains.moot(item(2, 8, 1.0)));
}

TEST(SpeculationChains, OnlyTheNewestChainsAreKept) {
  SpeculationChains chains(2);
  for (std::uint64_t chain = 1; chain <= 3; ++chain) {
    const WorkItem w = item(10 * chain, chain, 0.0);
    chains.finished(w, ok(w, 1.0));
  }
  EXPECT_FALSE(chains.moot(item(11, 1, 0.0))) << "the oldest chain was forgotten";
  EXPECT_TRUE(chains.moot(item(21, 2, 0.0)));
  EXPECT_TRUE(chains.moot(item(31, 3, 0.0)));
}

}  // namespace
}  // namespace imp::physics
