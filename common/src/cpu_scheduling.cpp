#include "imp/common/cpu_scheduling.hpp"

#include <dirent.h>
#include <sched.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace imp {

std::optional<CpuScheduling> parse_cpu_scheduling(std::string_view text) {
  if (text == "normal") return CpuScheduling::normal;
  if (text == "batch") return CpuScheduling::batch;
  return std::nullopt;
}

const char* to_string(CpuScheduling s) { return s == CpuScheduling::batch ? "batch" : "normal"; }

std::optional<std::string> set_process_cpu_scheduling(CpuScheduling s) {
  const int policy = s == CpuScheduling::batch ? SCHED_BATCH : SCHED_OTHER;
  sched_param param{};
  param.sched_priority = 0;  // the only priority these two classes have
  // sched_setscheduler acts on one thread; a thread made before this call (a library's) keeps
  // its class unless it is set here too: every thread listed in /proc/self/task.
  std::vector<pid_t> threads;
  if (DIR* dir = ::opendir("/proc/self/task")) {
    while (const dirent* e = ::readdir(dir)) {
      if (e->d_name[0] == '.') continue;
      threads.push_back(static_cast<pid_t>(std::strtol(e->d_name, nullptr, 10)));
    }
    ::closedir(dir);
  }
  if (threads.empty()) threads.push_back(0);  // no /proc: the calling thread at least
  std::size_t failed = 0;
  std::string first_error;
  for (pid_t tid : threads) {
    // A thread that ended since the listing (ESRCH) has nothing left to set.
    if (::sched_setscheduler(tid, policy, &param) != 0 && errno != ESRCH) {
      if (failed++ == 0) first_error = std::strerror(errno);
    }
  }
  if (failed == 0) return std::nullopt;
  return std::string("cannot set CPU scheduling class '") + to_string(s) + "' for " +
         std::to_string(failed) + " of " + std::to_string(threads.size()) +
         " thread(s): " + first_error;
}

std::string current_cpu_scheduling() {
  const int policy = ::sched_getscheduler(0);
  if (policy == SCHED_BATCH) return "batch";
  if (policy == SCHED_OTHER) return "normal";
  return std::to_string(policy);
}

}  // namespace imp
