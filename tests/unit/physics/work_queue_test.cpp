// The worker's queue (physics::WorkQueue) and catalog: fairness (between sources, then
// learners), no head-of-line blocking on
// an unknown scene, bounds, freeing, restarts of a learner; the weight bound and not_ready
// answers of the EpisodeWorker.
#include "imp/physics/episode_worker.hpp"
#include "imp/physics/work_queue.hpp"

#include <gtest/gtest.h>

#include <map>
#include <thread>

namespace imp::physics {
namespace {

using std::chrono::milliseconds;

WorkItem item(const std::string& learner, std::uint64_t candidate, std::uint64_t incarnation = 1,
              const std::string& source = "") {
  WorkItem i;
  i.source = source;
  i.learner_id = learner;
  i.candidate = candidate;
  i.incarnation = incarnation;
  return i;
}

TEST(WorkQueue, LearnersAreServedRoundRobin) {
  WorkQueue q;
  for (std::uint64_t c = 1; c <= 3; ++c) ASSERT_TRUE(q.push(item("a", c), true));
  ASSERT_TRUE(q.push(item("b", 10), true));
  WorkItem out;
  std::vector<std::string> order;
  while (q.pop(out, milliseconds(0))) order.push_back(out.learner_id);
  EXPECT_EQ(order, (std::vector<std::string>{"a", "b", "a", "a"}));
  EXPECT_EQ(q.learners(), 0u);  // emptied queues are freed
}

TEST(WorkQueue, AnItemWaitingForItsSceneDoesNotBlockOthers) {
  WorkQueue q({4096, 64, milliseconds(3000)});
  const auto t0 = WorkQueue::Clock::now();
  ASSERT_TRUE(q.push(item("a", 1), false, t0));  // unknown scene: parked
  ASSERT_TRUE(q.push(item("b", 2), true, t0));
  WorkItem out;
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  EXPECT_EQ(out.candidate, 2u);
  EXPECT_FALSE(q.pop(out, milliseconds(0)));
  // Still missing after the grace period: handed back to be answered not_ready.
  const auto never = [](const WorkItem&) { return false; };
  EXPECT_TRUE(q.recheck(never, t0 + milliseconds(100)).empty());
  const auto expired = q.recheck(never, t0 + milliseconds(3000));
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0].candidate, 1u);
  EXPECT_EQ(q.size(), 0u);
}

TEST(WorkQueue, AParkedItemRunsOnceItsInputsArrive) {
  WorkQueue q;
  ASSERT_TRUE(q.push(item("a", 1), false));
  EXPECT_TRUE(q.recheck([](const WorkItem&) { return true; }).empty());
  WorkItem out;
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  EXPECT_EQ(out.candidate, 1u);
}

TEST(WorkQueue, BoundedPerLearnerAndInLearners) {
  WorkQueue q({2, 2, milliseconds(3000)});
  EXPECT_TRUE(q.push(item("a", 1), true));
  EXPECT_TRUE(q.push(item("a", 2), false));
  EXPECT_FALSE(q.push(item("a", 3), true));  // a holds 2 (one parked)
  EXPECT_TRUE(q.push(item("b", 4), true));
  EXPECT_FALSE(q.push(item("c", 5), true));  // 2 learners queued
  EXPECT_EQ(q.size(), 3u);
}

TEST(WorkQueue, AnOldIncarnationsItemsAreDropped) {
  WorkQueue q;
  ASSERT_TRUE(q.push(item("a", 1, 100), true));
  ASSERT_TRUE(q.push(item("a", 2, 100), false));
  ASSERT_TRUE(q.push(item("a", 1, 200), true));
  EXPECT_EQ(q.drop_learner("", "a", 200), 2u);
  WorkItem out;
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  EXPECT_EQ(out.incarnation, 200u);
  EXPECT_FALSE(q.pop(out, milliseconds(0)));
}

