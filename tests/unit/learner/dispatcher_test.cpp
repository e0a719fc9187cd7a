// The learner's dispatching rules (learn::Dispatcher), without DDS: handshake, batching,
// pipelining, hand-over on a graceful stop, loss, deadlines, demotion, "not ready" retries,
// and results that must be dropped.
#include "imp/learner/dispatcher.hpp"

#include <gtest/gtest.h>

#include <limits>

#include <algorithm>
#include <map>
#include <set>

namespace imp::learn {
namespace {

using Clock = Dispatcher::Clock;
using std::chrono::milliseconds;
using std::chrono::microseconds;

WorkerAnnouncement worker(const std::string& id, std::uint32_t slots, bool confirmed = true,
                          const std::string& state = "idle") {
  return WorkerAnnouncement{id, "physics", state, slots, confirmed};
}

std::size_t total_sends(const std::vector<Batch>& batches) {
  std::size_t n = 0;
  for (const auto& b : batches) n += b.sends.size();
  return n;
}

class DispatcherTest : public ::testing::Test {
 protected:
  DispatcherTest() : t0(Clock::now()), d(options(), t0) {}
  static DispatcherOptions options() {
    DispatcherOptions o;
    o.recorder_wait_s = 0.0;
    return o;
  }
  void submit(std::uint64_t n) {
    for (std::uint64_t i = 1; i <= n; ++i) d.submit(i, {double(i)});
  }
  Clock::time_point t0;
  Dispatcher d;
};

TEST_F(DispatcherTest, NothingIsSentBeforeTheWorkerConfirmsTheHandshake) {
  d.on_status(worker("w1", 1, false), t0);
  submit(1);
  EXPECT_TRUE(d.dispatch(t0).empty());
  EXPECT_EQ(d.free_slots(), 0u);
  d.on_status(worker("w1", 1, true), t0);
  const auto batches = d.dispatch(t0);
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_EQ(batches[0].worker, "w1");
  EXPECT_EQ(batches[0].sends.at(0).candidate, 1u);
  EXPECT_EQ(batches[0].sends.at(0).attempt, 1u);
}

TEST_F(DispatcherTest, OneBatchPerWorkerFilledUpToSlotsPlusAhead) {
  d.on_status(worker("w1", 4), t0);
  EXPECT_EQ(d.capacity("w1"), 5u);  // 4 slots + min_ahead 1
  submit(8);
  const auto batches = d.dispatch(t0);
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_EQ(batches[0].sends.size(), 5u);
  EXPECT_EQ(d.free_slots(), 0u);
}

// free_slots() counts the candidates waiting to be sent as they come and go (not by walking
// every pending one): a candidate taken back from a lost worker waits again, and one answered
// late by that worker after all no longer does.
TEST_F(DispatcherTest, FreeSlotsFollowCandidatesTakenBackAndAnsweredLate) {
  d.on_status(worker("w1", 1), t0);  // capacity 2: 1 slot + min_ahead 1
  submit(3);
  EXPECT_EQ(d.free_slots(), 0u);
  ASSERT_EQ(total_sends(d.dispatch(t0)), 2u);
  EXPECT_EQ(d.free_slots(), 0u);  // 2 held, 1 waiting
  ASSERT_EQ(d.on_result("w1", 1, false, 0.0, t0, nullptr, 0.0), ResultAction::deliver);
  EXPECT_EQ(d.free_slots(), 0u);  // 1 held, 1 waiting
  ASSERT_EQ(total_sends(d.dispatch(t0)), 1u);
  ASSERT_EQ(d.on_result("w1", 2, false, 0.0, t0, nullptr, 0.0), ResultAction::deliver);
  EXPECT_EQ(d.free_slots(), 1u);  // 3 held
  d.check(t0 + milliseconds(2500));  // w1 lost: 3 waits again, and nobody can take work
  EXPECT_EQ(d.free_slots(), 0u);
  d.on_status(worker("w2", 1), t0 + milliseconds(2500));
  EXPECT_EQ(d.free_slots(), 1u);  // w2's 2 places, one of them for 3
  // w1 answers 3 after all (it was sent there): delivered, and nothing waits any more.
  ASSERT_EQ(d.on_result("w1", 3, false, 0.0, t0 + milliseconds(2600), nullptr, 0.0),
            ResultAction::deliver);
  EXPECT_EQ(d.free_slots(), 2u);
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(2600)).empty());
}

TEST_F(DispatcherTest, TheLeastLoadedWorkerGetsTheNextCandidate) {
  d.on_status(worker("a", 1), t0);
  d.on_status(worker("b", 1), t0);
  submit(4);
  const auto batches = d.dispatch(t0);
  ASSERT_EQ(batches.size(), 2u);
  EXPECT_EQ(batches[0].sends.size(), 2u);
  EXPECT_EQ(batches[1].sends.size(), 2u);
  EXPECT_EQ(batches[0].sends[0].candidate, 1u);  // a, then b, then a: balanced
  EXPECT_EQ(batches[1].sends[0].candidate, 2u);
}

TEST_F(DispatcherTest, APopulationLeavesAtOnceSharedAmongTheWorkers) {
  d.on_status(worker("a", 1), t0);
  d.on_status(worker("b", 1), t0);
  EXPECT_EQ(d.capacity("a"), 2u);  // sequential: 1 slot + min_ahead 1
  d.set_generation(7);
  EXPECT_EQ(d.capacity("a"), 4u);  // ceil(7 / 2)
  EXPECT_EQ(d.free_slots(), 8u);
  submit(7);
  const auto batches = d.dispatch(t0);
  ASSERT_EQ(batches.size(), 2u);  // one request per worker holds the whole generation
  EXPECT_EQ(batches[0].sends.size() + batches[1].sends.size(), 7u);
  EXPECT_EQ(std::max(batches[0].sends.size(), batches[1].sends.size()), 4u);
  EXPECT_TRUE(batches[0].whole_share && batches[1].whole_share) << "answered in one sample each";
  // Never deeper than max_generation_ahead beyond the slots, however large the population.
  d.set_generation(1000);
  EXPECT_EQ(d.capacity("a"), 1u + 255u);
  d.set_generation(1);
  EXPECT_EQ(d.capacity("a"), 2u);
}

