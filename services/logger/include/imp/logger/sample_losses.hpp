#pragma once
// Samples of the recorded topics that the middleware reported lost: a reliable reader loses a
// sample when its writer no longer holds it by the time the reader asks for it again (the
// project's stream writers keep the last 64 per instance, so that a stuck reader never blocks
// them). A logger that falls behind under a flood, or misses datagrams, then records a run with
// holes: measured, 6 of 7804 requests of a learner at 245k episodes/s against the stub worker,
// in a recording that otherwise looked complete. Warned about as they happen (at most one line
// per interval) and summed up at the end. No DDS here: imp-logger passes each topic's count.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace imp::logger {

/// Each recorded topic with the samples lost on it so far, in a fixed order.
using TopicLosses = std::vector<std::pair<std::string, std::uint64_t>>;

class SampleLosses {
 public:
  using Clock = std::chrono::steady_clock;
  explicit SampleLosses(Clock::duration interval = std::chrono::seconds(10)) : interval_(interval) {}
  /// The warning to log now: when samples were lost since the last warning, and that warning
  /// is `interval` old (or there was none).
  std::optional<std::string> poll(const TopicLosses& totals, Clock::time_point now);
  /// For the end of a recording: "no sample of any topic lost on the way", or the total and
  /// each topic that lost some.
  static std::string summary(const TopicLosses& totals);

 private:
  Clock::duration interval_;
  std::uint64_t reported_ = 0;  // the total at the last warning
  std::optional<Clock::time_point> last_;
};

}  // namespace imp::logger
