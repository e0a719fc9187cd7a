// A teardown that hangs ends the process (status 1, or what the program said it would return,
// and a message); one that finishes does not.
#include "imp/common/teardown_watchdog.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace {

using namespace std::chrono_literals;

TEST(TeardownWatchdog, AHungTeardownEndsTheProcessWithStatusOne) {
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    dup2(out[1], 2);
    imp::TeardownWatchdog watchdog("test teardown", 200ms);
    std::this_thread::sleep_for(20s);  // the stuck teardown
    _exit(0);
  }
  close(out[1]);
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 15s) << "the watchdog did not end it";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  char buf[256] = {};
  const ssize_t n = read(out[0], buf, sizeof buf - 1);
  close(out[0]);
  ASSERT_GT(n, 0);
  EXPECT_NE(std::string(buf).find("test teardown did not finish within 0.20 s"), std::string::npos)
      << buf;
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

// A program whose work was done says so before its teardown (imp-learner after a completed
// run): a hang then ends it with that status, not with a failure.
TEST(TeardownWatchdog, AHungTeardownAfterTheWorkWasDoneEndsWithTheStatusTheProgramSet) {
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    dup2(out[1], 2);
    imp::set_teardown_exit_status(0);
    imp::TeardownWatchdog watchdog("test teardown", 200ms);
    std::this_thread::sleep_for(20s);  // the stuck teardown
    _exit(9);
  }
  close(out[1]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  char buf[256] = {};
  const ssize_t n = read(out[0], buf, sizeof buf - 1);
  close(out[0]);
  ASSERT_GT(n, 0);
  EXPECT_NE(std::string(buf).find("exiting with status 0 (its work was done and written)"),
            std::string::npos)
      << buf;
}

}  // namespace
