#pragma once
// The tables `imp ps` prints: services (latest imp/service/status per service id) and learners
// (latest imp/learner/progress per learner id). Data types only, no DDS.

#include <imp/msg/imp.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace imp::logger {

/// Keeps the newest status per service id (by the sender's time_ns) and the last progress per
/// learner id.
class StatusBoard {
 public:
  void add(const imp::msg::ServiceStatus& s);
  void add(const imp::msg::LearnerProgress& p);

  /// Services sorted by kind then id. Unless `all`, those whose last status is older than
  /// `max_age_s` at `now_ns`, or whose state is "stopping", are left out.
  std::vector<imp::msg::ServiceStatus> services(std::int64_t now_ns, bool all,
                                                double max_age_s = 2.0) const;
  std::vector<imp::msg::LearnerProgress> learners() const;

 private:
  std::map<std::string, imp::msg::ServiceStatus> services_;
  std::map<std::string, imp::msg::LearnerProgress> learners_;
};

/// KIND ID HOST PID STATE SLOTS IN-FLIGHT DONE AGE (AGE: seconds since the status was sent,
/// one decimal), one row per service, columns aligned; "no services" when empty.
std::string format_services_table(const std::vector<imp::msg::ServiceStatus>& rows,
                                  std::int64_t now_ns);
/// ID EXPERIMENT STATE EVALUATIONS/BUDGET BEST EVALS/S WORKERS; "no learners" when empty.
std::string format_learners_table(const std::vector<imp::msg::LearnerProgress>& rows);

}  // namespace imp::logger
