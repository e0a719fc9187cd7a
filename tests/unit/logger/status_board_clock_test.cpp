// imp ps does not trust a sender's clock: a status with time INT64_MAX (or far in the future)
// used to win over every later status of its id, hiding the real worker behind a forged row.
#include "imp/logger/status_table.hpp"

#include <gtest/gtest.h>

#include <limits>

using namespace imp::logger;

namespace {

constexpr std::int64_t kNow = 1'700'000'000'000'000'000;

imp::msg::ServiceStatus status(const std::string& id, const std::string& state,
                               std::int64_t time_ns) {
  imp::msg::ServiceStatus s;
  s.service_id(id);
  s.kind("physics");
  s.host("h");
  s.state(state);
  s.time_ns(time_ns);
  return s;
}

TEST(StatusBoardClock, FarFutureStatusIsDroppedAndCannotHideTheRealOne) {
  StatusBoard board;
  EXPECT_TRUE(board.add(status("physics-1", "idle", kNow - 100'000'000), kNow));
  EXPECT_FALSE(board.add(status("physics-1", "forged", std::numeric_limits<std::int64_t>::max()),
                         kNow));
  EXPECT_TRUE(board.add(status("physics-1", "busy", kNow), kNow));
  const auto rows = board.services(kNow, false);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].state(), "busy");
}

TEST(StatusBoardClock, SlightlyAheadIsKeptButGivesWayToTheNextStatus) {
  StatusBoard board;
  // 30 s ahead: within the skew allowed for hosts whose clocks differ.
  EXPECT_TRUE(board.add(status("physics-1", "ahead", kNow + 30'000'000'000), kNow));
  EXPECT_TRUE(board.add(status("physics-1", "real", kNow - 1'000'000), kNow));
  const auto rows = board.services(kNow, false);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].state(), "real");
  // An older status of an id whose kept status is not ahead of now still loses.
  EXPECT_TRUE(board.add(status("physics-1", "older", kNow - 2'000'000), kNow));
  EXPECT_EQ(board.services(kNow, false)[0].state(), "real");
}

TEST(StatusBoardClock, FarPastTimeDoesNotOverflowTheAge) {
  StatusBoard board;
  board.add(status("physics-1", "idle", std::numeric_limits<std::int64_t>::min()), kNow);
  EXPECT_TRUE(board.services(kNow, false).empty());  // stale, not a negative age
  const std::string table = format_services_table(board.services(kNow, true), kNow);
  EXPECT_NE(table.find("physics-1"), std::string::npos) << table;
}

}  // namespace
