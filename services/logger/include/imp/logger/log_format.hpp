#pragma once
// Log levels, the filter `imp tail` and `imp log-read` apply, and the one-line human form of a
// log record: "HH:MM:SS.mmm LEVEL service_id@host: message".

#include "imp/logger/msg_json.hpp"

#include <cstdint>
#include <string>
#include <string_view>

namespace imp::logger {

/// 0 trace, 1 debug, 2 info, 3 warn, 4 error, 5 critical; -1 for anything else. Accepts
/// spdlog's spellings too ("warning", "err"), case-insensitively.
int level_rank(std::string_view level);
/// The canonical upper-case name ("WARN"), or the level itself upper-cased when unknown.
std::string level_label(std::string_view level);

struct LogFilter {
  std::string service;     ///< kind ("physics"); empty: any
  std::string host;        ///< empty: any
  std::string service_id;  ///< empty: any
  std::string min_level;   ///< empty: any; else a level_rank() >= 0 name

  /// Throws std::invalid_argument when min_level is not a known level.
  void validate() const;
  /// Records with an unknown level pass a level filter: what cannot be ranked is shown.
  bool matches(const LogEntry& e) const;
};

enum class TimeZone { local, utc };

/// "HH:MM:SS.mmm" of `time_ns` (ns since the Unix epoch).
std::string format_clock(std::int64_t time_ns, TimeZone tz = TimeZone::local);
/// "HH:MM:SS.mmm LEVEL service_id@host: message" (LEVEL padded to 5 characters).
std::string format_log_line(const LogEntry& e, TimeZone tz = TimeZone::local);

}  // namespace imp::logger
