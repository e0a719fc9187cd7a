#include "imp/logger/log_gaps.hpp"

#include <algorithm>
#include <limits>

namespace imp::logger {
namespace {

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return a > std::numeric_limits<std::uint64_t>::max() - b ? std::numeric_limits<std::uint64_t>::max()
                                                            : a + b;
}

void most_first(std::vector<std::pair<std::string, std::uint64_t>>& v) {
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
}

std::string plural(std::uint64_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string named(const std::vector<std::pair<std::string, std::uint64_t>>& v, std::size_t max) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < max; ++i) {
    if (!s.empty()) s += ", ";
    s += v[i].first + " " + std::to_string(v[i].second);
  }
  return s;
}

}  // namespace

LogGapTracker::LogGapTracker(std::size_t max_senders) : max_senders_(std::max<std::size_t>(1, max_senders)) {}

std::uint64_t LogGapTracker::observe(const std::string& sender, std::uint64_t seq) {
  if (seq == 0) {
    ++unnumbered_;
    return 0;
  }
  const auto it = index_.find(sender);
  if (it == index_.end()) {
    if (index_.size() >= max_senders_) {  // forget the one heard from least recently
      index_.erase(lru_.back().id);
      new_lost_ -= lru_.back().new_lost;
      lru_.pop_back();
      ++forgotten_;
    }
    lru_.push_front(Sender{sender, seq, 0, 0});
    index_.emplace(sender, lru_.begin());
    return 0;
  }
  lru_.splice(lru_.begin(), lru_, it->second);  // most recently heard first
  Sender& s = *it->second;
  if (seq <= s.last_seq) {  // restarted under the same id (or a replay): a new baseline
    ++restarts_;
    s.last_seq = seq;
    return 0;
  }
  const std::uint64_t gap = seq - s.last_seq - 1;
  s.last_seq = seq;
  if (gap == 0) return 0;
  if (s.lost == 0) ++lossy_;
  s.lost = saturating_add(s.lost, gap);
  s.new_lost = saturating_add(s.new_lost, gap);
  lost_ = saturating_add(lost_, gap);
  new_lost_ = saturating_add(new_lost_, gap);
  return gap;
}

std::vector<std::pair<std::string, std::uint64_t>> LogGapTracker::lost_by_sender() const {
  std::vector<std::pair<std::string, std::uint64_t>> v;
  for (const auto& s : lru_) {
    if (s.lost > 0) v.emplace_back(s.id, s.lost);
  }
  most_first(v);
  return v;
}

std::vector<std::pair<std::string, std::uint64_t>> LogGapTracker::take_new_losses() {
  std::vector<std::pair<std::string, std::uint64_t>> v;
  if (new_lost_ == 0) return v;
  for (auto& s : lru_) {
    if (s.new_lost > 0) v.emplace_back(s.id, s.new_lost);
    s.new_lost = 0;
  }
  new_lost_ = 0;
  most_first(v);
  return v;
}

std::string LogGapTracker::summary(std::size_t max_named) const {
  if (lost_ == 0) {
    return "lost 0 imp/log records (no gap in the seq of any of " +
           plural(senders() + forgotten_, "sender", "senders") + ")";
  }
  const auto v = lost_by_sender();
  std::string s = "lost " + std::to_string(lost_) + " imp/log record(s) of " +
                  plural(lossy_, "sender", "senders") + " (gaps in their seq): " + named(v, max_named);
  std::string notes;
  if (v.size() > max_named) notes += "and " + std::to_string(v.size() - max_named) + " more";
  if (forgotten_ > 0) {
    if (!notes.empty()) notes += "; ";
    notes += plural(forgotten_, "sender", "senders") + " forgotten past the table's " +
             std::to_string(max_senders_);
  }
  if (!notes.empty()) s += " (" + notes + ")";
  return s;
}

std::optional<std::string> LossWarnings::poll(LogGapTracker& gaps, Clock::time_point now) {
  if (gaps.new_losses() == 0) return std::nullopt;
  if (last_ && now - *last_ < interval_) return std::nullopt;
  last_ = now;
  const std::uint64_t n = gaps.new_losses();
  const auto v = gaps.take_new_losses();
  std::string s = "lost " + std::to_string(n) + " imp/log record(s) of " + named(v, max_named_);
  if (v.size() > max_named_) s += " and " + std::to_string(v.size() - max_named_) + " more sender(s)";
  s += " since the last report (gaps in their seq; " + std::to_string(gaps.lost()) +
       " in total of " + plural(gaps.senders_with_losses(), "sender", "senders") + ")";
  return s;
}

}  // namespace imp::logger
