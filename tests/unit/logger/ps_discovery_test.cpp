// What `imp ps` decides without DDS: when discovery of the present services is complete
// (DiscoveryWait), how sample strings are made printable, and its --json output.
#include "imp/logger/status_table.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

using namespace imp::logger;
using State = DiscoveryWait::State;

TEST(DiscoveryWait, NothingPresentCompletesAfterTheQuietPeriod) {
  DiscoveryWait w(1.0, 10.0);
  EXPECT_EQ(w.state(0.0), State::waiting);
  EXPECT_EQ(w.state(0.99), State::waiting);
  EXPECT_EQ(w.state(1.0), State::complete);
}

TEST(DiscoveryWait, AParticipantWithoutEndpointsKeepsItWaiting) {
  DiscoveryWait w(1.0, 10.0);
  w.participant_found("p1", 0.2);
  EXPECT_EQ(w.state(3.0), State::waiting) << "its endpoint discovery has not run yet";
  EXPECT_NE(w.pending().find("1 participant"), std::string::npos) << w.pending();
  w.endpoint_found("p1", "p1.reader", false, 3.5);  // e.g. another imp ps: readers only
  EXPECT_EQ(w.state(4.4), State::waiting) << "quiet period restarts at the last event";
  EXPECT_EQ(w.state(4.5), State::complete);
  EXPECT_EQ(w.pending(), "");
}

TEST(DiscoveryWait, AStatusWriterKeepsItWaitingUntilItsSenderIsHeard) {
  DiscoveryWait w(1.0, 10.0);
  w.participant_found("p1", 0.1);
  w.endpoint_found("p1", "p1.log", false, 0.2);
  w.endpoint_found("p1", "p1.status", true, 0.2);
  w.participant_found("p2", 0.3);
  w.endpoint_found("p2", "p2.status", true, 0.4);
  w.status_heard("worker-1", 0.5);
  EXPECT_EQ(w.state(5.0), State::waiting) << "p2's kept status sample has not arrived";
  EXPECT_NE(w.pending().find("1 status writer"), std::string::npos) << w.pending();
  w.status_heard("worker-1", 5.1);  // the same sender again is nothing new
  EXPECT_EQ(w.state(5.2), State::waiting);
  w.status_heard("worker-2", 6.0);
  EXPECT_EQ(w.state(6.9), State::waiting);
  EXPECT_EQ(w.state(7.0), State::complete);
}

TEST(DiscoveryWait, ARepeatedEventIsNotAChange) {
  DiscoveryWait w(1.0, 10.0);
  w.participant_found("p1", 0.1);
  w.endpoint_found("p1", "p1.status", true, 0.1);
  w.status_heard("s1", 0.2);
  w.participant_found("p1", 0.9);
  w.endpoint_found("p1", "p1.status", true, 0.9);
  EXPECT_EQ(w.state(1.2), State::complete);
}

TEST(DiscoveryWait, MoreEndpointsOfAKnownParticipantDoNotHoldItUp) {
  DiscoveryWait w(1.0, 10.0);
  w.participant_found("p1", 0.1);
  w.endpoint_found("p1", "p1.status", true, 0.1);
  w.status_heard("s1", 0.2);
  w.endpoint_found("p1", "p1.reader-a", false, 0.9);  // endpoint data arriving late
  w.endpoint_found("p1", "p1.reader-b", false, 1.1);
  EXPECT_EQ(w.state(1.2), State::complete);
}

TEST(DiscoveryWait, AParticipantThatLeavesNoLongerCounts) {
  DiscoveryWait w(1.0, 10.0);
  w.participant_found("p1", 0.1);
  w.endpoint_found("p1", "p1.status", true, 0.1);  // never heard: it went away
  w.participant_lost("p1", 0.5);
  EXPECT_EQ(w.state(1.4), State::waiting);
  EXPECT_EQ(w.state(1.5), State::complete);
}

