#pragma once
// Ends the process if a teardown does not finish in time. Fast DDS 2.9.1 can spin forever in
// a reliable writer's periodic heartbeat while that writer is being deleted: seen once here,
// imp-learner after 126k requests to a stub worker, 9 minutes at 100 % CPU in
// StatefulWriter::add_gaps_for_holes_in_history_ with the main thread waiting for the same
// writer's lock in ~StatefulWriter. By then everything a service writes (run files, logs) is
// on disk, so a teardown that does not end is cut short with a message on stderr, instead of
// a process that never exits (and a SIGTERM that it no longer hears). Its exit status is 1 (a
// failure) unless the program said what it meant to return (set_teardown_exit_status): seen
// again in CI, an imp-learner whose run had completed, with every file written, exited 1
// because its teardown hung while a worker's link was cut.

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace imp {

/// The exit status a hung teardown ends the process with, from now on (default 1). A program
/// whose work is done and written calls it with what it is about to return, before the
/// objects whose teardown may hang are destroyed.
void set_teardown_exit_status(int status);

class TeardownWatchdog {
 public:
  /// Starts watching: if not destroyed within `limit`, prints "<what> did not finish within
  /// N s ..." to stderr and calls std::_Exit with the status set_teardown_exit_status set.
  TeardownWatchdog(std::string what, std::chrono::milliseconds limit);
  ~TeardownWatchdog();
  TeardownWatchdog(const TeardownWatchdog&) = delete;
  TeardownWatchdog& operator=(const TeardownWatchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace imp
