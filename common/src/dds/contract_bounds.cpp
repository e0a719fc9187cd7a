#include "imp/dds/contract_bounds.hpp"

namespace imp::dds {
namespace {

// Sequence bounds, as in the IDL's types (the patched decoders refuse a count over them on the
// wire; generated vectors carry no bound to read them from, so idl_bounds_test holds these
// to the IDL). Strings know their own bound (fixed_string<N>, bounded_text<N>).
constexpr std::size_t max_request_writers = 1024;
constexpr std::size_t max_candidates = 256, max_weights = 10000;
constexpr std::size_t max_joint_values = 16, max_trajectory_values = 1000001 * 16;
constexpr std::size_t max_faults = 16;

template <class Text>
bool fits(const Text& s) {
  return s.size() <= Text::max_size;
}

}  // namespace

bool within_contract(const msg::ServiceStatus& s) {
  if (s.request_writers().size() > max_request_writers) return false;
  for (const auto& w : s.request_writers()) {
    if (!fits(w)) return false;
  }
  return true;
}

bool within_contract(const msg::Scene& s) { return fits(s.json()); }

bool within_contract(const msg::Policy& s) { return fits(s.json()); }

bool within_contract(const msg::TrajectoryRequest& s) { return fits(s.spec_json()); }

bool within_contract(const msg::Trajectory& s) {
  return fits(s.error()) && s.q_target().size() <= max_trajectory_values &&
         s.qd_target().size() <= max_trajectory_values &&
         s.partner_position().size() <= max_trajectory_values &&
         s.partner_velocity().size() <= max_trajectory_values &&
         s.partner_force().size() <= max_trajectory_values;
}

bool within_contract(const msg::EpisodeRequest& s) {
  if (s.candidates().size() > max_candidates) return false;
  for (const auto& c : s.candidates()) {
    if (c.weights().size() > max_weights) return false;
  }
  return true;
}

bool within_contract(const msg::EpisodeResult& s) {
  if (s.results().size() > max_candidates) return false;
  for (const auto& r : s.results()) {
    if (!fits(r.message()) || !fits(r.summary().reason()) ||
        r.summary().tracking_rmse().size() > max_joint_values) {
      return false;
    }
  }
  return true;
}

bool within_contract(const msg::LearnerProgress& s) {
  return fits(s.experiment()) && fits(s.run_dir());
}

bool within_contract(const msg::LogRecord& s) { return fits(s.message()); }

bool within_contract(const msg::ArmState& s) {
  return s.q().size() <= 16 && s.qd().size() <= 16 && s.effort().size() <= 16 &&
         s.q_target().size() <= 16 && s.force().size() <= 3;
}

bool within_contract(const msg::ImpedanceCommand& s) {
  return s.kp().size() <= 16 && s.kd().size() <= 16 && s.torque_limit().size() <= 16 &&
         s.q_target().size() <= 16 && s.qd_target().size() <= 16 && s.q_reference().size() <= 4096;
}

bool within_contract(const msg::Setpoint& s) { return s.q().size() <= 16 && s.qd().size() <= 16; }

bool within_contract(const msg::ArmStatus& s) {
  if (s.faults().size() > max_faults) return false;
  for (const auto& f : s.faults()) {
    if (!fits(f)) return false;
  }
  return true;
}

bool within_contract(const msg::PartnerState& s) {
  return s.position().size() <= 3 && s.velocity().size() <= 3 && s.path().size() <= 3 &&
         s.anchor().size() <= 3 && s.force().size() <= 3;
}

}  // namespace imp::dds
