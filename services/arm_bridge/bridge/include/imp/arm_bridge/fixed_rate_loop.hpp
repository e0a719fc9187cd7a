#pragma once
// A fixed-rate loop on CLOCK_MONOTONIC with absolute deadlines (clock_nanosleep TIMER_ABSTIME),
// so that the time a cycle takes does not add up into drift. A cycle that ends after its
// deadline is an overrun: the loop skips the deadlines it missed (it never runs cycles back
// to back to catch up) and counts them.

#include <cstdint>
#include <ctime>

namespace imp::arm_bridge {

class FixedRateLoop {
 public:
  explicit FixedRateLoop(double rate_hz);
  /// Seconds since the loop was made (monotonic).
  double now_s() const;
  /// Sleeps until the next deadline. Returns the deadlines missed since the last call (0 when
  /// on time); they are added to overruns().
  std::uint64_t wait_next();
  std::uint64_t overruns() const { return overruns_; }
  std::uint64_t cycles() const { return cycles_; }
  double period_s() const { return static_cast<double>(period_ns_) * 1e-9; }

 private:
  std::int64_t period_ns_;
  std::int64_t start_ns_;
  std::int64_t next_ns_;
  std::uint64_t overruns_ = 0;
  std::uint64_t cycles_ = 0;
};

/// CLOCK_MONOTONIC in ns.
std::int64_t monotonic_ns();

}  // namespace imp::arm_bridge
