// A teardown that hangs ends the process (status 1, or what the program said it would return,
// and a message); one that finishes does not.
#include "imp/common/teardown_watchdog.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <string>
#include <thread>

namespace {

using namespace std::chrono_literals;

struct Ended {
  int status = -1;     ///< exit status, -1 if it did not exit normally
  std::string stderr_text;
};

/// Runs a child that (optionally) sets the teardown exit status and then hangs 20 s inside a
/// 200 ms watchdog; returns how it ended and what it wrote to stderr.
Ended hung_teardown(std::optional<int> status_set) {
  int out[2];
  if (pipe(out) != 0) return {};
  const pid_t child = fork();
  if (child < 0) return {};
  if (child == 0) {
    dup2(out[1], 2);
    if (status_set) imp::set_teardown_exit_status(*status_set);
    imp::TeardownWatchdog watchdog("test teardown", 200ms);
    std::this_thread::sleep_for(20s);  // the stuck teardown
    _exit(9);
  }
  close(out[1]);
  int status = 0;
  Ended e;
  if (waitpid(child, &status, 0) == child && WIFEXITED(status)) e.status = WEXITSTATUS(status);
  char buf[256] = {};
  const ssize_t n = read(out[0], buf, sizeof buf - 1);  // both writes are in the pipe by now
  close(out[0]);
  if (n > 0) e.stderr_text.assign(buf, static_cast<std::size_t>(n));
  return e;
}

TEST(TeardownWatchdog, AHungTeardownEndsTheProcessWithStatusOne) {
  const auto t0 = std::chrono::steady_clock::now();
  const Ended e = hung_teardown(std::nullopt);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 15s) << "the watchdog did not end it";
  EXPECT_EQ(e.status, 1);
  EXPECT_NE(e.stderr_text.find("test teardown did not finish within 0.20 s"), std::string::npos)
      << e.stderr_text;
  EXPECT_NE(e.stderr_text.find("exiting with status 1\n"), std::string::npos) << e.stderr_text;
}

// A program whose work was done says so before its teardown (imp-learner after a completed
// run): a hang then ends it with that status, not with a failure.
TEST(TeardownWatchdog, AHungTeardownAfterTheWorkWasDoneEndsWithTheStatusTheProgramSet) {
  const Ended e = hung_teardown(0);
  EXPECT_EQ(e.status, 0);
  EXPECT_NE(e.stderr_text.find("exiting with status 0 (its work was done and written)"),
            std::string::npos)
      << e.stderr_text;
}

TEST(TeardownWatchdog, ATeardownInTimeIsLeftAlone) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    { imp::TeardownWatchdog watchdog("quick teardown", 5000ms); }
    _exit(7);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 7);
}

}  // namespace
