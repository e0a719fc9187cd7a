#pragma once
// The tables `imp ps` prints: services (latest imp/service/status per service id) and learners
// (latest imp/learner/progress per learner id), as text or JSON, and the rule that decides
// when `imp ps` has heard every present service (DiscoveryWait). Data types only, no DDS.

#include <imp/msg/imp.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace imp::logger {

/// Keeps the newest status per service id (by the sender's time_ns) and the last progress per
/// learner id. The sender's clock is not trusted past `kMaxClockAheadNs`: a status stamped
/// further ahead of `now_ns` is dropped, and one already kept that lies ahead of now gives way
/// to the next status of its id, so that a status with time INT64_MAX cannot hide the real
/// service's later ones.
class StatusBoard {
 public:
  static constexpr std::int64_t kMaxClockAheadNs = 60'000'000'000;  // 60 s of clock skew

  /// Returns false when the status was dropped (stamped too far in the future).
  bool add(const imp::msg::ServiceStatus& s, std::int64_t now_ns = wall_clock_ns());
  static std::int64_t wall_clock_ns();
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

/// `text` as one printable line: control characters (C0, DEL) and bytes that are not UTF-8
/// become '?', and more than `max_bytes` bytes are cut, ending in "...". Every string of a
/// sample goes through it before it is printed (a sample is outside input).
std::string printable(const std::string& text, std::size_t max_bytes = 128);

/// KIND ID HOST PID STATE SLOTS IN-FLIGHT DONE AGE (AGE: seconds since the status was sent,
/// one decimal), one row per service, columns aligned; "no services" when empty.
std::string format_services_table(const std::vector<imp::msg::ServiceStatus>& rows,
                                  std::int64_t now_ns);
/// ID EXPERIMENT STATE EVALUATIONS/BUDGET BEST EVALS/S WORKERS; "no learners" when empty.
std::string format_learners_table(const std::vector<imp::msg::LearnerProgress>& rows);

/// `imp ps --json`: {"complete": bool, "services": [{kind, id, host, pid, state, slots,
/// in_flight, completed, age_s, build_id}], "learners": [{id, experiment, state, evaluations,
/// budget, best_value (null when not finite), evaluations_per_s, workers}]}, one line.
std::string format_ps_json(const std::vector<imp::msg::ServiceStatus>& services,
                           const std::vector<imp::msg::LearnerProgress>& learners,
                           std::int64_t now_ns, bool complete);

/// When `imp ps` has heard every service that is present. DDS discovery is not instant (more
/// so on a loaded machine): a participant is found first, then its endpoints, then the status
/// writer's kept sample arrives. The glue reports each of these events with the time (seconds
/// since ps started); discovery is complete when
///   - every participant found has shown at least one endpoint (its endpoint discovery ran),
///   - every status writer found has been heard from (distinct senders >= status writers), and
///   - nothing of the above changed for `quiet_s`: no new participant, no participant's first
///     endpoint, no new status writer, no new sender (every participant re-announces itself
///     every 0.5 s, imp::dds::Node, so one still unseen shows up within that time); other
///     endpoints of a participant already seen do not count, since they say nothing new;
/// it gives up at `max_s` (`--wait`). Keys are opaque strings (GUIDs, sender ids).
class DiscoveryWait {
 public:
  enum class State { waiting, complete, timed_out };

  DiscoveryWait(double quiet_s, double max_s);

  void participant_found(const std::string& participant, double t);
  void participant_lost(const std::string& participant, double t);
  /// An endpoint of `participant`; `status_writer` when it writes imp/service/status.
  void endpoint_found(const std::string& participant, const std::string& endpoint,
                      bool status_writer, double t);
  void endpoint_lost(const std::string& participant, const std::string& endpoint, double t);
  /// A status sample from `sender` (e.g. service id, host and pid).
  void status_heard(const std::string& sender, double t);

  State state(double t) const;
  /// Why discovery is not complete yet ("" when it is): for the warning at the bound.
  std::string pending() const;

 private:
  void changed(double t) { last_change_ = t > last_change_ ? t : last_change_; }

  double quiet_s_;
  double max_s_;
  double last_change_ = 0;
  std::map<std::string, std::set<std::string>> endpoints_;  ///< per participant found
  std::set<std::string> status_writers_;
  std::set<std::string> senders_;
};

}  // namespace imp::logger