// IPOP-CMA-ES at population 768 on 2 workers: each share of 384 went in requests of 3-23
// candidates (refills at a few free places) answered every 20 ms, and the learner's wake-ups
// tripled. A share deeper than the queue leaves in halves of it, each answered whole; the
// next half leaves once one has come back, while the other keeps the worker busy.
TEST_F(DispatcherTest, AShareDeeperThanTheQueueLeavesInHalvesEachAnsweredWhole) {
  d.on_status(worker("a", 1), t0);
  d.set_generation(600);
  EXPECT_EQ(d.capacity("a"), 1u + 255u);
  submit(600);
  const auto first = d.dispatch(t0);
  ASSERT_EQ(first.size(), 2u);
  for (const Batch& b : first) {
    EXPECT_EQ(b.sends.size(), 128u);
    EXPECT_TRUE(b.whole_share);
  }
  // Half of the first half back: no request yet (127 places free, a half is 128).
  for (std::uint64_t id = 1; id <= 127; ++id) {
    ASSERT_EQ(d.on_result("a", id, false, 0.002, t0 + milliseconds(1), nullptr, 0.0),
              ResultAction::deliver);
  }
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(1)).empty());
  ASSERT_EQ(d.on_result("a", 128, false, 0.002, t0 + milliseconds(1), nullptr, 0.0),
            ResultAction::deliver);
  // One of the second half back too: 129 places free, still one request of 128 (not a
  // second of 1).
  ASSERT_EQ(d.on_result("a", 129, false, 0.002, t0 + milliseconds(1), nullptr, 0.0),
            ResultAction::deliver);
  const auto next = d.dispatch(t0 + milliseconds(1));
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].sends.size(), 128u);
  EXPECT_EQ(next[0].sends.front().candidate, 257u);
  EXPECT_TRUE(next[0].whole_share);
}

TEST_F(DispatcherTest, ABatchOverTheContractsBoundLeavesInSeveralRequests) {
  d.on_status(worker("big", 64), t0);
  d.set_generation(300);
  EXPECT_EQ(d.capacity("big"), 300u);  // the whole share: 64 slots + 236 queued
  submit(300);
  const auto batches = d.dispatch(t0);
  ASSERT_EQ(batches.size(), 2u);  // 256 + 44: a worker refuses candidates past 256
  EXPECT_EQ(batches[0].worker, "big");
  EXPECT_EQ(batches[1].worker, "big");
  EXPECT_EQ(batches[0].sends.size(), 256u);
  EXPECT_EQ(batches[1].sends.size(), 44u);
}

TEST_F(DispatcherTest, PipelineDepthFollowsTheMeasuredRoundTrip) {
  d.on_status(worker("w1", 1), t0);
  submit(1);
  d.dispatch(t0);
  // Episode 1 ms, answered after 6 ms: 5 ms of round trip to hide -> 2 x 5 ahead (the
  // pipeline margin; and the
  // room a refill batch waits for, since episodes are short).
  EXPECT_EQ(d.on_result("w1", 1, false, 0.001, t0 + milliseconds(6)), ResultAction::deliver);
  ASSERT_EQ(options().pipeline_margin, 2.0);
  EXPECT_EQ(d.capacity("w1"), 1u + 10u + (options().refill_batch - 1));
}

// A moot answer (a speculation skipped at the worker, no episode) held a place in the pipeline
// for a round trip without work: with several independent runs many do, and over a 40 ms link
// the worker idled with its pipeline full. The depth and its cap count episodes.
TEST_F(DispatcherTest, MootAnswersDeepenThePipelineAtMostFourfold) {
  d.on_status(worker("w1", 1), t0);
  submit(1);
  d.dispatch(t0);
  d.on_result("w1", 1, false, 0.001, t0 + milliseconds(6));  // 5 ms to hide, 1 ms episodes
  const std::size_t batch_room = options().refill_batch - 1;
  EXPECT_EQ(d.capacity("w1"), 1u + 10u + batch_room);  // 2 x 5 (the margin)
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto answer_moot = [&](std::uint64_t from, std::uint64_t to) {
    for (std::uint64_t id = from; id <= to; ++id) {
      d.submit(id, {double(id)}, Speculation{1, 0.0, true});
      ASSERT_EQ(total_sends(d.dispatch(t0)), 1u);
      ASSERT_EQ(d.on_result("w1", id, false, nan, t0 + milliseconds(6)), ResultAction::deliver);
    }
  };
  answer_moot(2, 11);  // 10 moot answers: ~40 % of the places held nothing
  EXPECT_EQ(d.capacity("w1"), 1u + 17u + batch_room);  // ceil(10 / 0.60)
  answer_moot(12, 61);
  EXPECT_EQ(d.capacity("w1"), 1u + 40u + batch_room);  // at most 4 x 10
  // Episodes that ran bring it back (to 10, or 11 while the average still holds a trace).
  for (std::uint64_t id = 62; id <= 161; ++id) {
    d.submit(id, {double(id)});
    d.dispatch(t0);
    d.on_result("w1", id, false, 0.001, t0 + milliseconds(6));
  }
  EXPECT_LE(d.capacity("w1"), 1u + 11u + batch_room);
}

TEST_F(DispatcherTest, InstantEpisodesGetTheDeepestPipeline) {
  d.on_status(worker("w1", 1), t0);
  submit(1);
  d.dispatch(t0);
  EXPECT_EQ(d.on_result("w1", 1, false, 0.0, t0 + microseconds(150)), ResultAction::deliver);
  EXPECT_EQ(d.capacity("w1"), 1u + options().max_ahead);  // nothing to hide the round trip behind
}

TEST_F(DispatcherTest, TimeQueuedAtTheWorkerIsNotRoundTrip) {
  // Counting queue time as network made a deeper queue look like a longer round trip, which
  // deepened the queue further (3x wasted speculation measured).
  d.on_status(worker("w1", 1), t0);
  submit(1);
  d.dispatch(t0);
  std::vector<double> w;
  // 6 ms in all: 1 ms episode, 4 ms queued behind others, 1 ms of network.
  d.on_result("w1", 1, false, 0.001, t0 + milliseconds(6), &w, 0.004);
  EXPECT_EQ(d.capacity("w1"), 1u + 2u + (options().refill_batch - 1));  // 2 x 1 ms
}