TEST(WorkQueue, AFloodingSourceWithFiftyLearnerIdsGetsOneSourcesShare) {
  // Sharing by source, not what a slot does once the learner drained its queue (without a
  // light window the flood gets the idle slots at once).
  WorkQueueLimits limits;
  limits.light_window = milliseconds(0);
  WorkQueue q(limits);
  // One participant spoofing 50 learner ids, 40 items each, queued before the real learner's.
  for (int l = 0; l < 50; ++l) {
    for (std::uint64_t c = 0; c < 40; ++c) {
      ASSERT_TRUE(q.push(item("spoof-" + std::to_string(l), c, 1, "flooder"), true));
    }
  }
  for (std::uint64_t c = 0; c < 100; ++c) ASSERT_TRUE(q.push(item("real", c, 1, "learner"), true));
  WorkItem out;
  std::size_t real = 0, flood = 0;
  for (int n = 0; n < 200; ++n) {
    ASSERT_TRUE(q.pop(out, milliseconds(0)));
    (out.source == "learner" ? real : flood) += 1;
  }
  // Round-robin by learner id would have given the real learner 200/51, about 4 turns.
  EXPECT_EQ(real, 100u);
  EXPECT_EQ(flood, 100u);
  // Within the flooding source its learners take turns: 100 pops went to 50 distinct ids.
  EXPECT_EQ(q.sources(), 1u);
  EXPECT_EQ(q.learners(), 50u);
}

TEST(WorkQueue, TheSourceWithTheFewestQueuedGoesFirstAndEachServesItsLearnersRoundRobin) {
  WorkQueue q;
  ASSERT_TRUE(q.push(item("a", 1, 1, "s1"), true));
  ASSERT_TRUE(q.push(item("a", 2, 1, "s1"), true));
  ASSERT_TRUE(q.push(item("b", 3, 1, "s1"), true));
  ASSERT_TRUE(q.push(item("c", 4, 1, "s2"), true));
  WorkItem out;
  std::vector<std::uint64_t> order;
  while (q.pop(out, milliseconds(0))) order.push_back(out.candidate);
  // s2 holds one item, s1 three: s2 first; then s1's learners a, b, a in turn.
  EXPECT_EQ(order, (std::vector<std::uint64_t>{4, 1, 3, 2}));
  EXPECT_EQ(q.sources(), 0u);  // emptied sources are freed
}

// A learner keeps a request at the worker; a flood keeps thousands. The learner's next item is
// taken as soon as it is there, except on every fourth pop, a round-robin turn, which the two
// sources share: the flood gets an eighth of the worker instead of the half that plain
// round-robin gave it.
TEST(WorkQueue, ALearnerWaitingWithOneItemGoesBeforeAFloodsBacklogButTheFloodKeepsAnEighth) {
  WorkQueue q;
  for (std::uint64_t c = 0; c < 1000; ++c) ASSERT_TRUE(q.push(item("spoof", c, 1, "flooder"), true));
  ASSERT_TRUE(q.push(item("real", 0, 1, "learner"), true));
  WorkItem out;
  std::size_t flood = 0;
  for (std::uint64_t n = 1; n <= 100; ++n) {
    ASSERT_TRUE(q.pop(out, milliseconds(0)));
    if (out.source == "learner") {
      ASSERT_TRUE(q.push(item("real", n, 1, "learner"), true));  // its next request arrives
    } else {
      ++flood;
    }
  }
  EXPECT_EQ(flood, 13u);  // pops 4, 12, 20, ..., 100
}

// A source holding more than the protocol lets learners hold at a worker (over_asking) gives
// its round-robin turns to the others but one in over_asking_turn_every, and still runs
// whenever nobody else has work.
TEST(WorkQueue, AnOverAskingSourceGetsOneRoundRobinTurnInSixteenAndTheIdleTime) {
  WorkQueueLimits limits;  // over_asking 1024, a turn in 16 of its round-robin turns: 1 pop in 64
  limits.light_window = milliseconds(100);
  limits.over_asking_hold = std::chrono::microseconds(100);
  WorkQueue q(limits);
  for (std::uint64_t c = 0; c < 2000; ++c) ASSERT_TRUE(q.push(item("spoof", c, 1, "flooder"), true));
  ASSERT_TRUE(q.push(item("real", 0, 1, "learner"), true));
  WorkItem out;
  std::size_t flood = 0;
  for (std::uint64_t n = 1; n <= 128; ++n) {
    ASSERT_TRUE(q.pop(out, milliseconds(0)));
    if (out.source == "learner") {
      ASSERT_TRUE(q.push(item("real", n, 1, "learner"), true));
    } else {
      ++flood;
    }
  }
  EXPECT_EQ(flood, 2u);  // pops 64 and 128 (1000 queued items got 16: an eighth)
  ASSERT_TRUE(q.pop(out, milliseconds(0)));  // the learner's last item (pop 129)
  EXPECT_EQ(out.source, "learner");
  // Nobody else has work, but the learner was served just now: the slot stays idle rather
  // than run the flood beside it, but for the flood's own turn (pop 192).
  std::size_t idle = 0;
  for (std::uint64_t n = 130; n <= 192; ++n) {
    if (q.pop(out, milliseconds(0))) {
      EXPECT_EQ(out.source, "flooder");
      EXPECT_EQ(n, 192u) << "the flood ran on a pop that was not its turn";
    } else {
      ++idle;
    }
  }
  EXPECT_EQ(idle, 62u);
  // The learner quiet past light_window: the idle slots go to the over-asking source.
  std::this_thread::sleep_for(milliseconds(150));
  for (int n = 0; n < 10; ++n) {
    ASSERT_TRUE(q.pop(out, milliseconds(0)));
    EXPECT_EQ(out.source, "flooder");
  }
}

