// The tables of `imp ps` without DDS: newest status per service, stale and stopping services
// left out unless asked for, aligned columns.
#include "imp/logger/status_table.hpp"

#include <gtest/gtest.h>

#include <sstream>

using namespace imp::logger;

namespace {

constexpr std::int64_t kNow = 1'700'000'000'000'000'000;

imp::msg::ServiceStatus status(const std::string& id, const std::string& kind,
                               const std::string& state, double age_s) {
  imp::msg::ServiceStatus s;
  s.service_id(id);
  s.kind(kind);
  s.host("h");
  s.pid(42);
  s.state(state);
  s.slots(2);
  s.in_flight(1);
  s.completed(7);
  s.time_ns(kNow - static_cast<std::int64_t>(age_s * 1e9));
  return s;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST(StatusBoard, KeepsTheNewestStatusPerServiceAndLeavesOutStaleAndStopping) {
  StatusBoard board;
  board.add(status("physics-1", "physics", "busy", 0.2));
  board.add(status("physics-1", "physics", "idle", 1.0));  // older: ignored
  board.add(status("generator-1", "generator", "idle", 0.1));
  board.add(status("physics-2", "physics", "idle", 3.0));      // stale
  board.add(status("learner-1", "learner", "stopping", 0.1));  // stopping
  const auto live = board.services(kNow, false);
  ASSERT_EQ(live.size(), 2u);
  EXPECT_EQ(live[0].service_id(), "generator-1");  // sorted by kind, then id
  EXPECT_EQ(live[1].service_id(), "physics-1");
  EXPECT_EQ(live[1].state(), "busy");
  EXPECT_EQ(board.services(kNow, true).size(), 4u);
}

TEST(StatusTable, AlignedColumnsWithAge) {
  const auto text = format_services_table({status("physics-1", "physics", "busy", 0.25),
                                           status("generator-long-id", "generator", "idle", 1.0)},
                                          kNow);
  const auto l = lines(text);
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0].rfind("KIND", 0), 0u);
  for (const char* col : {"ID", "HOST", "PID", "STATE", "SLOTS", "IN-FLIGHT", "DONE", "AGE"}) {
    EXPECT_NE(l[0].find(col), std::string::npos) << col;
  }
  EXPECT_EQ(l[1].find("physics-1"), l[0].find("ID"));
  EXPECT_EQ(l[2].find("generator-long-id"), l[0].find("ID"));
  EXPECT_NE(l[1].find(" 0.2"), std::string::npos) << l[1];
  EXPECT_NE(l[2].find(" 1.0"), std::string::npos) << l[2];
  EXPECT_EQ(format_services_table({}, kNow), "no services\n");
}

TEST(StatusTable, Learners) {
  imp::msg::LearnerProgress p;
  p.learner_id("learner-1");
  p.experiment("configuration-1");
  p.state("learning");
  p.evaluations(120);
  p.budget(1000);
  p.best_value(0.0123);
  p.evaluations_per_s(35.25);
  p.workers(3);
  StatusBoard board;
  board.add(p);
  p.evaluations(130);
  board.add(p);  // the last one wins
  const auto l = lines(format_learners_table(board.learners()));
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0].rfind("ID", 0), 0u);
  EXPECT_NE(l[0].find("EVALUATIONS/BUDGET"), std::string::npos);
  EXPECT_NE(l[1].find("130/1000"), std::string::npos) << l[1];
  EXPECT_NE(l[1].find("0.0123"), std::string::npos) << l[1];
  EXPECT_NE(l[1].find("35.2"), std::string::npos) << l[1];
  EXPECT_EQ(format_learners_table({}), "no learners\n");
}