// Every request and every result sample wakes a thread at both ends (~50-100 us of learner CPU
// here): with short episodes a worker that still has work queued is refilled only once a
// batch fits, into a queue deepened by the batch so that it never holds less than before.
TEST_F(DispatcherTest, ShortEpisodesRefillAWorkerInBatches) {
  ASSERT_EQ(options().refill_batch, 4u);
  d.on_status(worker("w1", 1), t0);
  submit(1);
  ASSERT_EQ(total_sends(d.dispatch(t0)), 1u);  // episode time not known yet: no batching
  EXPECT_EQ(d.capacity("w1"), 2u);
  // 1 ms episode, 0.2 ms of round trip: 1 ahead, plus 3 for the refill batch.
  d.on_result("w1", 1, false, 0.001, t0 + microseconds(1200));
  EXPECT_EQ(d.capacity("w1"), 1u + 1u + 3u);
  for (std::uint64_t id = 2; id <= 10; ++id) d.submit(id, {double(id)});
  auto t = t0 + milliseconds(2);
  auto first = d.dispatch(t);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].sends.size(), 5u);
  // Three answers: 2 still held (one running, one queued), room for 3: no request of 1 or 2.
  for (std::uint64_t id = 2; id <= 4; ++id) {
    t += milliseconds(1);
    d.on_result("w1", id, false, 0.001, t);
    EXPECT_TRUE(d.dispatch(t).empty()) << "after the answer to " << id;
  }
  // The fourth: room for 4, so 4 leave in one request.
  t += milliseconds(1);
  d.on_result("w1", 5, false, 0.001, t);
  auto refill = d.dispatch(t);
  ASSERT_EQ(refill.size(), 1u);
  EXPECT_EQ(refill[0].sends.size(), 4u);
  EXPECT_EQ(refill[0].sends.front().candidate, 7u);
  // A worker down to its running episode takes whatever there is, at once.
  for (std::uint64_t id = 6; id <= 9; ++id) {
    d.on_result("w1", id, false, 0.001, t += milliseconds(1));
  }
  d.submit(11, {11.0});
  auto lone = d.dispatch(t);
  ASSERT_EQ(total_sends(lone), 1u);  // 10 is all it holds
  EXPECT_EQ(lone[0].sends.front().candidate, 11u);
}

// Independent runs (a stream each) have a candidate each to give at any time: a worker's
// refill waits for its share of the runs (up to max_refill_batch), not for refill_batch.
TEST_F(DispatcherTest, ARefillWaitsForTheWorkersShareOfTheIndependentRuns) {
  d.on_status(worker("w1", 1), t0);
  d.on_status(worker("w2", 1), t0);
  d.submit(1, {1.0});
  d.dispatch(t0);
  // 1 ms episode, 0.2 ms of round trip: 1 ahead.
  d.on_result(*d.sent_to(1)->begin(), 1, false, 0.001, t0 + microseconds(1200));
  EXPECT_EQ(d.capacity("w1"), 1u + 1u + 3u) << "one run: refill_batch";
  auto t = t0 + milliseconds(2);
  std::uint64_t id = 1;
  for (std::uint32_t run = 0; run < 20; ++run) d.submit(++id, {0.0}, Speculation{run + 1, 0.0, true, run});
  EXPECT_EQ(d.capacity("w1"), 1u + 1u + 9u) << "20 runs on 2 workers: batches of 10";
  EXPECT_EQ(total_sends(d.dispatch(t)), 20u);  // room for 11 each
  for (std::uint32_t run = 20; run < 100; ++run) d.submit(++id, {0.0}, Speculation{run + 1, 0.0, true, run});
  EXPECT_EQ(d.capacity("w1"), 1u + 1u + (options().max_refill_batch - 1)) << "at most max_refill_batch";
}

// Long episodes (here 50 ms) and hardware workers are refilled at every free place: batching
// would save nothing worth the deeper queue a lost worker takes with it.
TEST_F(DispatcherTest, LongEpisodesAndHardwareWorkersAreNotRefilledInBatches) {
  // A simulation worker and a hardware one, each answering one episode of `episode_s` with
  // 0.1 ms of round trip; returns their capacities afterwards.
  auto capacities_after = [&](double episode_s) {
    Dispatcher x(options(), t0);
    x.on_status(worker("sim", 1), t0);
    x.on_status(WorkerAnnouncement{"arm", "hardware", "idle", 1, true}, t0);
    x.submit(1, {1.0});
    x.submit(2, {2.0});
    EXPECT_EQ(total_sends(x.dispatch(t0)), 2u);
    const auto answered = t0 + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(episode_s + 0.0001));
    // Ties go to the first id: 1 to "arm", 2 to "sim".
    EXPECT_EQ(x.on_result("arm", 1, false, episode_s, answered), ResultAction::deliver);
    EXPECT_EQ(x.on_result("sim", 2, false, episode_s, answered), ResultAction::deliver);
    return std::make_pair(x.capacity("sim"), x.capacity("arm"));
  };
  EXPECT_EQ(capacities_after(0.050), std::make_pair(2u, 2u));
  // Short episodes: only the simulation worker batches.
  EXPECT_EQ(capacities_after(0.001), std::make_pair(5u, 2u));
}

TEST_F(DispatcherTest, AStoppingWorkerHandsItsWorkOverAtOnceEvenWithZeroSlots) {
  d.on_status(worker("a", 1), t0);
  submit(2);
  ASSERT_EQ(total_sends(d.dispatch(t0)), 2u);
  d.on_status(worker("b", 1), t0);
  // ServiceRuntime's last status says slots 0: it must still count as a stop.
  d.on_status(WorkerAnnouncement{"a", "physics", "stopping", 0, true}, t0 + milliseconds(1));
  EXPECT_EQ(d.counters().handed_over, 2u);
  EXPECT_EQ(d.counters().resent_lost + d.counters().resent_deadline, 0u);
  const auto batches = d.dispatch(t0 + milliseconds(1));
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_EQ(batches[0].worker, "b");
  EXPECT_EQ(batches[0].sends.size(), 2u);
  EXPECT_EQ(batches[0].sends[0].attempt, 2u);
}

TEST_F(DispatcherTest, ALostWorkersCandidatesGoElsewhere) {
  d.on_status(worker("a", 1), t0);
  submit(1);
  d.dispatch(t0);
  d.on_status(worker("b", 1), t0 + milliseconds(1500));
  d.check(t0 + milliseconds(2100));  // a: no status for 2.1 s
  EXPECT_EQ(d.live_workers(), 1u);
  EXPECT_EQ(d.counters().resent_lost, 1u);
  const auto batches = d.dispatch(t0 + milliseconds(2100));
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_EQ(batches[0].worker, "b");
}

WorkerAnnouncement holding(const std::string& id, std::uint32_t slots, std::uint32_t in_flight) {
  WorkerAnnouncement a = worker(id, slots);
  a.in_flight = in_flight;
  return a;
}

// The deadline tests' start: candidates 1 and 2 sent to the only worker "a", which answers 1
// (so it is not demoted as mute) and still holds 2.
void send_two_and_answer_one(Dispatcher& d, Clock::time_point t0, std::uint32_t slots) {
  d.on_status(worker("a", slots), t0);
  for (std::uint64_t i = 1; i <= 2; ++i) d.submit(i, {double(i)});
  ASSERT_EQ(total_sends(d.dispatch(t0)), 2u);
  d.on_result("a", 1, false, 0.001, t0 + milliseconds(10));
}