// Two sources that always have a little queued cannot shut out one with a long backlog (a
// population method's generation): it still gets its share of the round-robin turns.
TEST(WorkQueue, ALongBacklogIsNotShutOutBySourcesThatAlwaysHaveALittleQueued) {
  WorkQueue q;
  for (std::uint64_t c = 0; c < 50; ++c) ASSERT_TRUE(q.push(item("cmaes", c, 1, "population"), true));
  ASSERT_TRUE(q.push(item("dhc-a", 0, 1, "a"), true));
  ASSERT_TRUE(q.push(item("dhc-b", 0, 1, "b"), true));
  WorkItem out;
  std::size_t population = 0;
  for (std::uint64_t n = 1; n <= 120; ++n) {
    ASSERT_TRUE(q.pop(out, milliseconds(0)));
    if (out.source == "population") {
      ++population;
    } else {
      ASSERT_TRUE(q.push(item(out.learner_id, n, 1, out.source), true));
    }
  }
  EXPECT_EQ(population, 10u);  // one round-robin turn in three: every 12th pop
}

// The learner's next request comes a round trip after its result: in front of a flood's
// backlog the queue waits for it (up to light_hold) instead of running a flood episode first.
TEST(WorkQueue, InFrontOfABacklogItWaitsForALightSourcesNextItem) {
  WorkQueueLimits limits;
  limits.light_hold = std::chrono::seconds(5);  // far longer than the push below takes
  WorkQueue q(limits);
  for (std::uint64_t c = 0; c < 100; ++c) ASSERT_TRUE(q.push(item("spoof", c, 1, "flooder"), true));
  ASSERT_TRUE(q.push(item("real", 0, 1, "learner"), true));
  WorkItem out;
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  ASSERT_EQ(out.source, "learner");  // served: now a light source awaited
  std::thread next([&] {
    std::this_thread::sleep_for(milliseconds(20));
    q.push(item("real", 1, 1, "learner"), true);
  });
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  next.join();
  EXPECT_EQ(out.source, "learner");
  EXPECT_EQ(out.candidate, 1u);
}

// Waits that never see a light source come back (a learner far away: its next request is a
// long round trip off) stop, but for probes: the flood is then served at once.
TEST(WorkQueue, WaitsThatNeverSeeALightSourceComeBackStop) {
  WorkQueueLimits limits;
  limits.light_hold = milliseconds(10);
  WorkQueue q(limits);
  for (std::uint64_t c = 0; c < 200; ++c) ASSERT_TRUE(q.push(item("spoof", c, 1, "flooder"), true));
  ASSERT_TRUE(q.push(item("real", 0, 1, "learner"), true));
  WorkItem out;
  ASSERT_TRUE(q.pop(out, milliseconds(0)));  // pop 1
  ASSERT_EQ(out.source, "learner");
  // 40 pops while the learner does not come back: 30 of them would wait (fewest-first turns).
  for (int i = 0; i < 40; ++i) {
    ASSERT_TRUE(q.pop(out, milliseconds(0)));
    ASSERT_EQ(out.source, "flooder");
  }
  // Pop 42: a fewest-first turn that is no probe. Its item comes 3 ms later, within the hold
  // that the queue would have waited before.
  std::thread next([&] {
    std::this_thread::sleep_for(milliseconds(3));
    q.push(item("real", 1, 1, "learner"), true);
  });
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  next.join();
  EXPECT_EQ(out.source, "flooder");
}

