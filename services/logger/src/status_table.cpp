#include "imp/logger/status_table.hpp"

#include <algorithm>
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

void StatusBoard::add(const imp::msg::ServiceStatus& s) {
  auto it = services_.find(s.service_id());
  if (it == services_.end() || s.time_ns() >= it->second.time_ns()) services_[s.service_id()] = s;
}

void StatusBoard::add(const imp::msg::LearnerProgress& p) { learners_[p.learner_id()] = p; }

std::vector<imp::msg::ServiceStatus> StatusBoard::services(std::int64_t now_ns, bool all,
                                                           double max_age_s) const {
  std::vector<imp::msg::ServiceStatus> out;
  for (const auto& [id, s] : services_) {
    const double age = static_cast<double>(now_ns - s.time_ns()) * 1e-9;
    if (!all && (age > max_age_s || s.state() == "stopping")) continue;
    out.push_back(s);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.kind() != b.kind() ? a.kind() < b.kind() : a.service_id() < b.service_id();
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
    const double age = static_cast<double>(now_ns - s.time_ns()) * 1e-9;
    body.push_back({s.kind(), s.service_id(), s.host(), std::to_string(s.pid()), s.state(),
                    std::to_string(s.slots()), std::to_string(s.in_flight()),
                    std::to_string(s.completed()), fixed(std::max(age, 0.0), 1)});
  }
  return table({"KIND", "ID", "HOST", "PID", "STATE", "SLOTS", "IN-FLIGHT", "DONE", "AGE"}, body);
}

std::string format_learners_table(const std::vector<imp::msg::LearnerProgress>& rows) {
  if (rows.empty()) return "no learners\n";
  std::vector<Row> body;
  for (const auto& p : rows) {
    body.push_back({p.learner_id(), p.experiment(), p.state(),
                    std::to_string(p.evaluations()) + "/" + std::to_string(p.budget()),
                    general(p.best_value()), fixed(p.evaluations_per_s(), 1),
                    std::to_string(p.workers())});
  }
  return table({"ID", "EXPERIMENT", "STATE", "EVALUATIONS/BUDGET", "BEST", "EVALS/S", "WORKERS"},
               body);
}

}  // namespace imp::logger
