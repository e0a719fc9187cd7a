#pragma once
// A process's CPU scheduling class (Linux), for the services whose work is coordination rather
// than latency: see docs/services-measurements.md ("The learner's scheduling class").
#include <optional>
#include <string>
#include <string_view>

namespace imp {

enum class CpuScheduling {
  normal,  ///< SCHED_OTHER: a woken thread may preempt the one running (the Linux default)
  batch,   ///< SCHED_BATCH: a woken thread waits for the running one to sleep or use its slice
};

/// "normal" or "batch"; nullopt for anything else.
std::optional<CpuScheduling> parse_cpu_scheduling(std::string_view text);
const char* to_string(CpuScheduling s);

/// Puts every thread of this process, and so every thread it creates later (they inherit it),
/// in class `s` (their nice values unchanged). Returns the reason where the kernel refused it
/// for some thread (those threads keep their class; the message counts them).
std::optional<std::string> set_process_cpu_scheduling(CpuScheduling s);

/// The class of the calling thread, as the kernel reports it ("normal", "batch", or the
/// policy's number for any other).
std::string current_cpu_scheduling();

}  // namespace imp