// A light source that has been quiet longer than light_window is no longer waited for.
TEST(WorkQueue, ALightSourceQuietPastItsWindowIsNotWaitedFor) {
  WorkQueueLimits limits;
  limits.light_hold = std::chrono::seconds(5);
  limits.light_window = milliseconds(0);
  WorkQueue q(limits);
  for (std::uint64_t c = 0; c < 100; ++c) ASSERT_TRUE(q.push(item("spoof", c, 1, "flooder"), true));
  ASSERT_TRUE(q.push(item("real", 0, 1, "learner"), true));
  WorkItem out;
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  ASSERT_EQ(out.source, "learner");
  std::this_thread::sleep_for(milliseconds(2));
  std::thread next([&] {
    std::this_thread::sleep_for(milliseconds(200));
    q.push(item("real", 1, 1, "learner"), true);
  });
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  next.join();
  EXPECT_EQ(out.source, "flooder");
}

TEST(WorkQueue, BoundedPerSourceInSourcesAndInAll) {
  WorkQueueLimits limits;
  limits.max_per_source = 3;
  limits.max_sources = 2;
  limits.max_items = 5;
  WorkQueue q(limits);
  for (std::uint64_t c = 0; c < 3; ++c) EXPECT_TRUE(q.push(item("l" + std::to_string(c), c, 1, "s1"), true));
  EXPECT_FALSE(q.push(item("another", 9, 1, "s1"), true));  // s1 holds 3 with 3 learner ids
  EXPECT_TRUE(q.push(item("a", 10, 1, "s2"), false));        // parked items count too
  EXPECT_FALSE(q.push(item("a", 11, 1, "s3"), true));        // 2 sources
  EXPECT_TRUE(q.push(item("a", 12, 1, "s2"), true));
  EXPECT_FALSE(q.push(item("b", 13, 1, "s2"), true));        // 5 items in all
  EXPECT_EQ(q.size(), 5u);
  WorkItem out;
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  EXPECT_TRUE(q.push(item("b", 13, 1, "s2"), true));  // a slot freed
}

// A flooder that filled the whole queue cannot shut a newcomer out: the newcomer takes the
// flooder's newest items until both hold the same share.
TEST(WorkQueue, AFullQueueMakesRoomForASmallerSourceByEvictingTheLargestsNewest) {
  WorkQueueLimits limits;
  limits.max_items = 6;
  limits.max_per_source = 6;
  WorkQueue q(limits);
  for (std::uint64_t c = 1; c <= 6; ++c) ASSERT_TRUE(q.push(item("f" + std::to_string(c % 2), c, 1, "flood"), true));
  EXPECT_FALSE(q.admits("flood", "f0", 1));  // the flooder itself: full
  EXPECT_TRUE(q.admits("real", "a", 1));
  std::vector<WorkItem> evicted;
  EXPECT_TRUE(q.push(item("a", 100, 1, "real"), true, WorkQueue::Clock::now(), &evicted));
  EXPECT_TRUE(q.push(item("a", 101, 1, "real"), true, WorkQueue::Clock::now(), &evicted));
  EXPECT_TRUE(q.push(item("a", 102, 1, "real"), true, WorkQueue::Clock::now(), &evicted));
  EXPECT_FALSE(q.admits("real", "a", 1));  // 3 and 3: a fair share each
  EXPECT_FALSE(q.push(item("a", 103, 1, "real"), true, WorkQueue::Clock::now(), &evicted));
  ASSERT_EQ(evicted.size(), 3u);
  for (const WorkItem& e : evicted) EXPECT_EQ(e.source, "flood");
  EXPECT_EQ(evicted[0].candidate, 6u);  // the newest of the longest learner queue first
  EXPECT_EQ(q.size(), 6u);
  // What is left: the flooder's three oldest and the newcomer's three, served in turns.
  std::map<std::string, int> served;
  WorkItem out;
  while (q.pop(out, milliseconds(0))) ++served[out.source];
  EXPECT_EQ(served["flood"], 3);
  EXPECT_EQ(served["real"], 3);
  EXPECT_EQ(q.sources(), 0u);
}

TEST(WorkQueue, AdmitsChecksAWholeRequestAgainstTheLimits) {
  WorkQueueLimits limits;
  limits.max_per_learner = 4;
  limits.max_per_source = 6;
  limits.max_learners = 2;
  WorkQueue q(limits);
  EXPECT_TRUE(q.admits("s", "a", 4));
  EXPECT_FALSE(q.admits("s", "a", 5));
  for (std::uint64_t c = 0; c < 4; ++c) ASSERT_TRUE(q.push(item("a", c, 1, "s"), true));
  EXPECT_FALSE(q.admits("s", "a", 1));
  EXPECT_TRUE(q.admits("s", "b", 2));
  EXPECT_FALSE(q.admits("s", "b", 3));  // 6 per source
  ASSERT_TRUE(q.push(item("b", 9, 1, "s"), true));
  EXPECT_FALSE(q.admits("s", "c", 1));  // 2 learners per source
}