// What `d` sends at `t`: candidate 2 again, to "a", as its second attempt.
void expect_candidate_two_sent_again_to_a(Dispatcher& d, Clock::time_point t) {
  const auto batches = d.dispatch(t);
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_EQ(batches[0].worker, "a");
  EXPECT_EQ(batches[0].sends.at(0).candidate, 2u);
  EXPECT_EQ(batches[0].sends.at(0).attempt, 2u);
}

TEST_F(DispatcherTest, PastTheDeadlineOnTheOnlyWorkerThatHoldsWorkACandidateStaysThere) {
  // A stalled worker (its status still comes) holds the request: a second copy behind the
  // first only doubled its queue. What it says it holds decides.
  send_two_and_answer_one(d, t0, 1);
  auto t = t0 + milliseconds(3100);
  d.on_status(holding("a", 1, 1), t);
  d.check(t);
  EXPECT_TRUE(d.dispatch(t).empty());
  EXPECT_EQ(d.counters().deadline_kept, 1u);
  EXPECT_EQ(d.counters().resent_deadline, 0u);
  // Its deadline started again: not kept twice in one deadline.
  d.check(t + milliseconds(1000));
  EXPECT_EQ(d.counters().deadline_kept, 1u);
  // Then it says it holds nothing: the request is lost there, and goes again, to it.
  // (Candidate 2 is the one left; candidate 1 was answered.)
  t += milliseconds(3100);
  d.on_status(holding("a", 1, 0), t);
  d.check(t);
  EXPECT_EQ(d.counters().resent_deadline, 1u);
  expect_candidate_two_sent_again_to_a(d, t);
  EXPECT_EQ(d.on_result("a", 2, false, 0.001, t + milliseconds(10)), ResultAction::deliver);
}

TEST_F(DispatcherTest, AfterTwoDeadlinesKeptOnABusyWorkerACopyGoesToItAnyway) {
  // A slot of the worker may be stuck while its status goes on saying it is busy: the wait is
  // bounded (DispatcherOptions::max_deadline_keeps), then a copy goes, which a free slot runs.
  send_two_and_answer_one(d, t0, 2);
  auto t = t0;
  for (int deadline = 1; deadline <= 3; ++deadline) {
    t += milliseconds(3100);
    d.on_status(holding("a", 2, 1), t);
    d.check(t);
  }
  EXPECT_EQ(d.counters().deadline_kept, 2u);
  EXPECT_EQ(d.counters().resent_deadline, 1u);
  expect_candidate_two_sent_again_to_a(d, t);
}

TEST_F(DispatcherTest, PastTheDeadlineACandidateGoesToAnotherWorkerNotBackToItsHolder) {
  d.on_status(holding("a", 1, 1), t0);
  d.on_status(holding("b", 1, 0), t0);
  d.submit(1, {1.0});
  auto first = d.dispatch(t0);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(first[0].worker, "a");  // ties go to the first id
  const auto t = t0 + milliseconds(3100);
  d.on_status(holding("a", 1, 1), t);
  d.on_status(holding("b", 1, 0), t);
  d.check(t);
  EXPECT_EQ(d.counters().resent_deadline, 1u);
  EXPECT_EQ(d.counters().deadline_kept, 0u);
  // a now looks as free as b, and sorts first: the copy must still go to b.
  const auto batches = d.dispatch(t);
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_EQ(batches[0].worker, "b");
  // Whichever answers first is delivered; the other copy is a late duplicate.
  EXPECT_EQ(d.on_result("a", 1, false, 0.001, t + milliseconds(5)), ResultAction::deliver);
  EXPECT_EQ(d.on_result("b", 1, false, 0.001, t + milliseconds(6)), ResultAction::drop);
}

// A population of 96 on two 1-slot workers with 88 ms episodes: the last candidates of a
// worker's share of 48 wait 4 s behind the others. With the deadline counted from the send
// alone, half of every generation was sent twice (147 of 288 candidates) and the run went no
// faster than on one process. The episodes queued before a candidate (its whole batch when
// answered whole, as here) times the measured episode time are added to its deadline.
WorkerAnnouncement busy(const std::string& id, std::uint32_t in_flight, std::uint64_t completed) {
  WorkerAnnouncement a = holding(id, 1, in_flight);
  a.completed = completed;
  return a;
}

// Sends a generation of 96 (ids first..first+95) to "a" and "b" at `t`: 48 each, answered
// whole.
void send_generation(Dispatcher& d, std::uint64_t first, Clock::time_point t) {
  d.set_generation(96);
  for (std::uint64_t i = first; i < first + 96; ++i) d.submit(i, {double(i)});
  const auto batches = d.dispatch(t);
  ASSERT_EQ(batches.size(), 2u);
  for (const auto& b : batches) {
    ASSERT_EQ(b.sends.size(), 48u);
    ASSERT_TRUE(b.whole_share);
  }
}

// Both workers, "a" and "b", report `in_flight` and `completed` at `t`; then deadlines are checked.
void both_report_then_check(Dispatcher& d, Clock::time_point t, std::uint32_t in_flight,
                            std::uint64_t completed) {
  d.on_status(busy("a", in_flight, completed), t);
  d.on_status(busy("b", in_flight, completed), t);
  d.check(t);
}

TEST_F(DispatcherTest, ADeepQueueOfLongEpisodesIsNotADeadlinePassed) {
  d.on_status(busy("a", 0, 0), t0);
  d.on_status(busy("b", 0, 0), t0);
  send_generation(d, 1, t0);
  // The first generation comes back: episodes of 65 ms are measured.
  auto t = t0 + milliseconds(3150);
  for (std::uint64_t i = 1; i <= 96; ++i) {
    ASSERT_EQ(d.on_result(i % 2 ? "a" : "b", i, false, 0.065, t, nullptr, 0.065 * 47),
              ResultAction::deliver);
  }
  d.on_status(busy("a", 0, 48), t);
  d.on_status(busy("b", 0, 48), t);
  const auto sent = t + milliseconds(10);
  send_generation(d, 97, sent);
  // 3.5 s later neither worker has answered (each answers its share whole, after 48 x 65 ms),
  // and their statuses show no progress yet: still within 3 s + 3.1 s.
  t = sent + milliseconds(3500);
  both_report_then_check(d, t, 48, 48);
  EXPECT_EQ(d.counters().resent_deadline, 0u);
  EXPECT_EQ(d.counters().deadline_kept, 0u);
  EXPECT_TRUE(d.dispatch(t).empty());
  // Past 3 s + 3.1 s with nothing finished: a stall, and each share goes to the other worker.
  t = sent + milliseconds(6300);
  both_report_then_check(d, t, 48, 48);
  EXPECT_EQ(d.counters().resent_deadline, 96u);
}

