// learn::BestVerifier: a result that would become the best is reproduced by a second worker
// before the optimizer sees it; disagreements go to a third; no majority -> a failed
// evaluation, never a forged best.
#include "imp/learner/best_verifier.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::learn {
namespace {

EvaluationResult result(std::uint64_t id, double value) {
  EvaluationResult r;
  r.id = id;
  r.weights = {double(id)};
  r.value = value;
  return r;
}

const BestVerifier::CanCheck anyone = [](const std::set<std::string>&) { return true; };
const BestVerifier::CanCheck nobody = [](const std::set<std::string>&) { return false; };

TEST(BestVerifier, ANewBestIsHeldUntilAnotherWorkerReproducesIt) {
  BestVerifier v(policy::Goal::maximize);
  auto s = v.on_result("w1", result(1, 5.0), true, anyone);
  EXPECT_TRUE(s.deliver.empty());
  ASSERT_TRUE(s.check);
  EXPECT_EQ(s.check->avoid, std::set<std::string>{"w1"});
  EXPECT_EQ(s.check->weights, std::vector<double>{1.0});
  EXPECT_TRUE(v.is_check(s.check->id));
  EXPECT_EQ(v.held(), 1u);
  auto c = v.on_result("w2", result(s.check->id, 5.0), true, anyone);
  ASSERT_EQ(c.deliver.size(), 1u);
  EXPECT_EQ(c.deliver[0].id, 1u);
  EXPECT_EQ(c.deliver[0].value, 5.0);
  EXPECT_EQ(v.held(), 0u);
  EXPECT_EQ(v.counters().confirmed, 1u);
  // Not better than the verified best: no check.
  auto worse = v.on_result("w1", result(2, 4.0), true, anyone);
  EXPECT_EQ(worse.deliver.size(), 1u);
  EXPECT_FALSE(worse.check);
  EXPECT_EQ(v.counters().checks, 1u);
}

TEST(BestVerifier, MinimisingObjectivesCheckLowerValues) {
  BestVerifier v(policy::Goal::minimize);
  auto s = v.on_result("w1", result(1, 5.0), true, nobody);
  EXPECT_EQ(s.deliver.size(), 1u);  // no one to ask: passes, counted
  EXPECT_EQ(v.counters().unverified, 1u);
  EXPECT_FALSE(v.on_result("w1", result(2, 6.0), true, anyone).check);
  EXPECT_TRUE(v.on_result("w1", result(3, 4.0), true, anyone).check);
}

TEST(BestVerifier, AForgedBestIsOutvotedAndItsWorkerDistrusted) {
  BestVerifier v(policy::Goal::maximize);
  auto s = v.on_result("rogue", result(7, 1e9), true, anyone);
  ASSERT_TRUE(s.check);
  auto second = v.on_result("w1", result(s.check->id, 160.5), true, anyone);
  EXPECT_TRUE(second.deliver.empty());
  ASSERT_TRUE(second.check);
  EXPECT_EQ(second.check->avoid, (std::set<std::string>{"rogue", "w1"}));
  auto third = v.on_result("w2", result(second.check->id, 160.5), true, anyone);
  ASSERT_EQ(third.deliver.size(), 1u);
  EXPECT_EQ(third.deliver[0].id, 7u);
  EXPECT_EQ(third.deliver[0].value, 160.5);
  EXPECT_EQ(third.distrust, std::vector<std::string>{"rogue"});
  EXPECT_EQ(v.counters().distrusted, 1u);
  EXPECT_EQ(v.held(), 0u);
}

TEST(BestVerifier, AVerifierThatLiesIsOutvotedToo) {
  BestVerifier v(policy::Goal::maximize);
  auto s = v.on_result("w1", result(3, 10.0), true, anyone);
  auto second = v.on_result("rogue", result(s.check->id, 2.0), true, anyone);
  auto third = v.on_result("w2", result(second.check->id, 10.0), true, anyone);
  ASSERT_EQ(third.deliver.size(), 1u);
  EXPECT_EQ(third.deliver[0].value, 10.0);
  EXPECT_EQ(third.distrust, std::vector<std::string>{"rogue"});
}

TEST(BestVerifier, WithoutAMajorityTheCandidateFailsInsteadOfBecomingTheBest) {
  BestVerifier v(policy::Goal::maximize);
  auto s = v.on_result("w1", result(3, 10.0), true, anyone);
  auto second = v.on_result("w2", result(s.check->id, 9.0), true, nobody);
  EXPECT_TRUE(second.deliver.empty());  // waits for a third worker, even one not known yet
  ASSERT_TRUE(second.check);
  auto third = v.on_result("w3", result(second.check->id, 8.0), true, anyone);
  ASSERT_EQ(third.deliver.size(), 1u);
  EXPECT_TRUE(std::isnan(third.deliver[0].value));
  EXPECT_NE(third.deliver[0].summary.reason.find("not reproduced"), std::string::npos);
  EXPECT_TRUE(third.distrust.empty());
  EXPECT_EQ(v.counters().not_reproduced, 1u);
  // The failed candidate did not become the best: 9.5 still gets checked.
  EXPECT_TRUE(v.on_result("w1", result(4, 9.5), true, anyone).check);
}

TEST(BestVerifier, DifferencesInTheLastBitCount) {
  BestVerifier v(policy::Goal::maximize);
  auto s = v.on_result("w1", result(1, 1.0), true, anyone);
  auto c = v.on_result("w2", result(s.check->id, std::nextafter(1.0, 2.0)), true, anyone);
  EXPECT_TRUE(c.deliver.empty());
  EXPECT_TRUE(c.check);
}

TEST(BestVerifier, FailedEpisodesAndDisabledVerificationPassAtOnce) {
  BestVerifier v(policy::Goal::maximize);
  EXPECT_EQ(v.on_result("w1", result(1, std::nan("")), false, anyone).deliver.size(), 1u);
  BestVerifier off(policy::Goal::maximize, false);
  EXPECT_EQ(off.on_result("w1", result(1, 3.0), true, anyone).deliver.size(), 1u);
  EXPECT_EQ(off.counters().checks, 0u);
}

TEST(BestVerifier, ALateDuplicateOfACheckIsIgnored) {
  BestVerifier v(policy::Goal::maximize);
  auto s = v.on_result("w1", result(1, 1.0), true, anyone);
  EXPECT_EQ(v.on_result("w2", result(s.check->id, 1.0), true, anyone).deliver.size(), 1u);
  const auto again = v.on_result("w3", result(s.check->id, 1.0), true, anyone);
  EXPECT_TRUE(again.deliver.empty());
  EXPECT_FALSE(again.check);
}

}  // namespace
}  // namespace imp::learn

