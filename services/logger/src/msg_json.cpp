#include "imp/logger/msg_json.hpp"

#include <stdexcept>

namespace imp::logger {

using nlohmann::json;

namespace {
template <class Strings>
json texts(const Strings& strings) {
  json out = json::array();
  for (const auto& s : strings) out.push_back(s.to_string());
  return out;
}
}  // namespace

json to_json(const imp::msg::ServiceStatus& s) {
  return json{{"service_id", s.service_id().to_string()},
              {"kind", s.kind()},
              {"host", s.host().to_string()},
              {"pid", s.pid()},
              {"state", s.state()},
              {"slots", s.slots()},
              {"in_flight", s.in_flight()},
              {"completed", s.completed()},
              {"build_id", s.build_id()},
              {"time_ns", s.time_ns()},
              {"request_writers", texts(s.request_writers())}};
}

json to_json(const imp::msg::Scene& s) {
  return json{{"scene_hash", s.scene_hash()}, {"json", s.json()}};
}

json to_json(const imp::msg::Policy& s) {
  return json{{"policy_hash", s.policy_hash()}, {"json", s.json()}};
}

json to_json(const imp::msg::TrajectoryRequest& s) {
  return json{{"trajectory_id", s.trajectory_id()},
              {"scene_hash", s.scene_hash()},
              {"spec_json", s.spec_json()}};
}

json to_json(const imp::msg::Trajectory& s) {
  return json{{"trajectory_id", s.trajectory_id()},
              {"error", s.error()},
              {"control_period", s.control_period()},
              {"steps", s.steps()},
              {"joints", s.joints()},
              {"q_target", s.q_target()},
              {"qd_target", s.qd_target()},
              {"partner", s.partner()},
              {"partner_position", s.partner_position()},
              {"partner_velocity", s.partner_velocity()},
              {"partner_force", s.partner_force()}};
}

json to_json(const imp::msg::EpisodeRequest& s) {
  json candidates = json::array();
  for (const auto& c : s.candidates()) {
    // chain_beat may be infinite: JSON has no infinity, so it is written null (as NaN values are).
    candidates.push_back({{"candidate", c.candidate()},
                          {"attempt", c.attempt()},
                          {"weights", c.weights()},
                          {"chain", c.chain()},
                          {"chain_beat", c.chain_beat()},
                          {"chain_maximize", c.chain_maximize()}});
  }
  return json{{"worker_id", s.worker_id()},
              {"learner_id", s.learner_id()},
              {"incarnation", s.incarnation()},
              {"batch", s.batch()},
              {"answer_whole", s.answer_whole()},
              {"moot_chain", s.moot_chain()},
              {"moot_after", s.moot_after()},
              {"scene_hash", s.scene_hash()},
              {"trajectory_id", s.trajectory_id()},
              {"policy_hash", s.policy_hash()},
              {"steps", s.steps()},
              {"candidates", candidates}};
}

json to_json(const imp::msg::EpisodeSummary& s) {
  return json{{"status", s.status()},
              {"reason", s.reason()},
              {"steps_completed", s.steps_completed()},
              {"mean_spring_energy", s.mean_spring_energy()},
              {"mean_joint_spring_energy", s.mean_joint_spring_energy()},
              {"mean_elastic_energy", s.mean_elastic_energy()},
              {"tracking_rmse", s.tracking_rmse()},
              {"energy_transferred", s.energy_transferred()},
              {"peak_torque", s.peak_torque()},
              {"limit_hits", s.limit_hits()}};
}

json to_json(const imp::msg::EpisodeResult& s) {
  json results = json::array();
  for (const auto& r : s.results()) {
    results.push_back(json{{"candidate", r.candidate()},   {"attempt", r.attempt()},
                           {"status", r.status()},         {"message", r.message()},
                           {"value", r.value()},           {"summary", to_json(r.summary())},
                           {"run_time_s", r.run_time_s()}, {"queue_s", r.queue_s()}});
  }
  return json{{"learner_id", s.learner_id()}, {"incarnation", s.incarnation()},
              {"batch", s.batch()},           {"worker_id", s.worker_id()},
              {"results", std::move(results)}};
}

json to_json(const imp::msg::LearnerProgress& s) {
  return json{{"learner_id", s.learner_id()},   {"experiment", s.experiment()},
              {"algorithm", s.algorithm()},     {"state", s.state()},
              {"evaluations", s.evaluations()}, {"budget", s.budget()},
              {"best_value", s.best_value()},   {"evaluations_per_s", s.evaluations_per_s()},
              {"workers", s.workers()},         {"in_flight", s.in_flight()},
              {"run_dir", s.run_dir()}};
}

json to_json(const imp::msg::LogRecord& s) {
  return json{{"service", s.service().to_string()}, {"service_id", s.service_id().to_string()}, {"host", s.host().to_string()},
              {"pid", s.pid()},         {"level", s.level().to_string()},           {"time_ns", s.time_ns()},
              {"message", s.message()},  {"seq", s.seq()}};
}

LogEntry to_log_entry(const imp::msg::LogRecord& r) {
  return LogEntry{r.service().to_string(), r.service_id().to_string(), r.host().to_string(),   r.pid(),
                  r.level().to_string(),   r.time_ns(),    r.message()};
}

namespace {

template <class T>
T field(const json& j, const char* name) {
  const auto it = j.find(name);
  if (it == j.end())
    throw std::invalid_argument(std::string("log record: missing \"") + name + "\"");
  try {
    return it->get<T>();
  } catch (const json::exception&) {
    throw std::invalid_argument(std::string("log record: \"") + name + "\" has the wrong type (" +
                                it->type_name() + ")");
  }
}

}  // namespace

LogEntry log_entry_from_json(const json& j) {
  if (!j.is_object()) throw std::invalid_argument("log record: expected an object");
  LogEntry e;
  e.service = field<std::string>(j, "service");
  e.service_id = field<std::string>(j, "service_id");
  e.host = field<std::string>(j, "host");
  e.pid = field<std::uint32_t>(j, "pid");
  e.level = field<std::string>(j, "level");
  e.time_ns = field<std::int64_t>(j, "time_ns");
  e.message = field<std::string>(j, "message");
  return e;
}

}  // namespace imp::logger
