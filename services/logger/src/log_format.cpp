#include "imp/logger/log_format.hpp"

#include <cctype>
#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace imp::logger {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

const char* const kLabels[] = {"TRACE", "DEBUG", "INFO", "WARN", "ERROR", "CRITICAL"};

}  // namespace

int level_rank(std::string_view level) {
  const std::string l = lower(level);
  if (l == "trace") return 0;
  if (l == "debug") return 1;
  if (l == "info") return 2;
  if (l == "warn" || l == "warning") return 3;
  if (l == "error" || l == "err") return 4;
  if (l == "critical") return 5;
  return -1;
}

std::string level_label(std::string_view level) {
  const int r = level_rank(level);
  if (r >= 0) return kLabels[r];
  std::string out(level);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

void LogFilter::validate() const {
  if (!min_level.empty() && level_rank(min_level) < 0) {
    throw std::invalid_argument(
        "level: expected trace, debug, info, warn, error or critical, got '" + min_level + "'");
  }
}

bool LogFilter::matches(const LogEntry& e) const {
  if (!service.empty() && e.service != service) return false;
  if (!host.empty() && e.host != host) return false;
  if (!service_id.empty() && e.service_id != service_id) return false;
  if (!min_level.empty()) {
    const int r = level_rank(e.level);
    if (r >= 0 && r < level_rank(min_level)) return false;
  }
  return true;
}

std::string format_clock(std::int64_t time_ns, TimeZone tz) {
  // Floor division, so that times before the epoch still format (and never crash).
  std::int64_t sec = time_ns / 1000000000;
  std::int64_t rem = time_ns % 1000000000;
  if (rem < 0) {
    rem += 1000000000;
    --sec;
  }
  const std::time_t t = static_cast<std::time_t>(sec);
  std::tm tm{};
  if (tz == TimeZone::utc) {
    gmtime_r(&t, &tm);
  } else {
    localtime_r(&t, &tm);
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d:%02d:%02d.%03d", tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(rem / 1000000));
  return buf;
}

std::string format_log_line(const LogEntry& e, TimeZone tz) {
  std::string label = level_label(e.level);
  if (label.size() < 5) label.resize(5, ' ');
  return format_clock(e.time_ns, tz) + " " + label + " " + e.service_id + "@" + e.host + ": " +
         e.message;
}

}  // namespace imp::logger
