#include "imp/common/teardown_watchdog.hpp"

#include <unistd.h>

#include <cstdlib>

namespace imp {

TeardownWatchdog::TeardownWatchdog(std::string what, std::chrono::milliseconds limit) {
  const std::string message = what + " did not finish within " +
                              std::to_string(static_cast<double>(limit.count()) / 1000.0).substr(0, 4) +
                              " s (a middleware thread is stuck); exiting with status 1\n";
  thread_ = std::thread([this, message, limit] {
    std::unique_lock<std::mutex> lock(mutex_);
    if (cv_.wait_for(lock, limit, [this] { return done_; })) return;
    // write(2), not streams: other threads may hold the stream locks.
    const ssize_t ignored = ::write(2, message.data(), message.size());
    (void)ignored;
    std::_Exit(1);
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