TEST_F(DispatcherTest, AWorkerSharedWithOtherLearnersCountsTheirQueueAhead) {
  // The worker holds 100 episodes of other learners (it serves learners in turn): a candidate
  // sent now waits behind them, which its deadline allows for (3 s + 101 x 88 ms).
  d.on_status(busy("a", 0, 0), t0);
  d.on_status(busy("b", 0, 0), t0);
  d.submit(1, {1.0});
  ASSERT_EQ(total_sends(d.dispatch(t0)), 1u);
  ASSERT_EQ(d.on_result("a", 1, false, 0.088, t0 + milliseconds(100)), ResultAction::deliver);
  auto t = t0 + milliseconds(200);
  d.on_status(busy("a", 100, 1), t);
  d.on_status(busy("b", 100, 1), t);
  d.submit(2, {2.0});
  const auto batches = d.dispatch(t);
  ASSERT_EQ(batches.size(), 1u);
  t += milliseconds(8000);  // past 3 s + its own 88 ms, within 3 s + 101 x 88 ms
  both_report_then_check(d, t, 100, 1);
  EXPECT_EQ(d.counters().resent_deadline, 0u);
  t += milliseconds(4000);  // past 3 s + 101 x 88 ms, nothing finished: a stall
  both_report_then_check(d, t, 100, 1);
  EXPECT_EQ(d.counters().resent_deadline, 1u);
}

TEST_F(DispatcherTest, PastTheDeadlineAWorkerThatFinishesEpisodesKeepsItsQueue) {
  // The first generation, before any episode time is measured: only the worker's progress
  // (ServiceStatus.completed) tells a queue from a stall, also with another worker usable.
  d.on_status(busy("a", 0, 0), t0);
  d.on_status(busy("b", 0, 0), t0);
  send_generation(d, 1, t0);
  auto t = t0 + milliseconds(3100);
  d.on_status(busy("a", 2, 46), t);  // a works through its share
  d.on_status(busy("b", 48, 0), t);  // b has finished nothing
  const auto warnings = d.check(t);
  EXPECT_EQ(d.counters().deadline_kept, 48u);    // a's share stays at a
  EXPECT_EQ(d.counters().resent_deadline, 48u);  // b's goes to a (b holds copies)
  // A queue is normal operation: said once, as a note, not among the warnings.
  const auto notes = d.take_notes();
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0].rfind("48 candidate(s) past the deadline kept on a: ", 0), 0u) << notes[0];
  for (const auto& w : warnings) EXPECT_EQ(w.find("kept on a"), std::string::npos) << w;
  EXPECT_TRUE(d.take_notes().empty());
  for (const auto& batch : d.dispatch(t)) EXPECT_EQ(batch.worker, "a");
}

// Three deadlines pass after `t`; at each, "a" says it holds `a_holds` episodes and has
// finished as many as deadlines passed, "b" holds nothing and has finished `b_finished`.
// Returns the time of the last check.
Clock::time_point three_deadlines_with_a_counting(Dispatcher& d, Clock::time_point t,
                                                  std::uint32_t a_holds, std::uint64_t b_finished) {
  for (std::uint64_t deadline = 1; deadline <= 3; ++deadline) {
    t += milliseconds(3100);
    d.on_status(busy("a", a_holds, deadline), t);
    d.on_status(busy("b", 0, b_finished), t);
    d.check(t);
  }
  return t;
}

TEST_F(DispatcherTest, KeepsForProgressEndOnceMoreEpisodesFinishedThanCouldRunAhead) {
  // A worker whose count rises while the candidate's slot is stuck (or a rogue that only
  // says so) keeps it only while fewer episodes finished since it left than twice those
  // queued then, plus its slots (here 2 x 1 + 1): then a copy goes elsewhere.
  d.on_status(busy("a", 0, 0), t0);
  d.on_status(busy("b", 0, 0), t0);
  d.submit(1, {1.0});
  const auto first = d.dispatch(t0);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(first[0].worker, "a");
  const auto t = three_deadlines_with_a_counting(d, t0, 1, 0);
  EXPECT_EQ(d.counters().deadline_kept, 2u);
  EXPECT_EQ(d.counters().resent_deadline, 1u);
  EXPECT_EQ(d.counters().demotions, 0u);  // it finished episodes: not mute
  const auto batches = d.dispatch(t);
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_EQ(batches[0].worker, "b");
}

TEST_F(DispatcherTest, OnceEpisodeTimesAreKnownProgressKeepsACandidateTwiceAtMost) {
  // A rogue that announces a slowly rising count and never answers: with episode times known
  // (from b), the deadline already covers the queue, and progress keeps a candidate twice
  // (its count would allow 2 x 11 + 1: a says it holds 10 others').
  d.on_status(busy("a", 10, 0), t0);
  d.on_status(busy("b", 0, 0), t0);
  d.submit(1, {1.0});
  d.submit(2, {2.0});
  ASSERT_EQ(total_sends(d.dispatch(t0)), 2u);  // 1 to a, 2 to b
  ASSERT_EQ(d.on_result("b", 2, false, 0.002, t0 + milliseconds(5)), ResultAction::deliver);
  three_deadlines_with_a_counting(d, t0, 10, 1);
  EXPECT_EQ(d.counters().deadline_kept, 2u);
  EXPECT_EQ(d.counters().resent_deadline, 1u);
}

TEST_F(DispatcherTest, AFirstGenerationLongerThanSeveralDeadlinesStaysWhereItRuns) {
  // Before any episode time is measured, a share of 48 episodes of 0.3 s takes 14 s: four
  // deadlines pass, each with episodes finished. Nothing is sent twice, and neither worker is
  // demoted as mute for answering nothing yet.
  d.on_status(busy("a", 0, 0), t0);
  d.on_status(busy("b", 0, 0), t0);
  send_generation(d, 1, t0);
  auto t = t0;
  for (std::uint64_t deadline = 1; deadline <= 4; ++deadline) {
    t += milliseconds(3100);
    both_report_then_check(d, t, static_cast<std::uint32_t>(48 - 10 * deadline), 10 * deadline);
    EXPECT_TRUE(d.dispatch(t).empty());
  }
  EXPECT_EQ(d.counters().resent_deadline, 0u);
  EXPECT_EQ(d.counters().deadline_kept, 4u * 96u);
  EXPECT_EQ(d.counters().demotions, 0u);
}

