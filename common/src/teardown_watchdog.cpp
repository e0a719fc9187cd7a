#include "imp/common/teardown_watchdog.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace imp {

namespace {
std::atomic<int> teardown_exit_status{1};
}  // namespace

void set_teardown_exit_status(int status) { teardown_exit_status.store(status); }

TeardownWatchdog::TeardownWatchdog(std::string what, std::chrono::milliseconds limit) {
  const std::string message = what + " did not finish within " +
                              std::to_string(static_cast<double>(limit.count()) / 1000.0).substr(0, 4) +
                              " s (a middleware thread is stuck); exiting with status ";
  thread_ = std::thread([this, message, limit] {
    std::unique_lock<std::mutex> lock(mutex_);
    if (cv_.wait_for(lock, limit, [this] { return done_; })) return;
    const int status = teardown_exit_status.load();
    // write(2) of text formatted without allocating: other threads may hold the stream and
    // allocator locks.
    char tail[64];
    const int n = std::snprintf(tail, sizeof tail, "%d%s\n", status,
                                status == 0 ? " (its work was done and written)" : "");
    ssize_t ignored = ::write(2, message.data(), message.size());
    if (n > 0) {
      ignored = ::write(2, tail, static_cast<std::size_t>(std::min<int>(n, sizeof tail - 1)));
    }
    (void)ignored;
    std::_Exit(status);
  });
}

TeardownWatchdog::~TeardownWatchdog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  cv_.notify_one();
  thread_.join();
}

}  // namespace imp
