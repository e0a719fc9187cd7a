#include "gnuplot.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <fstream>
#include <stdexcept>

extern char** environ;

namespace imp::cli {

std::string gnuplot_literal(const std::string& text) {
  for (const char c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      throw std::invalid_argument("'" + text + "' holds a control character");
    }
  }
  std::string out = "'";
  for (const char c : text) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

int run_gnuplot(const std::string& script, const std::string& script_path) {
  if (!script_path.empty()) std::ofstream(script_path) << script;
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[0], 0);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[0]);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[1]);
  char arg0[] = "gnuplot";
  char* argv[] = {arg0, nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fd[0]);
  if (rc != 0) {
    ::close(pipe_fd[1]);
    return rc == ENOENT ? ENOENT : -1;
  }
  // gnuplot reads the whole script before it exits; a broken pipe means it died early.
  auto* old = std::signal(SIGPIPE, SIG_IGN);
  const char* p = script.data();
  std::size_t left = script.size();
  bool written = true;
  while (left > 0) {
    const ssize_t n = ::write(pipe_fd[1], p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      written = false;
      break;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  ::close(pipe_fd[1]);
  std::signal(SIGPIPE, old);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return written && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

}  // namespace imp::cli