TEST_F(DispatcherTest, AResultForACandidateRequeuedButNotYetResentIsDeliveredOnce) {
  // The defect: a worker paused past the loss deadline answers after its work was queued
  // again but before it went out; the candidate must be delivered once and never sent.
  d.on_status(worker("a", 1), t0);
  submit(1);
  d.dispatch(t0);
  d.check(t0 + milliseconds(2100));  // a lost; no other worker: candidate waits
  EXPECT_EQ(d.in_flight(), 1u);
  std::vector<double> weights;
  EXPECT_EQ(d.on_result("a", 1, false, 0.001, t0 + milliseconds(3000), &weights),
            ResultAction::deliver);
  EXPECT_EQ(weights, std::vector<double>{1.0});
  d.on_status(worker("b", 1), t0 + milliseconds(3000));
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(3000)).empty());
  EXPECT_EQ(d.on_result("a", 1, false, 0.001, t0 + milliseconds(3001)), ResultAction::drop);
  EXPECT_EQ(d.counters().dropped_duplicate, 1u);
}

TEST_F(DispatcherTest, LateDuplicatesAreRecognisedLongAfterTheirDeliveryWithBoundedMemory) {
  // 70000 delivered candidates: more than the delivered ids it keeps one by one. A late copy
  // of the first still counts as a duplicate, an id above every one sent as unknown.
  d.on_status(worker("a", 64), t0);
  std::uint64_t next = 1;
  auto t = t0;
  while (next <= 70000) {
    for (int i = 0; i < 64; ++i, ++next) d.submit(next, {double(next)});
    for (const Batch& b : d.dispatch(t)) {
      for (const Send& s : b.sends) {
        ASSERT_EQ(d.on_result("a", s.candidate, false, 0.001, t), ResultAction::deliver);
      }
    }
    t += microseconds(100);
    d.on_status(worker("a", 64), t);
  }
  EXPECT_EQ(d.in_flight(), 0u);
  EXPECT_LT(d.remembered_deliveries(), 70000u);
  EXPECT_EQ(d.on_result("a", 1, false, 0.001, t), ResultAction::drop);
  EXPECT_EQ(d.on_result("a", 69999, false, 0.001, t), ResultAction::drop);
  EXPECT_EQ(d.counters().dropped_duplicate, 2u);
  EXPECT_EQ(d.on_result("a", next + 1000, false, 0.001, t), ResultAction::drop);
  EXPECT_EQ(d.counters().dropped_unknown, 1u);
}

TEST_F(DispatcherTest, ResultsFromWorkersNeverAddressedAndUnknownIdsAreDropped) {
  d.on_status(worker("a", 1), t0);
  submit(1);
  d.dispatch(t0);
  EXPECT_EQ(d.on_result("forger", 1, false, 0.001, t0), ResultAction::drop);
  EXPECT_EQ(d.counters().dropped_unaddressed, 1u);
  EXPECT_EQ(d.on_result("a", 99, false, 0.001, t0), ResultAction::drop);
  EXPECT_EQ(d.counters().dropped_unknown, 1u);
  EXPECT_EQ(d.on_result("a", 1, false, 0.001, t0), ResultAction::deliver);
}

TEST_F(DispatcherTest, NotReadyIsRetriedWithoutCountingAnAttemptThenGivenUp) {
  d.on_status(worker("a", 1), t0);
  submit(1);
  d.dispatch(t0);
  EXPECT_EQ(d.on_result("a", 1, true, 0.0, t0 + milliseconds(5)), ResultAction::retry);
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(50)).empty());  // a rests 0.1 s
  const auto again = d.dispatch(t0 + milliseconds(200));
  ASSERT_EQ(total_sends(again), 1u);
  EXPECT_EQ(again[0].sends[0].attempt, 1u);
  EXPECT_EQ(d.on_result("a", 1, true, 0.0, t0 + std::chrono::seconds(61)), ResultAction::give_up);
  EXPECT_EQ(d.in_flight(), 0u);
}

TEST_F(DispatcherTest, AWorkerThatNeverAnswersIsDemoted) {
  // A fake worker whose id sorts first must not stall learning.
  d.on_status(worker("a-fake", 1), t0);
  d.on_status(worker("b-real", 1), t0);
  submit(2);
  d.dispatch(t0);
  auto t = t0;
  for (int round = 0; round < 3; ++round) {
    t += milliseconds(3100);
    d.on_status(worker("a-fake", 1), t);
    d.on_status(worker("b-real", 1), t);
    d.check(t);
    d.dispatch(t);
    const auto* where = d.sent_to(1);
    ASSERT_NE(where, nullptr);
  }
  EXPECT_GE(d.counters().demotions, 1u);
  // Once demoted, everything goes to the real worker.
  d.on_result("b-real", 2, false, 0.001, t);
  submit(0);
  d.submit(3, {3.0});
  for (const auto& b : d.dispatch(t)) EXPECT_EQ(b.worker, "b-real");
}

TEST_F(DispatcherTest, AnnouncedSlotsAreCapped) {
  d.on_status(worker("greedy", 100000), t0);
  EXPECT_LE(d.capacity("greedy"), 64u + 32u);
}

TEST(DispatcherRecorders, TheFirstRequestWaitsForKnownRecordersBounded) {
  DispatcherOptions o;
  o.recorder_wait_s = 3.0;
  const auto t0 = Clock::now();
  Dispatcher d(o, t0);
  d.on_status(WorkerAnnouncement{"logger-1", "logger", "idle", 0, false}, t0);
  d.on_status(worker("w", 1), t0);
  d.submit(1, {1.0});
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(100)).empty());
  d.on_status(WorkerAnnouncement{"logger-1", "logger", "idle", 0, true}, t0 + milliseconds(200));
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(400)).empty());  // discovery not quiet for 0.5 s yet
  EXPECT_EQ(total_sends(d.dispatch(t0 + milliseconds(500))), 1u);

  Dispatcher late(o, t0);  // a logger that never confirms delays the start by 3 s at most
  late.on_status(WorkerAnnouncement{"logger-2", "logger", "idle", 0, false}, t0);
  late.on_status(worker("w", 1), t0);
  late.submit(1, {1.0});
  EXPECT_TRUE(late.dispatch(t0 + milliseconds(2900)).empty());
  EXPECT_EQ(total_sends(late.dispatch(t0 + milliseconds(3100))), 1u);
}

