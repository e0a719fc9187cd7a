#pragma once
// Child processes for the live integration tests: started with fork + execv (arguments built
// before the fork: this process has DDS threads), stopped by signal, always reaped.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace imp::arm_bridge::testing {

class Child {
 public:
  explicit Child(std::vector<std::string> args) : args_(std::move(args)) {
    std::vector<char*> argv;
    for (auto& a : args_) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      wait_exit(std::chrono::seconds(5));
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int sig) { if (pid_ > 0 && !reaped_) kill(pid_, sig); }
  /// The exit status (as from waitpid), or -1 if it did not exit within `timeout`.
  int wait_exit(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!reaped_) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        status_ = status;
        break;
      }
      if (std::chrono::steady_clock::now() >= end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return status_;
  }

 private:
  std::vector<std::string> args_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

/// A DDS domain for test number `index` (0..4) of this suite: distinct for the tests of one run
/// (ctest runs them in parallel), and varied by the pid so that two runs on one host rarely meet.
inline int test_domain(int index) { return 100 + static_cast<int>(getpid() % 25) * 5 + index; }  // <= 224

}  // namespace imp::arm_bridge::testing
