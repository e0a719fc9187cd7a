// The learner's CPU scheduling class: every thread of the process, also those made before the
// call and those made after it.
#include "imp/common/cpu_scheduling.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace imp {
namespace {

TEST(CpuScheduling, NamesParseAndPrintBothWays) {
  EXPECT_EQ(parse_cpu_scheduling("batch"), CpuScheduling::batch);
  EXPECT_EQ(parse_cpu_scheduling("normal"), CpuScheduling::normal);
  EXPECT_FALSE(parse_cpu_scheduling("Batch"));
  EXPECT_FALSE(parse_cpu_scheduling(""));
  EXPECT_FALSE(parse_cpu_scheduling("fifo"));
  EXPECT_STREQ(to_string(CpuScheduling::batch), "batch");
  EXPECT_STREQ(to_string(CpuScheduling::normal), "normal");
}

TEST(CpuScheduling, ReachesThreadsMadeBeforeAndAfterAndCanBeUndone) {
  // A thread that exists before the call (as a library's would), asked for its class after.
  std::mutex m;
  std::condition_variable cv;
  bool asked = false;
  std::string early_class;
  std::thread early([&] {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return asked; });
    early_class = current_cpu_scheduling();
  });

  ASSERT_EQ(set_process_cpu_scheduling(CpuScheduling::batch), std::nullopt);
  EXPECT_EQ(current_cpu_scheduling(), "batch");
  {
    std::lock_guard<std::mutex> lock(m);
    asked = true;
  }
  cv.notify_one();
  early.join();
  EXPECT_EQ(early_class, "batch");
  std::string late_class;
  std::thread late([&] { late_class = current_cpu_scheduling(); });
  late.join();
  EXPECT_EQ(late_class, "batch");

  ASSERT_EQ(set_process_cpu_scheduling(CpuScheduling::normal), std::nullopt);
  EXPECT_EQ(current_cpu_scheduling(), "normal");
}

}  // namespace
}  // namespace imp
