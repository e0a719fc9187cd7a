#include "imp/arm_bridge/fixed_rate_loop.hpp"

#include <cerrno>
#include <cmath>

namespace imp::arm_bridge {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

FixedRateLoop::FixedRateLoop(double rate_hz)
    : period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))),
      start_ns_(monotonic_ns()),
      next_ns_(start_ns_ + period_ns_) {}

double FixedRateLoop::now_s() const { return static_cast<double>(monotonic_ns() - start_ns_) * 1e-9; }

std::uint64_t FixedRateLoop::wait_next() {
  ++cycles_;
  std::uint64_t missed = 0;
  const std::int64_t now = monotonic_ns();
  if (now > next_ns_) {  // late: skip to the first deadline still ahead
    missed = static_cast<std::uint64_t>((now - next_ns_) / period_ns_) + 1;
    next_ns_ += static_cast<std::int64_t>(missed) * period_ns_;
    overruns_ += missed;
  }
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(next_ns_ / 1000000000LL);
  ts.tv_nsec = static_cast<long>(next_ns_ % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  next_ns_ += period_ns_;
  return missed;
}

}  // namespace imp::arm_bridge