TEST(WorkQueue, AnotherSourceNamingTheSameLearnerCannotDropItsItems) {
  WorkQueue q;
  ASSERT_TRUE(q.push(item("a", 1, 100, "real"), true));
  EXPECT_EQ(q.drop_learner("forger", "a", UINT64_MAX), 0u);
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.drop_learner("real", "a", 200), 1u);
  EXPECT_EQ(q.size(), 0u);
  EXPECT_EQ(q.sources(), 0u);
}

TEST(WorkQueue, ASourceThatLeftIsFreed) {
  WorkQueue q;
  ASSERT_TRUE(q.push(item("a", 1, 1, "gone"), true));
  ASSERT_TRUE(q.push(item("b", 2, 1, "gone"), false));
  ASSERT_TRUE(q.push(item("c", 3, 1, "here"), true));
  const auto dropped = q.drop_absent([](const std::string& s) { return s == "here"; });
  EXPECT_EQ(dropped, (std::vector<std::string>{"gone"}));
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.sources(), 1u);
  WorkItem out;
  ASSERT_TRUE(q.pop(out, milliseconds(0)));
  EXPECT_EQ(out.candidate, 3u);
  EXPECT_FALSE(q.pop(out, milliseconds(0)));
  EXPECT_TRUE(q.recheck([](const WorkItem&) { return true; }).empty());  // nothing parked left
}

// An idle slot polls for the next item before it sleeps (WorkQueueLimits::idle_spin): a poll
// finds an item pushed meanwhile, and once polls keep finding nothing only one pop in
// idle_spin_probe_every polls.
TEST(WorkQueue, IdlePollsFindItemsAndAreMadeOnlyNowAndThenOnceTheyDoNotPay) {
  WorkQueueLimits limits;
  limits.idle_spin = std::chrono::microseconds(2000);
  limits.idle_spin_probe_every = 8;
  WorkQueue q(limits);
  WorkItem out;
  // Nothing comes: each pop polls (and then waits) in vain until the polls' success rate
  // (from 1, x0.9 per miss) is below 0.2 after 16 misses; then one pop in 8 polls.
  for (int i = 0; i < 16 + 32; ++i) ASSERT_FALSE(q.pop(out, milliseconds(1)));
  EXPECT_EQ(q.idle_spin_counts().polls, 16u + 32u / 8u);
  EXPECT_EQ(q.idle_spin_counts().found, 0u);
  // Without polls the queue works as before.
  WorkQueue plain;
  ASSERT_FALSE(plain.pop(out, milliseconds(1)));
  EXPECT_EQ(plain.idle_spin_counts().polls, 0u);
  // A poll that an item ends: pushed from another thread while a pop polls (a long window,
  // so that the push lands inside it however slow the machine).
  WorkQueueLimits patient = limits;
  patient.idle_spin = std::chrono::microseconds(2000000);
  WorkQueue p(patient);
  std::thread pusher([&] {
    std::this_thread::sleep_for(milliseconds(20));
    p.push(item("a", 7), true);
  });
  ASSERT_TRUE(p.pop(out, milliseconds(5000)));
  pusher.join();
  EXPECT_EQ(out.candidate, 7u);
  EXPECT_EQ(p.idle_spin_counts().polls, 1u);
  EXPECT_EQ(p.idle_spin_counts().found, 1u);
}

TEST(WorkerCatalog, RejectsAPolicyWhoseHashDoesNotMatchAndReportsWhatIsMissing) {
  WorkerCatalog c;
  EXPECT_NE(c.add_policy("0000000000000000", "{}"), "");
  WorkItem i = item("a", 1);
  i.scene_hash = "s";
  i.policy_hash = "p";
  i.trajectory_id = "t";
  EXPECT_EQ(c.missing(i), "unknown scene s, unknown policy p, unknown trajectory t");
  EpisodeWorker w(c);
  const WorkResult r = w.run(i);
  EXPECT_EQ(r.status, WorkStatus::not_ready);
  EXPECT_TRUE(std::isnan(r.value));
}

}  // namespace
}  // namespace imp::physics