// The race the rule above missed: the learner knew a worker and no recorder yet, so it had no
// recorder to wait for. A recorder discovered during the quiet spell is waited for.
TEST(DispatcherRecorders, TheFirstRequestWaitsForDiscoveryToSettle) {
  DispatcherOptions o;
  o.recorder_wait_s = 3.0;
  o.discovery_quiet_s = 0.5;
  const auto t0 = Clock::now();
  Dispatcher d(o, t0);
  d.on_status(worker("w", 1), t0 + milliseconds(100));
  d.submit(1, {1.0});
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(400)).empty());
  d.on_discovery(t0 + milliseconds(450));  // a participant, not identified yet
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(700)).empty());  // 0.25 s after it: not quiet yet
  d.on_status(WorkerAnnouncement{"logger-1", "logger", "idle", 0, false}, t0 + milliseconds(800));
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(1400)).empty());  // quiet, but the logger has not confirmed
  d.on_status(WorkerAnnouncement{"logger-1", "logger", "idle", 0, true}, t0 + milliseconds(1500));
  EXPECT_EQ(total_sends(d.dispatch(t0 + milliseconds(1500))), 1u);

  // Discovery that never settles (a busy network) delays the start by recorder_wait_s at most.
  Dispatcher busy(o, t0);
  busy.on_status(worker("w", 1), t0);
  busy.submit(1, {1.0});
  for (int ms = 0; ms < 3000; ms += 100) {
    busy.on_discovery(t0 + milliseconds(ms));
    EXPECT_TRUE(busy.dispatch(t0 + milliseconds(ms)).empty()) << ms;
  }
  EXPECT_EQ(total_sends(busy.dispatch(t0 + milliseconds(3000))), 1u);

  // After the first request, discovery no longer holds anything back.
  busy.submit(2, {2.0});
  busy.on_discovery(t0 + milliseconds(3001));
  busy.on_status(worker("w2", 1), t0 + milliseconds(3001));
  EXPECT_EQ(total_sends(busy.dispatch(t0 + milliseconds(3001))), 1u);
}

}  // namespace
}  // namespace imp::learn

namespace imp::learn {
namespace {

TEST_F(DispatcherTest, AChecksAvoidedWorkersAreSkippedWithoutBlockingTheQueue) {
  d.on_status(worker("w1", 1), t0);
  d.submit(100, {1.0}, {"w1"});  // a check of w1's result: only another worker may run it
  d.submit(1, {2.0});
  auto batches = d.dispatch(t0);
  ASSERT_EQ(batches.size(), 1u);
  ASSERT_EQ(batches[0].sends.size(), 1u);
  EXPECT_EQ(batches[0].sends[0].candidate, 1u);  // not stuck behind the check
  EXPECT_FALSE(d.has_worker_outside({"w1"}));
  d.on_status(worker("w2", 1, false), t0);  // known, not confirmed yet: a check waits for it
  EXPECT_TRUE(d.has_worker_outside({"w1"}));
  EXPECT_TRUE(d.dispatch(t0).empty());
  EXPECT_TRUE(d.take_unplaceable(t0 + milliseconds(1000), 0.5).empty());  // not past the wait yet
  d.on_status(worker("w2", 1), t0);
  batches = d.dispatch(t0);
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_EQ(batches[0].worker, "w2");
  EXPECT_EQ(batches[0].sends.at(0).candidate, 100u);
}

TEST_F(DispatcherTest, ADistrustedWorkerIsDroppedAndItsWorkSentElsewhere) {
  d.on_status(worker("rogue", 1), t0);
  d.on_status(worker("w2", 1), t0);
  submit(2);
  const auto first = d.dispatch(t0);
  ASSERT_EQ(total_sends(first), 2u);
  d.distrust("rogue");
  EXPECT_EQ(d.live_workers(), 1u);
  d.on_status(worker("rogue", 4), t0);  // its statuses no longer count
  EXPECT_EQ(d.live_workers(), 1u);
  std::vector<double> w;
  const std::uint64_t rogues = first[0].worker == "rogue" ? first[0].sends[0].candidate
                                                          : first[1].sends[0].candidate;
  EXPECT_EQ(d.on_result("rogue", rogues, false, 0.001, t0, &w), ResultAction::drop);
  EXPECT_EQ(d.counters().distrusted_results, 1u);
  // w2 finishes its own candidate, then gets the rogue's.
  const std::uint64_t w2s = rogues == 1 ? 2 : 1;
  EXPECT_EQ(d.on_result("w2", w2s, false, 0.001, t0, &w), ResultAction::deliver);
  const auto again = d.dispatch(t0);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].worker, "w2");
  EXPECT_EQ(again[0].sends.at(0).candidate, rogues);
}

TEST_F(DispatcherTest, ACheckWithNoOtherWorkerIsGivenBackAfterTheDeadline) {
  d.on_status(worker("w1", 1), t0);
  d.submit(100, {1.0}, {"w1"});
  EXPECT_TRUE(d.take_unplaceable(t0, 3.0).empty());
  EXPECT_TRUE(d.take_unplaceable(t0 + milliseconds(2000), 3.0).empty());
  const auto given = d.take_unplaceable(t0 + milliseconds(3500), 3.0);
  EXPECT_EQ(given, std::vector<std::uint64_t>{100});
  EXPECT_EQ(d.in_flight(), 0u);
  EXPECT_TRUE(d.dispatch(t0 + milliseconds(3500)).empty());
}

// A worker that announces itself but never confirms the handshake (a rogue's fake worker)
// held every new best's check for the whole wait: 300 evaluations took 101.8 s next to one
// (docs/security.md). After one check waited for it in vain, checks no longer wait for it,
// until it becomes usable.
TEST_F(DispatcherTest, AWorkerThatLetACheckWaitInVainIsNotWaitedForAgainUntilUsable) {
  d.on_status(worker("w1", 1), t0);
  d.on_status(worker("fake", 64, false), t0);  // announced, never confirmed
  EXPECT_TRUE(d.has_worker_outside({"w1"}));   // the first check waits for it
  d.submit(100, {1.0}, {"w1"});
  EXPECT_TRUE(d.take_unplaceable(t0 + milliseconds(1000), 3.0).empty());
  EXPECT_EQ(d.take_unplaceable(t0 + milliseconds(4500), 3.0), std::vector<std::uint64_t>{100});
  EXPECT_FALSE(d.has_worker_outside({"w1"}));  // the next best is not held for it
  d.on_status(worker("fake", 64, false), t0 + milliseconds(5000));
  EXPECT_FALSE(d.has_worker_outside({"w1"}));  // still unconfirmed: still not waited for
  d.on_status(worker("fake", 64), t0 + milliseconds(5500));  // it confirms after all
  EXPECT_TRUE(d.has_worker_outside({"w1"}));
}

