#include "imp/logger/status_table.hpp"

#include "imp/common/printable.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace imp::logger {
namespace {

using Row = std::vector<std::string>;

std::string table(const Row& header, const std::vector<Row>& rows) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& r : rows) {
    for (std::size_t c = 0; c < r.size() && c < width.size(); ++c) {
      width[c] = std::max(width[c], r[c].size());
    }
  }
  std::ostringstream out;
  auto line = [&](const Row& r) {
    std::string s;
    for (std::size_t c = 0; c < r.size(); ++c) {
      s += r[c];
      if (c + 1 < r.size()) s += std::string(width[c] - r[c].size() + 2, ' ');
    }
    out << s << '\n';
  };
  line(header);
  for (const auto& r : rows) line(r);
  return out.str();
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string general(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::string printable(const std::string& text, std::size_t max_bytes) {
  return text::printable(text, max_bytes);
}

std::int64_t StatusBoard::wall_clock_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

bool StatusBoard::add(const imp::msg::ServiceStatus& s, std::int64_t now_ns) {
  const std::int64_t latest_believable =
      now_ns > INT64_MAX - kMaxClockAheadNs ? INT64_MAX : now_ns + kMaxClockAheadNs;
  if (s.time_ns() > latest_believable) return false;
  auto it = services_.find(s.service_id().to_string());
  if (it == services_.end() || s.time_ns() >= it->second.time_ns() ||
      it->second.time_ns() > now_ns) {
    services_[s.service_id().to_string()] = s;
  }
  return true;
}

void StatusBoard::add(const imp::msg::LearnerProgress& p) { learners_[p.learner_id().to_string()] = p; }

std::vector<imp::msg::ServiceStatus> StatusBoard::services(std::int64_t now_ns, bool all,
                                                           double max_age_s) const {
  std::vector<imp::msg::ServiceStatus> out;
  for (const auto& [id, s] : services_) {
    const double age = (static_cast<double>(now_ns) - static_cast<double>(s.time_ns())) * 1e-9;
    if (!all && (age > max_age_s || s.state() == "stopping")) continue;
    out.push_back(s);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const std::string ka = a.kind().to_string(), kb = b.kind().to_string();
    return ka != kb ? ka < kb : a.service_id().to_string() < b.service_id().to_string();
  });
  return out;
}

std::vector<imp::msg::LearnerProgress> StatusBoard::learners() const {
  std::vector<imp::msg::LearnerProgress> out;
  for (const auto& [id, p] : learners_) out.push_back(p);
  return out;
}

std::string format_services_table(const std::vector<imp::msg::ServiceStatus>& rows,
                                  std::int64_t now_ns) {
  if (rows.empty()) return "no services\n";
  std::vector<Row> body;
  for (const auto& s : rows) {
    const double age = (static_cast<double>(now_ns) - static_cast<double>(s.time_ns())) * 1e-9;
    body.push_back({printable(s.kind().to_string()), printable(s.service_id().to_string()), printable(s.host().to_string()),
                    std::to_string(s.pid()), printable(s.state().to_string()),
                    std::to_string(s.slots()), std::to_string(s.in_flight()),
                    std::to_string(s.completed()), std::to_string(s.rejected()),
                    fixed(std::max(age, 0.0), 1)});
  }
  // REJECTED: samples its readers dropped for breaking the contract: a service under
  // attack, or a peer of another build, shows here first.
  return table({"KIND", "ID", "HOST", "PID", "STATE", "SLOTS", "IN-FLIGHT", "DONE", "REJECTED", "AGE"},
               body);
}

std::string format_learners_table(const std::vector<imp::msg::LearnerProgress>& rows) {
  if (rows.empty()) return "no learners\n";
  std::vector<Row> body;
  for (const auto& p : rows) {
    body.push_back({printable(p.learner_id().to_string()), printable(p.experiment()), printable(p.state().to_string()),
                    std::to_string(p.evaluations()) + "/" + std::to_string(p.budget()),
                    general(p.best_value()), fixed(p.evaluations_per_s(), 1),
                    std::to_string(p.workers())});
  }
  return table({"ID", "EXPERIMENT", "STATE", "EVALUATIONS/BUDGET", "BEST", "EVALS/S", "WORKERS"},
               body);
}

