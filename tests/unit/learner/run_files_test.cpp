// Run directories (learn::new_run_directory): learners started at once on one --out each get a
// directory of their own.
#include "imp/learner/run_files.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace imp::learn {
namespace {

namespace fs = std::filesystem;

TEST(RunFiles, RunDirectoriesCreatedAtOnceAreDistinct) {
  const fs::path parent = fs::temp_directory_path() / ("imp-runs-" + std::to_string(::getpid())) / "out";
  fs::remove_all(parent.parent_path());
  constexpr int n = 16;
  std::vector<std::string> dirs(n);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < n; ++i) {
    threads.emplace_back([&, i] {
      ++ready;
      while (ready.load() < n) {
      }
      dirs[i] = new_run_directory(parent.string(), "exp");
    });
  }
  for (auto& t : threads) t.join();
  const std::set<std::string> distinct(dirs.begin(), dirs.end());
  EXPECT_EQ(distinct.size(), static_cast<std::size_t>(n));
  for (const auto& d : dirs) EXPECT_TRUE(fs::is_directory(d)) << d;
  fs::remove_all(parent.parent_path());
}

TEST(RunFiles, ARunDirectoryThatCannotBeCreatedIsAnErrorNamingIt) {
  EXPECT_THROW(new_run_directory("/proc/imp-no-such-parent", "exp"), std::runtime_error);
}

}  // namespace
}  // namespace imp::learn