namespace imp::learn {
namespace {

TEST(BestVerifier, ACheckWithNoWorkerLeftPassesUnverifiedOrFails) {
  BestVerifier v(policy::Goal::maximize);
  auto s = v.on_result("w1", result(1, 3.0), true, anyone);
  auto a = v.on_check_abandoned(s.check->id);
  ASSERT_EQ(a.deliver.size(), 1u);
  EXPECT_EQ(a.deliver[0].value, 3.0);
  EXPECT_EQ(v.counters().unverified, 1u);
  auto s2 = v.on_result("w1", result(2, 4.0), true, anyone);
  auto second = v.on_result("w2", result(s2.check->id, 5.0), true, anyone);
  ASSERT_TRUE(second.check);
  auto b = v.on_check_abandoned(second.check->id);
  ASSERT_EQ(b.deliver.size(), 1u);
  EXPECT_TRUE(std::isnan(b.deliver[0].value));
  EXPECT_EQ(v.held(), 0u);
}

}  // namespace
}  // namespace imp::learn

namespace imp::learn {
namespace {

// A population's results arrive many at a time: in the first generation each beat the
// verified best before any check came back, and each was checked (97 extra episodes in a run
// of 288, population 96 on 2 workers). One that a result under check beats already waits
// without a check of its own.
TEST(BestVerifier, AResultBehindABetterCheckWaitsWithoutOneAndIsDeliveredOnceThatIsConfirmed) {
  BestVerifier v(policy::Goal::maximize);
  auto s1 = v.on_result("w1", result(1, 5.0), true, anyone);
  ASSERT_TRUE(s1.check);
  auto s2 = v.on_result("w1", result(2, 4.0), true, anyone);  // behind 5: waits
  EXPECT_FALSE(s2.check);
  EXPECT_TRUE(s2.deliver.empty());
  auto s3 = v.on_result("w1", result(3, 6.0), true, anyone);  // beats 5: checked
  ASSERT_TRUE(s3.check);
  EXPECT_EQ(v.held(), 3u);
  EXPECT_EQ(v.counters().checks, 2u);
  auto c3 = v.on_result("w2", result(s3.check->id, 6.0), true, anyone);
  // 6 is the verified best: 4 can no longer be one, and goes with it, unchecked.
  ASSERT_EQ(c3.deliver.size(), 2u);
  EXPECT_EQ(c3.deliver[0].id, 3u);
  EXPECT_EQ(c3.deliver[1].id, 2u);
  EXPECT_FALSE(c3.check);
  auto c1 = v.on_result("w2", result(s1.check->id, 5.0), true, anyone);
  ASSERT_EQ(c1.deliver.size(), 1u);
  EXPECT_EQ(c1.deliver[0].id, 1u);
  EXPECT_EQ(v.held(), 0u);
  EXPECT_EQ(v.counters().checks, 2u);
  EXPECT_EQ(v.counters().confirmed, 2u);
}

TEST(BestVerifier, WhenTheCheckAheadFailsTheBestOfThoseWaitingIsCheckedNext) {
  BestVerifier v(policy::Goal::maximize);
  auto s1 = v.on_result("w1", result(1, 10.0), true, anyone);
  ASSERT_TRUE(s1.check);
  EXPECT_FALSE(v.on_result("w1", result(2, 7.0), true, anyone).check);
  EXPECT_FALSE(v.on_result("w1", result(3, 8.0), true, anyone).check);
  auto second = v.on_result("w2", result(s1.check->id, 9.0), true, anyone);  // disagrees
  ASSERT_TRUE(second.check);
  auto third = v.on_result("w3", result(second.check->id, 8.5), true, anyone);  // no majority
  // Candidate 1 fails; 8 is now the best that could be, and is checked; 7 waits behind it.
  ASSERT_EQ(third.deliver.size(), 1u);
  EXPECT_EQ(third.deliver[0].id, 1u);
  EXPECT_TRUE(std::isnan(third.deliver[0].value));
  ASSERT_TRUE(third.check);
  EXPECT_EQ(third.check->weights, std::vector<double>{3.0});
  EXPECT_EQ(third.check->avoid, std::set<std::string>{"w1"});
  auto c3 = v.on_result("w2", result(third.check->id, 8.0), true, anyone);
  ASSERT_EQ(c3.deliver.size(), 2u);
  EXPECT_EQ(c3.deliver[0].id, 3u);
  EXPECT_EQ(c3.deliver[1].id, 2u);
  EXPECT_EQ(v.held(), 0u);
}

TEST(BestVerifier, AWaitingTieGoesUncheckedWhenTheOneAheadPassesUnverified) {
  // The check ahead was abandoned (no other worker left) while a result waited behind it
  // with an equal value: the equal one is no better than the new best and goes unchecked.
  BestVerifier v(policy::Goal::maximize);
  auto s1 = v.on_result("w1", result(1, 5.0), true, anyone);
  EXPECT_FALSE(v.on_result("w1", result(2, 5.0), true, anyone).check);  // a tie waits too
  auto a = v.on_check_abandoned(s1.check->id);
  ASSERT_EQ(a.deliver.size(), 2u);
  EXPECT_FALSE(a.check);
  EXPECT_EQ(v.held(), 0u);
}

}  // namespace
}  // namespace imp::learn
