#include "imp/logger/live_json.hpp"

namespace imp::logger {

using nlohmann::json;

json to_json(const imp::msg::ArmState& s) {
  return json{{"arm_id", s.arm_id().to_string()},
              {"sequence_number", s.sequence_number()},
              {"time_ns", s.time_ns()},
              {"cycle", s.cycle()},
              {"mode", s.mode()},
              {"lifecycle", s.lifecycle()},
              {"torque_enabled", s.torque_enabled()},
              {"q", s.q()},
              {"qd", s.qd()},
              {"effort", s.effort()},
              {"q_target", s.q_target()},
              {"force", s.force()},
              {"fault_flags", s.fault_flags()}};
}

json to_json(const imp::msg::ImpedanceCommand& s) {
  return json{{"arm_id", s.arm_id().to_string()},
              {"commander_id", s.commander_id().to_string()},
              {"sequence_number", s.sequence_number()},
              {"time_ns", s.time_ns()},
              {"request", s.request()},
              {"kp", s.kp()},
              {"kd", s.kd()},
              {"torque_limit", s.torque_limit()},
              {"q_target", s.q_target()},
              {"qd_target", s.qd_target()},
              {"reference_period", s.reference_period()},
              {"q_reference", s.q_reference()}};
}

json to_json(const imp::msg::Setpoint& s) {
  return json{{"arm_id", s.arm_id().to_string()},
              {"commander_id", s.commander_id().to_string()},
              {"sequence_number", s.sequence_number()},
              {"time_ns", s.time_ns()},
              {"q", s.q()},
              {"qd", s.qd()}};
}

json to_json(const imp::msg::EStop& s) {
  return json{{"arm_id", s.arm_id().to_string()},
              {"operator_id", s.operator_id().to_string()},
              {"engage", s.engage()},
              {"reason", s.reason().to_string()},
              {"time_ns", s.time_ns()}};
}

json to_json(const imp::msg::ArmStatus& s) {
  json faults = json::array();
  for (const auto& f : s.faults()) faults.push_back(f.to_string());
  return json{{"arm_id", s.arm_id().to_string()},
              {"service_id", s.service_id().to_string()},
              {"state", s.state().to_string()},
              {"mode", s.mode().to_string()},
              {"faults", faults},
              {"last_error", s.last_error().to_string()},
              {"estop_operator", s.estop_operator().to_string()},
              {"time_ns", s.time_ns()},
              {"control_rate_hz", s.control_rate_hz()},
              {"ramp_progress", s.ramp_progress()},
              {"cycles", s.cycles()},
              {"overruns", s.overruns()},
              {"read_failures", s.read_failures()},
              {"commands_accepted", s.commands_accepted()},
              {"commands_unknown", s.commands_unknown()},
              {"commands_stale", s.commands_stale()},
              {"commands_invalid", s.commands_invalid()},
              {"watchdog_holds", s.watchdog_holds()},
              {"clamps", s.clamps()}};
}

json to_json(const imp::msg::PartnerState& s) {
  return json{{"arm_id", s.arm_id().to_string()},
              {"sequence_number", s.sequence_number()},
              {"time_ns", s.time_ns()},
              {"sim_time", s.sim_time()},
              {"kind", s.kind()},
              {"position", s.position()},
              {"velocity", s.velocity()},
              {"path", s.path()},
              {"anchor", s.anchor()},
              {"force", s.force()},
              {"spring_energy", s.spring_energy()}};
}

}  // namespace imp::logger