std::string format_ps_json(const std::vector<imp::msg::ServiceStatus>& services,
                           const std::vector<imp::msg::LearnerProgress>& learners,
                           std::int64_t now_ns, bool complete) {
  using nlohmann::json;
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json out = {{"complete", complete}, {"services", json::array()}, {"learners", json::array()}};
  for (const auto& s : services) {
    const double age = std::max((static_cast<double>(now_ns) - static_cast<double>(s.time_ns())) * 1e-9, 0.0);
    out["services"].push_back({{"kind", printable(s.kind().to_string())},
                               {"id", printable(s.service_id().to_string())},
                               {"host", printable(s.host().to_string())},
                               {"pid", s.pid()},
                               {"state", printable(s.state().to_string())},
                               {"slots", s.slots()},
                               {"in_flight", s.in_flight()},
                               {"completed", s.completed()},
                               {"rejected", s.rejected()},
                               {"age_s", std::round(age * 1000) / 1000},
                               {"build_id", printable(s.build_id().to_string())}});
  }
  for (const auto& p : learners) {
    out["learners"].push_back({{"id", printable(p.learner_id().to_string())},
                               {"experiment", printable(p.experiment())},
                               {"state", printable(p.state().to_string())},
                               {"evaluations", p.evaluations()},
                               {"budget", p.budget()},
                               {"best_value", finite_or_null(p.best_value())},
                               {"evaluations_per_s", finite_or_null(p.evaluations_per_s())},
                               {"workers", p.workers()}});
  }
  return out.dump() + "\n";
}

DiscoveryWait::DiscoveryWait(double quiet_s, double max_s) : quiet_s_(quiet_s), max_s_(max_s) {}

void DiscoveryWait::participant_found(const std::string& participant, double t) {
  if (endpoints_.emplace(participant, std::set<std::string>{}).second) changed(t);
}

void DiscoveryWait::participant_lost(const std::string& participant, double t) {
  auto it = endpoints_.find(participant);
  if (it == endpoints_.end()) return;
  for (const auto& e : it->second) status_writers_.erase(e);
  endpoints_.erase(it);
  changed(t);
}

void DiscoveryWait::endpoint_found(const std::string& participant, const std::string& endpoint,
                                   bool status_writer, double t) {
  // Only what can change the listing restarts the quiet period: a participant's first endpoint
  // (its endpoint discovery has begun) and a status writer. A service's other readers and
  // writers may trickle in for seconds (endpoint data re-sent after a heartbeat) and say
  // nothing about which services are there.
  auto& known = endpoints_[participant];
  const bool first = known.empty();
  if (known.insert(endpoint).second && first) changed(t);
  if (status_writer && status_writers_.insert(endpoint).second) changed(t);
}

void DiscoveryWait::endpoint_lost(const std::string& participant, const std::string& endpoint,
                                  double t) {
  auto it = endpoints_.find(participant);
  if (it != endpoints_.end() && it->second.erase(endpoint) > 0) changed(t);
  if (status_writers_.erase(endpoint) > 0) changed(t);
}

void DiscoveryWait::status_heard(const std::string& sender, double t) {
  if (senders_.insert(sender).second) changed(t);
}

DiscoveryWait::State DiscoveryWait::state(double t) const {
  if (pending().empty() && t - last_change_ >= quiet_s_) return State::complete;
  return t >= max_s_ ? State::timed_out : State::waiting;
}

std::string DiscoveryWait::pending() const {
  std::size_t silent = 0;
  for (const auto& [participant, endpoints] : endpoints_) silent += endpoints.empty() ? 1 : 0;
  std::string why;
  if (silent > 0) why = std::to_string(silent) + " participant(s) whose endpoints are not known yet";
  if (senders_.size() < status_writers_.size()) {
    if (!why.empty()) why += ", ";
    why += std::to_string(status_writers_.size() - senders_.size()) +
           " status writer(s) not heard from yet";
  }
  return why;
}

}  // namespace imp::logger
