#pragma once
// Helpers shared by the unit tests: paths to the source tree and assets, waits, a trap FIFO.

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <utility>

namespace imp::test {

inline std::string source_path(const std::string& relative) {
  return std::string(IMP_SOURCE_DIR) + "/" + relative;
}

inline std::string asset_path(const std::string& relative) {
  return std::string(IMP_TEST_ASSETS) + "/" + relative;
}

/// Polls `done` every 20 ms until it holds or `timeout` passes (DDS discovery and matching in
/// tests with real participants); returns its last value.
template <class Done>
bool wait_until(Done done, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

/// A FIFO at `path` for a test that a reader must refuse without opening it. Should the code
/// under test block in the open after all, a writer comes after 10 s and leaves (end of file),
/// so that the test fails instead of hanging. Removed with the object.
class TrapFifo {
 public:
  explicit TrapFifo(std::string path) : path_(std::move(path)) {
    ok_ = ::mkfifo(path_.c_str(), 0600) == 0;
    if (!ok_) return;
    unblock_ = std::thread([this] {
      for (int i = 0; i < 200 && !done_; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      const int w = ::open(path_.c_str(), O_WRONLY | O_NONBLOCK);
      if (w >= 0) ::close(w);
    });
  }
  ~TrapFifo() {
    done_ = true;
    if (unblock_.joinable()) unblock_.join();
    ::unlink(path_.c_str());
  }
  TrapFifo(const TrapFifo&) = delete;
  TrapFifo& operator=(const TrapFifo&) = delete;
  bool made() const { return ok_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool ok_ = false;
  std::atomic<bool> done_{false};
  std::thread unblock_;
};

}  // namespace imp::test
