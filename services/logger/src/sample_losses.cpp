#include "imp/logger/sample_losses.hpp"

namespace imp::logger {
namespace {

std::uint64_t total(const TopicLosses& totals) {
  std::uint64_t sum = 0;
  for (const auto& [topic, n] : totals) sum += n;
  return sum;
}

std::string by_topic(const TopicLosses& totals) {
  std::string s;
  for (const auto& [topic, n] : totals) {
    if (n == 0) continue;
    if (!s.empty()) s += ", ";
    s += topic + " " + std::to_string(n);
  }
  return s;
}

}  // namespace

std::optional<std::string> SampleLosses::poll(const TopicLosses& totals, Clock::time_point now) {
  const std::uint64_t sum = total(totals);
  if (sum <= reported_) return std::nullopt;
  if (last_ && now - *last_ < interval_) return std::nullopt;
  const std::uint64_t fresh = sum - reported_;
  reported_ = sum;
  last_ = now;
  return std::to_string(fresh) + " sample(s) lost since the last report, never to be recorded " +
         "(their writers had dropped them before this logger got them: it fell behind, or missed " +
         "datagrams); in total " + by_topic(totals);
}

std::string SampleLosses::summary(const TopicLosses& totals) {
  const std::uint64_t sum = total(totals);
  if (sum == 0) return "no sample of any topic lost on the way";
  return std::to_string(sum) + " sample(s) lost on the way, never recorded: " + by_topic(totals);
}

}  // namespace imp::logger
