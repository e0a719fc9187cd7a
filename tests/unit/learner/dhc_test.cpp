// Dynamic Hill Climbing: optimum, bounds, budget, parallel asks, out-of-order tells,
// save/restore.
#include "imp/learner/dhc.hpp"
#include "optimizer_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <set>

namespace imp::learn {
namespace {

double sphere(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return s;
}

double rosenbrock(const std::vector<double>& x) {
  return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
}

using test::box;

TEST(Dhc, ReachesTheSphereOptimumInTenDimensions) {
  auto dhc = make_dhc(box(10, -5.12, 5.12, 20000));
  run_sequential(*dhc, sphere);
  // Measured here: below 1e-6 after about 700 evaluations, ~1e-12 at the end of the first climb.
  EXPECT_LT(dhc->best_value(), 1e-6);
  EXPECT_EQ(dhc->best_x().size(), 10u);
}

TEST(Dhc, StopsAtTheTargetAndWithinTheBudget) {
  OptimizerSettings s = box(3, -5.12, 5.12, 100000);
  s.target = 1e-3;
  auto dhc = make_dhc(s);
  run_sequential(*dhc, sphere);
  EXPECT_LE(dhc->best_value(), 1e-3);
  EXPECT_LT(dhc->progress().evaluations, 1000u);

  auto small = make_dhc(box(3, -5.12, 5.12, 37));
  std::size_t calls = 0;
  run_sequential(*small, [&](const std::vector<double>& x) { return ++calls, sphere(x); });
  EXPECT_EQ(calls, 37u);
  EXPECT_TRUE(small->done());
}

TEST(Dhc, MaximisesWhenAsked) {
  OptimizerSettings s = box(2, -1.0, 1.0, 3000);
  s.goal = Goal::maximize;
  auto dhc = make_dhc(s);
  run_sequential(*dhc, [](const std::vector<double>& x) { return 5.0 - sphere(x); });
  EXPECT_NEAR(dhc->best_value(), 5.0, 1e-9);
}

TEST(Dhc, NeverLeavesTheBounds) {
  // The optimum is the corner (lower bound in every coordinate): steps keep pushing outward.
  OptimizerSettings s = box(4, -0.3, 2.0, 3000);
  s.lower[2] = 1.0;
  auto dhc = make_dhc(s);
  std::size_t outside = 0;
  run_sequential(*dhc, [&](const std::vector<double>& x) {
    for (std::size_t i = 0; i < x.size(); ++i) outside += x[i] < s.lower[i] || x[i] > s.upper[i];
    double sum = 0.0;
    for (double v : x) sum += v;
    return sum;
  });
  EXPECT_EQ(outside, 0u);
  EXPECT_NEAR(dhc->best_value(), -0.3 * 3 + 1.0, 1e-9);
}

TEST(Dhc, TheDiagonalVectorFollowsTheRosenbrockValley) {
  auto dhc = make_dhc(box(2, -2.048, 2.048, 20000));
  run_sequential(*dhc, rosenbrock);
  EXPECT_LT(dhc->best_value(), 1e-6);
}

// Asks up to `width` candidates at once and answers them in reverse order.
nlohmann::json run_parallel(std::size_t width, std::size_t* asked = nullptr) {
  auto dhc = make_dhc(box(5, -2.048, 2.048, 2000, 7));
  std::vector<Candidate> batch;
  while (!dhc->done()) {
    batch.clear();
    while (batch.size() < width) {
      auto c = dhc->ask();
      if (!c) break;
      batch.push_back(*c);
    }
    if (batch.empty()) break;
    for (auto it = batch.rbegin(); it != batch.rend(); ++it) {
      std::vector<double> x = it->x;
      dhc->tell(it->id, rosenbrock({x[0], x[1]}) + sphere({x[2], x[3], x[4]}));
    }
  }
  if (asked) *asked = dhc->progress().evaluations_asked;
  nlohmann::json state = dhc->save();
  state.erase("next_id");  // ids and speculative asks differ by design; the run must not
  state.erase("asked");
  return state;
}

TEST(Dhc, ParallelAsksAndOutOfOrderTellsGiveTheSequentialRun) {
  std::size_t asked_parallel = 0;
  const nlohmann::json sequential = run_parallel(1);
  EXPECT_EQ(run_parallel(4, &asked_parallel), sequential);
  EXPECT_EQ(run_parallel(3), sequential);
  EXPECT_GT(asked_parallel, 2000u);  // it really speculated (and discarded some)
}

// The speculation chain of each ask: the asks made while earlier ones are pending share a
// chain and the current point's value; a success that moves the point starts a new chain.
// The worker-side rule (a later ask of a chain is moot once one before it beats the value)
// must only ever skip what DHC then discards.
TEST(Dhc, SpeculativeAsksCarryTheirChainAndOnlyDiscardedOnesWouldBeMoot) {
  auto dhc = make_dhc(box(3, -5.12, 5.12, 400));
  std::size_t moot_and_discarded = 0;
  while (!dhc->done()) {
    std::vector<Candidate> asked;
    while (asked.size() < 4) {
      auto c = dhc->ask();
      if (!c) break;
      asked.push_back(*c);
    }
    if (asked.empty()) break;
    for (std::size_t i = 1; i < asked.size(); ++i) {
      EXPECT_EQ(asked[i].speculation.chain, asked[0].speculation.chain);
      EXPECT_EQ(asked[i].speculation.beat, asked[0].speculation.beat);
      EXPECT_FALSE(asked[i].speculation.maximize) << "box() minimises";
    }
    EXPECT_NE(asked[0].speculation.chain, 0u);
    // What a worker running them in order would call moot: after the first one that beats.
    std::set<std::uint64_t> moot;
    bool beaten = false;
    for (const Candidate& c : asked) {
      if (beaten) moot.insert(c.id);
      beaten = beaten || sphere(c.x) < c.speculation.beat;
    }
    for (const Candidate& c : asked) {
      if (!moot.count(c.id)) dhc->tell(c.id, sphere(c.x));
    }
    auto resolved = dhc->take_resolved();
    ASSERT_TRUE(resolved.has_value());
    for (const Resolution& r : *resolved) {
      if (moot.count(r.id)) {
        EXPECT_FALSE(r.committed) << "candidate " << r.id << " was moot but committed";
        ++moot_and_discarded;
        moot.erase(r.id);
      }
    }
    EXPECT_TRUE(moot.empty()) << "a moot ask was left pending: DHC still needs its value";
    if (!moot.empty()) break;
  }
  EXPECT_GT(moot_and_discarded, 10u);
  EXPECT_EQ(dhc->progress().evaluations, 400u);
}

TEST(Dhc, SaveAndRestoreMidRunContinueIdentically) {
  const OptimizerSettings s = box(6, -5.12, 5.12, 3000, 3);
  auto f = [](const std::vector<double>& x) { return sphere(x) + std::cos(3.0 * x[0]); };
  auto whole = make_dhc(s);
  run_sequential(*whole, f);

  auto first = make_dhc(s);
  for (int k = 0; k < 1234; ++k) {
    auto c = first->ask();
    ASSERT_TRUE(c);
    first->tell(c->id, f(c->x));
  }
  first->ask();  // one candidate in flight at the checkpoint: asked again after restore
  const std::string saved = first->save().dump();
  auto resumed = make_dhc(s);
  resumed->restore(nlohmann::json::parse(saved));
  run_sequential(*resumed, f);
  EXPECT_EQ(resumed->best_x(), whole->best_x());
  EXPECT_EQ(resumed->best_value(), whole->best_value());
  nlohmann::json a = resumed->save(), b = whole->save();
  a.erase("next_id"), a.erase("asked"), b.erase("next_id"), b.erase("asked");
  EXPECT_EQ(a, b);
}

// A saved state is outside input (checkpoint.json): a count or index must be an integer in its
// type's range. nlohmann's get<std::size_t>() of 2.5 gave 2 and of 4.1e102 was undefined
// behaviour (found by fuzz_json_readers); now each is refused, naming its key.
TEST(Dhc, ASavedStateWithNonIntegerCountsIsRefusedNamingTheKey) {
  const OptimizerSettings s = box(3, -5.12, 5.12, 300, 3);
  auto f = [](const std::vector<double>& x) { return sphere(x); };
  auto first = make_dhc(s);
  for (int k = 0; k < 50; ++k) {
    auto c = first->ask();
    ASSERT_TRUE(c);
    first->tell(c->id, f(c->x));
  }
  const nlohmann::json good = first->save();
  make_dhc(s)->restore(good);  // as saved: fine
  const std::vector<std::pair<std::string, nlohmann::json>> bad = {
      {"evaluations", 2.5}, {"phase", 1.9}, {"dimension", 4.1e102}, {"asked", -1},
      {"next_id", 1e30}, {"last_success", 3.0e9}, {"restarts", "2"}};
  for (const auto& [key, value] : bad) {
    nlohmann::json j = good;
    j[key] = value;
    try {
      make_dhc(s)->restore(j);
      ADD_FAILURE() << key << " = " << value.dump() << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key == "dimension" ? "dimension" : key), std::string::npos)
          << key << ": " << e.what();
    }
  }
  nlohmann::json j = good;
  j["rng"][2] = 1.5;
  EXPECT_THROW(make_dhc(s)->restore(j), std::invalid_argument);
}

