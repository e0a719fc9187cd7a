#pragma once
// Runs a program of the build as a real child process (no shell), with a deadline: stdout and
// stderr go to one log file, extra environment variables are set (or removed: value nullptr),
// and a child still running at the deadline is killed, so no test can hang on it.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace imp::test {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

using EnvChanges = std::map<std::string, std::optional<std::string>>;

/// Starts `program args...`; returns its pid (the caller must finish_child it).
inline pid_t start_child(const std::string& program, const std::vector<std::string>& args,
                         const std::string& log, const EnvChanges& env = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    for (const auto& [name, value] : env) {
      if (value) {
        ::setenv(name.c_str(), value->c_str(), 1);
      } else {
        ::unsetenv(name.c_str());
      }
    }
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) _exit(126);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(program.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

/// Waits for `pid` at most `limit`, then kills it (SIGTERM, then SIGKILL after 2 s). Returns the
/// exit status, 128 + signal when it was killed by one, -1 when the deadline killed it.
inline int finish_child(pid_t pid, std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  bool killed = false;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0) return -1;
    const auto now = std::chrono::steady_clock::now();
    if (!killed && now > deadline) {
      ::kill(pid, SIGTERM);
      killed = true;
    } else if (killed && now > deadline + std::chrono::seconds(2)) {
      ::kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (killed) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// Runs `program args...` to completion (at most `limit`); returns finish_child's status.
inline int run_child(const std::string& program, const std::vector<std::string>& args,
                     const std::string& log, const EnvChanges& env = {},
                     std::chrono::milliseconds limit = std::chrono::seconds(30)) {
  return finish_child(start_child(program, args, log, env), limit);
}

}  // namespace imp::test