TEST_F(DispatcherTest, ChecksNeverGoToHardwareWorkers) {
  d.on_status(worker("w1", 1), t0);
  d.on_status(WorkerAnnouncement{"arm", "hardware", "idle", 1, true}, t0);
  EXPECT_TRUE(d.is_hardware("arm"));
  EXPECT_FALSE(d.has_worker_outside({"w1"}));  // only the arm is left: no check possible
  d.submit(100, {1.0}, {"w1"});
  EXPECT_TRUE(d.dispatch(t0).empty());
  d.submit(1, {2.0});  // an ordinary candidate may go to the arm
  const auto batches = d.dispatch(t0);
  ASSERT_EQ(total_sends(batches), 1u);
  EXPECT_EQ(batches[0].sends[0].candidate, 1u);
}

// A speculation chain's candidates travel with their chain (Send::speculation), and the
// workers holding the chain's later candidates are found to be told of a success elsewhere.
TEST_F(DispatcherTest, SpeculativeCandidatesCarryTheirChainAndItsHoldersAreFound) {
  d.on_status(worker("w1", 1), t0);
  d.on_status(worker("w2", 1), t0);
  for (std::uint64_t i = 1; i <= 4; ++i) d.submit(i, {double(i)}, Speculation{9, 2.5, true});
  d.submit(5, {5.0});  // not speculative
  const auto batches = d.dispatch(t0);
  ASSERT_EQ(total_sends(batches), 4u);  // two workers, 1 slot + 1 ahead each
  std::map<std::uint64_t, std::string> holder;
  for (const auto& b : batches) {
    for (const auto& s : b.sends) {
      ASSERT_NE(s.speculation, nullptr);
      EXPECT_EQ(s.speculation->chain, 9u);
      EXPECT_EQ(s.speculation->beat, 2.5);
      holder[s.candidate] = b.worker;
    }
  }
  ASSERT_NE(d.speculation_of(1), nullptr);
  EXPECT_EQ(d.speculation_of(1)->chain, 9u);
  EXPECT_EQ(d.speculation_of(5)->chain, 0u);
  EXPECT_EQ(d.speculation_of(99), nullptr);
  // Candidate 1 did better on its worker: who else holds 2..4?
  const std::string w = holder.at(1), other = w == "w1" ? "w2" : "w1";
  EXPECT_EQ(d.chain_holders(9, 1, w), std::set<std::string>{other});
  EXPECT_TRUE(d.chain_holders(9, 4, w).empty()) << "nothing of the chain after 4";
  EXPECT_TRUE(d.chain_holders(8, 1, w).empty()) << "another chain";
  EXPECT_TRUE(d.chain_holders(0, 0, "").empty()) << "chain 0 is no chain";
}

// Past a chain's success its later candidates are moot: the chain's candidates in flight are
// capped at speculation_depth_factor times the length of the chains that ended (the ones that
// ran), but never below every worker's slots plus one queued.
TEST_F(DispatcherTest, AChainsCandidatesInFlightFollowTheMeasuredChainLength) {
  DispatcherOptions o = options();
  o.speculation_depth_factor = 2.0;
  // Instant episodes a millisecond's round trip away: the pipeline goes as deep as it can
  // (1 slot + max_ahead), as against the stub worker.
  auto instant_worker = [&](Dispatcher& fresh) {
    fresh.on_status(worker("w1", 1), t0);
    fresh.submit(100, {0.0});
    fresh.dispatch(t0);
    fresh.on_result("w1", 100, false, 0.0, t0 + milliseconds(1), nullptr, 0.0);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Dispatcher deep(o, t0);
  instant_worker(deep);
  const std::size_t deepest = 1u + o.max_ahead;
  EXPECT_EQ(deep.free_slots(), deepest);  // no chain has ended yet: no limit
  // Chain 1: 10 asked, 3 ran (the third did better), 7 answered moot (no run time).
  for (std::uint64_t i = 1; i <= 10; ++i) deep.submit(i, {double(i)}, Speculation{1, 0.0, true});
  ASSERT_EQ(total_sends(deep.dispatch(t0)), 10u);
  for (std::uint64_t i = 1; i <= 10; ++i) {
    ASSERT_EQ(deep.on_result("w1", i, false, i <= 3 ? 0.0 : nan, t0 + milliseconds(1), nullptr, 0.0),
              ResultAction::deliver);
  }
  // Chain 1 has not ended: still no limit, only the pipeline, which 7 moot answers of 11
  // deepened (MootAnswersDeepenThePipelineAtMostFourfold).
  EXPECT_GT(deep.capacity("w1"), deepest);
  EXPECT_EQ(deep.free_slots(), deep.capacity("w1"));
  deep.submit(11, {11.0}, Speculation{2, 1.0, true});  // chain 2 starts: chain 1 was 3 long
  EXPECT_EQ(deep.free_slots(), 5u);  // 2 x 3 in flight at most, one of them asked
  for (std::uint64_t i = 12; i <= 16; ++i) deep.submit(i, {double(i)}, Speculation{2, 1.0, true});
  EXPECT_EQ(deep.free_slots(), 0u);
  // A second worker raises the floor to 2 x (1 slot + 1 queued) = 4: below 6, no change.
  deep.on_status(worker("w2", 1), t0);
  EXPECT_EQ(deep.free_slots(), 0u);
  // Once one of chain 2's candidates is answered, one more of it may be asked.
  ASSERT_EQ(total_sends(deep.dispatch(t0)), 6u);
  const std::string holder = deep.sent_to(11) ? *deep.sent_to(11)->begin() : "";
  ASSERT_EQ(deep.on_result(holder, 11, false, 0.0, t0 + milliseconds(1), nullptr, 0.0),
            ResultAction::deliver);
  EXPECT_EQ(deep.free_slots(), 1u);
  // Without the limit the pipelines decide.
  o.speculation_depth_factor = 0.0;
  Dispatcher unlimited(o, t0);
  instant_worker(unlimited);
  for (std::uint64_t i = 1; i <= 2; ++i) unlimited.submit(i, {double(i)}, Speculation{1, 0.0, true});
  unlimited.dispatch(t0);
  unlimited.on_result("w1", 1, false, 0.0, t0 + milliseconds(1), nullptr, 0.0);
  unlimited.on_result("w1", 2, false, 0.0, t0 + milliseconds(1), nullptr, 0.0);
  unlimited.submit(3, {3.0}, Speculation{2, 0.0, true});
  EXPECT_EQ(unlimited.free_slots(), deepest - 1);
}

}  // namespace
}  // namespace imp::learn