TEST(Dhc, SameSeedSameRunOtherSeedOtherRun) {
  auto run = [](std::uint64_t seed) {
    auto dhc = make_dhc(box(3, -5.12, 5.12, 500, seed));
    run_sequential(*dhc, [](const std::vector<double>& x) { return sphere(x) + std::sin(5 * x[1]); });
    return dhc->save();
  };
  EXPECT_EQ(run(11), run(11));
  EXPECT_NE(run(11), run(12));
}

TEST(Dhc, RejectsBadSettings) {
  OptimizerSettings s = box(2, 0.0, 1.0, 10);
  s.parameters = {{"initial_stepp", 0.1}};
  EXPECT_THROW(make_dhc(s), std::invalid_argument);
  s.parameters = {{"restart", "random"}};
  EXPECT_THROW(make_dhc(s), std::invalid_argument);
  s = box(2, 1.0, 0.0, 10);
  EXPECT_THROW(make_dhc(s), std::invalid_argument);
  s = box(2, 0.0, 1.0, 10);
  s.start = {0.5, 2.0};
  EXPECT_THROW(make_dhc(s), std::invalid_argument);
}

TEST(Dhc, LateAndDuplicateTellsAreIgnored) {
  auto dhc = make_dhc(box(2, -1.0, 1.0, 100));
  const auto start = dhc->ask();
  ASSERT_TRUE(start);
  EXPECT_FALSE(dhc->ask());  // nothing is speculated past a climb's start
  dhc->tell(start->id, 10.0);
  const auto a = dhc->ask();
  const auto b = dhc->ask();  // speculative: assumes a fails
  ASSERT_TRUE(a && b);
  dhc->tell(a->id, -1.0);  // a success: b's speculation is discarded
  EXPECT_NO_THROW(dhc->tell(b->id, 0.0));
  EXPECT_NO_THROW(dhc->tell(a->id, 5.0));  // duplicate of a committed result
  EXPECT_EQ(dhc->progress().evaluations, 2u);
  EXPECT_EQ(dhc->best_value(), -1.0);
  EXPECT_THROW(dhc->tell(b->id + 100, 0.0), std::invalid_argument);
}

TEST(Dhc, NonFiniteValuesAreTheWorst) {
  auto dhc = make_dhc(box(2, -1.0, 1.0, 500));
  run_sequential(*dhc, [](const std::vector<double>& x) {
    return x[0] > 0.5 ? std::nan("") : sphere(x);
  });
  EXPECT_LT(dhc->best_value(), 1e-6);
}

}  // namespace
}  // namespace imp::learn