TEST(DiscoveryWait, GivesUpAtTheBoundAndSaysWhy) {
  DiscoveryWait w(1.0, 3.0);
  w.participant_found("p1", 0.1);
  EXPECT_EQ(w.state(2.9), State::waiting);
  EXPECT_EQ(w.state(3.0), State::timed_out);
  EXPECT_FALSE(w.pending().empty());
  // Events that keep coming (a busy domain) cannot hold it past the bound either.
  DiscoveryWait busy(1.0, 3.0);
  for (int i = 0; i < 30; ++i) busy.status_heard("s" + std::to_string(i), 0.1 * i);
  EXPECT_EQ(busy.state(3.0), State::timed_out);
}

TEST(Printable, ControlCharactersAndInvalidUtf8AreEscaped) {
  EXPECT_EQ(printable("physics-1"), "physics-1");
  // The one terminal escaping of the project (imp::text::printable): visible escapes.
  EXPECT_EQ(printable("a\x1b[2Jb\nc\x7f"), "a\\x1b[2Jb\\nc\\x7f");
  EXPECT_EQ(printable("caf\xc3\xa9"), "caf\xc3\xa9");  // valid UTF-8 stays
  EXPECT_EQ(printable("x\xff\xc3y"), "x\\xff\\xc3y");
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a UTF-16 surrogate is not UTF-8
  EXPECT_EQ(printable(std::string(200, 'a'), 10), "aaaaaaaaaa...");
}

TEST(Printable, TheTablesPrintNoControlCharacters) {
  imp::msg::ServiceStatus s;
  s.service_id("evil\x1b]0;title\x07");
  s.kind("physics");
  s.host("h\r\n");
  s.state("idle");
  const std::string table = format_services_table({s}, s.time_ns());
  for (const char c : table) {
    if (c != '\n') {
      EXPECT_GE(static_cast<unsigned char>(c), 0x20) << table;
    }
  }
  EXPECT_NE(table.find("evil\\x1b]0;title\\x07"), std::string::npos) << table;
}

TEST(PsJson, ServicesAndLearnersWithNullForNonFiniteValues) {
  imp::msg::ServiceStatus s;
  s.service_id("physics-a-1");
  s.kind("physics");
  s.host("a");
  s.pid(12);
  s.state("busy");
  s.slots(2);
  s.in_flight(1);
  s.completed(99);
  s.build_id("b\x01");
  s.time_ns(1'000'000'000);
  imp::msg::LearnerProgress p;
  p.learner_id("learner-a");
  p.experiment("c1");
  p.state("learning");
  p.evaluations(5);
  p.budget(10);
  p.best_value(std::numeric_limits<double>::quiet_NaN());
  p.evaluations_per_s(2.5);
  p.workers(2);
  const std::string text = format_ps_json({s}, {p}, 2'500'000'000, true);
  ASSERT_EQ(text.back(), '\n');
  const auto j = nlohmann::json::parse(text);
  EXPECT_TRUE(j.at("complete").get<bool>());
  ASSERT_EQ(j.at("services").size(), 1u);
  const auto& js = j["services"][0];
  EXPECT_EQ(js.at("id"), "physics-a-1");
  EXPECT_EQ(js.at("kind"), "physics");
  EXPECT_EQ(js.at("pid"), 12);
  EXPECT_EQ(js.at("slots"), 2);
  EXPECT_EQ(js.at("in_flight"), 1);
  EXPECT_EQ(js.at("completed"), 99);
  EXPECT_DOUBLE_EQ(js.at("age_s").get<double>(), 1.5);
  EXPECT_EQ(js.at("build_id"), "b\\x01");
  ASSERT_EQ(j.at("learners").size(), 1u);
  EXPECT_TRUE(j["learners"][0].at("best_value").is_null());
  EXPECT_EQ(j["learners"][0].at("evaluations"), 5);
  EXPECT_EQ(nlohmann::json::parse(format_ps_json({}, {}, 0, false)).at("services").size(), 0u);
}
