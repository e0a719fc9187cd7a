// The bounds the IDL states are the bounds the readers enforce. Reads idl/imp.idl and
// idl/live.idl, finds every string and sequence field, takes its bound from its type
// (string<N>, sequence<T, N>), and checks that a sample with the field at its bound is
// accepted and one past it refused:
// - every string<N> (also the strings of a sequence<string<N>, M>) on the wire, through the
//   reader's decoder (GuardedPubSub): a payload with the string at N characters decodes; the
//   same payload with it 8 characters longer, or with a NUL inside, is refused (the generated
//   decoder would cut both to an allowed-looking value; idl/bounded_strings.cmake makes it
//   refuse them);
// - every sequence with imp::dds::within_contract, one element past the bound.
// A field without a bound in its type, or without a check here, fails the test: a new field
// cannot slip in unbounded.
#include "imp/dds/contract_bounds.hpp"
#include "imp/dds/endpoints.hpp"

#include "wire_payload.hpp"

#include <imp/msg/impPubSubTypes.h>
#include <imp/msg/livePubSubTypes.h>

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace imp::dds {
namespace {

struct IdlField {
  std::string name;        ///< "Struct.field", or "Struct.field[]" for the strings of a sequence
  std::size_t bound = 0;   ///< 0: none in its type
  bool text = false;       ///< a string: checked on the wire
};

std::vector<IdlField> read_idl(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot read " << path;
  const std::regex struct_open(R"(^\s*struct\s+(\w+)\s*\{)");
  // string, string<N>, sequence<T>, sequence<T, N>, sequence<string<M>, N>, then the name.
  const std::regex field(
      R"(^\s*(?:@key\s+)?(string(?:<(\d+)>)?|sequence<\s*(string(?:<(\d+)>)?|\w+)\s*(?:,\s*(\d+))?\s*>)\s+(\w+)\s*;)");
  std::vector<IdlField> out;
  std::string current, line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, struct_open)) {
      current = m[1];
      continue;
    }
    if (current.empty() || !std::regex_search(line, m, field)) continue;
    const std::string type = m[1], name = current + "." + m[6].str();
    if (type.rfind("string", 0) == 0) {
      out.push_back({name, m[2].matched ? std::stoul(m[2]) : 0, true});
      continue;
    }
    out.push_back({name, m[5].matched ? std::stoul(m[5]) : 0, false});
    if (m[3].str().rfind("string", 0) == 0) {  // a sequence of strings: their bound too
      out.push_back({name + "[]", m[4].matched ? std::stoul(m[4]) : 0, true});
    }
  }
  return out;
}

// within_contract of a sample whose field `name` holds n characters or elements.
using Check = std::function<bool(std::size_t)>;

template <class T, class Set>
Check check(Set set) {
  return [set](std::size_t n) {
    T sample;
    set(sample, n);
    return within_contract(sample);
  };
}
std::vector<double> values(std::size_t n) { return std::vector<double>(n, 0.5); }

msg::EpisodeResult one_result() {
  msg::EpisodeResult r;
  r.results().resize(1);
  return r;
}
msg::EpisodeRequest one_candidate() {
  msg::EpisodeRequest r;
  r.candidates().resize(1);
  return r;
}

// Whether the reader takes a payload whose string<N> member holds n characters, as written,
// grown by 8 characters (every later member keeps its alignment), or with a NUL inside.
enum class Wire { as_written, grown, nul_inside };
using WireCheck = std::function<bool(std::size_t, Wire)>;

template <class PubSub, class T, class Set>
WireCheck wire_check(Set set) {
  return [set](std::size_t n, Wire how) {
    T sample;
    set(sample, std::string(n, 'Q'));
    const auto written = test::wire<PubSub>(sample);
    const auto payload = how == Wire::nul_inside ? test::nul_inside(written, n, 'Q')
                                                 : test::grow_string(written, n, 'Q', how == Wire::grown ? 8 : 0);
    GuardedPubSub<PubSub> reader;
    T out;
    return reader.deserialize(payload.get(), &out);
  };
}

std::map<std::string, WireCheck> wire_checks() {
  using namespace msg;
  std::map<std::string, WireCheck> c;
#define IMP_WIRE(Type, field) \
  c[#Type "." #field] = wire_check<Type##PubSubType, Type>([](Type& s, const std::string& v) { s.field(v); })
  IMP_WIRE(ServiceStatus, service_id);
  IMP_WIRE(ServiceStatus, kind);
  IMP_WIRE(ServiceStatus, host);
  IMP_WIRE(ServiceStatus, state);
  IMP_WIRE(ServiceStatus, build_id);
  IMP_WIRE(Scene, scene_hash);
  IMP_WIRE(Policy, policy_hash);
  IMP_WIRE(TrajectoryRequest, trajectory_id);
  IMP_WIRE(TrajectoryRequest, scene_hash);
  IMP_WIRE(Trajectory, trajectory_id);
  IMP_WIRE(EpisodeRequest, worker_id);
  IMP_WIRE(EpisodeRequest, learner_id);
  IMP_WIRE(EpisodeRequest, scene_hash);
  IMP_WIRE(EpisodeRequest, trajectory_id);
  IMP_WIRE(EpisodeRequest, policy_hash);
  IMP_WIRE(EpisodeResult, learner_id);
  IMP_WIRE(EpisodeResult, worker_id);
  IMP_WIRE(LearnerProgress, learner_id);
  IMP_WIRE(LearnerProgress, algorithm);
  IMP_WIRE(LearnerProgress, state);
  IMP_WIRE(LogRecord, service);
  IMP_WIRE(LogRecord, service_id);
  IMP_WIRE(LogRecord, host);
  IMP_WIRE(LogRecord, level);
  IMP_WIRE(ArmState, arm_id);
  IMP_WIRE(ImpedanceCommand, arm_id);
  IMP_WIRE(ImpedanceCommand, commander_id);
  IMP_WIRE(Setpoint, arm_id);
  IMP_WIRE(Setpoint, commander_id);
  IMP_WIRE(EStop, arm_id);
  IMP_WIRE(EStop, operator_id);
  IMP_WIRE(EStop, reason);
  IMP_WIRE(ArmStatus, arm_id);
  IMP_WIRE(ArmStatus, service_id);
  IMP_WIRE(ArmStatus, state);
  IMP_WIRE(ArmStatus, mode);
  IMP_WIRE(ArmStatus, last_error);
  IMP_WIRE(ArmStatus, estop_operator);
  IMP_WIRE(PartnerState, arm_id);
  IMP_WIRE(Scene, json);
  IMP_WIRE(Policy, json);
  IMP_WIRE(TrajectoryRequest, spec_json);
  IMP_WIRE(Trajectory, error);
  IMP_WIRE(LearnerProgress, experiment);
  IMP_WIRE(LearnerProgress, run_dir);
  IMP_WIRE(LogRecord, message);
#undef IMP_WIRE
  // Strings inside a sequence or a nested struct.
  c["ServiceStatus.request_writers[]"] = wire_check<ServiceStatusPubSubType, ServiceStatus>(
      [](ServiceStatus& s, const std::string& v) { s.request_writers().emplace_back(v); });
  c["ArmStatus.faults[]"] = wire_check<ArmStatusPubSubType, ArmStatus>(
      [](ArmStatus& s, const std::string& v) { s.faults().emplace_back(v); });
  c["CandidateResult.message"] = wire_check<EpisodeResultPubSubType, EpisodeResult>(
      [](EpisodeResult& r, const std::string& v) {
        r.results().resize(1);
        r.results()[0].message(v);
      });
  c["EpisodeSummary.reason"] = wire_check<EpisodeResultPubSubType, EpisodeResult>(
      [](EpisodeResult& r, const std::string& v) {
        r.results().resize(1);
        r.results()[0].summary().reason(v);
      });
  return c;
}

std::map<std::string, Check> checks() {
  using namespace msg;
  std::map<std::string, Check> c;
  c["ServiceStatus.request_writers"] =
      check<ServiceStatus>([](auto& s, auto n) { s.request_writers().resize(n); });
  c["Trajectory.q_target"] = check<Trajectory>([](auto& s, auto n) { s.q_target(values(n)); });
  c["Trajectory.qd_target"] = check<Trajectory>([](auto& s, auto n) { s.qd_target(values(n)); });
  c["Trajectory.partner_position"] = check<Trajectory>([](auto& s, auto n) { s.partner_position(values(n)); });
  c["Trajectory.partner_velocity"] = check<Trajectory>([](auto& s, auto n) { s.partner_velocity(values(n)); });
  c["Trajectory.partner_force"] = check<Trajectory>([](auto& s, auto n) { s.partner_force(values(n)); });
  c["CandidateRequest.weights"] = [](std::size_t n) {  // travels inside EpisodeRequest
    auto r = one_candidate();
    r.candidates()[0].weights(values(n));
    return within_contract(r);
  };
  c["EpisodeRequest.candidates"] = check<EpisodeRequest>([](auto& s, auto n) { s.candidates().resize(n); });
  c["EpisodeSummary.tracking_rmse"] = [](std::size_t n) {
    auto r = one_result();
    r.results()[0].summary().tracking_rmse(values(n));
    return within_contract(r);
  };
  c["EpisodeResult.results"] = check<EpisodeResult>([](auto& s, auto n) { s.results().resize(n); });
  // idl/live.idl: its sequences (its strings are string<N>, checked on the wire).
  c["ArmState.q"] = check<ArmState>([](auto& s, auto n) { s.q(values(n)); });
  c["ArmState.qd"] = check<ArmState>([](auto& s, auto n) { s.qd(values(n)); });
  c["ArmState.effort"] = check<ArmState>([](auto& s, auto n) { s.effort(values(n)); });
  c["ArmState.q_target"] = check<ArmState>([](auto& s, auto n) { s.q_target(values(n)); });
  c["ArmState.force"] = check<ArmState>([](auto& s, auto n) { s.force(values(n)); });
  c["ImpedanceCommand.kp"] = check<ImpedanceCommand>([](auto& s, auto n) { s.kp(values(n)); });
  c["ImpedanceCommand.kd"] = check<ImpedanceCommand>([](auto& s, auto n) { s.kd(values(n)); });
  c["ImpedanceCommand.torque_limit"] = check<ImpedanceCommand>([](auto& s, auto n) { s.torque_limit(values(n)); });
  c["ImpedanceCommand.q_target"] = check<ImpedanceCommand>([](auto& s, auto n) { s.q_target(values(n)); });
  c["ImpedanceCommand.qd_target"] = check<ImpedanceCommand>([](auto& s, auto n) { s.qd_target(values(n)); });
  c["ImpedanceCommand.q_reference"] = check<ImpedanceCommand>([](auto& s, auto n) { s.q_reference(values(n)); });
  c["Setpoint.q"] = check<Setpoint>([](auto& s, auto n) { s.q(values(n)); });
  c["Setpoint.qd"] = check<Setpoint>([](auto& s, auto n) { s.qd(values(n)); });
  c["ArmStatus.faults"] = check<ArmStatus>([](auto& s, auto n) { s.faults().resize(n); });
  c["PartnerState.position"] = check<PartnerState>([](auto& s, auto n) { s.position(values(n)); });
  c["PartnerState.velocity"] = check<PartnerState>([](auto& s, auto n) { s.velocity(values(n)); });
  c["PartnerState.path"] = check<PartnerState>([](auto& s, auto n) { s.path(values(n)); });
  c["PartnerState.anchor"] = check<PartnerState>([](auto& s, auto n) { s.anchor(values(n)); });
  c["PartnerState.force"] = check<PartnerState>([](auto& s, auto n) { s.force(values(n)); });
  return c;
}

TEST(IdlBounds, EveryStringAndSequenceStatesABoundThatTheReadersEnforce) {
  std::vector<IdlField> fields = read_idl(IMP_SOURCE_DIR "/idl/imp.idl");
  const std::vector<IdlField> live = read_idl(IMP_SOURCE_DIR "/idl/live.idl");
  ASSERT_GT(fields.size(), 40u) << "idl/imp.idl: its fields were not found (has the syntax changed?)";
  ASSERT_GT(live.size(), 25u) << "idl/live.idl: its fields were not found";
  fields.insert(fields.end(), live.begin(), live.end());
  const auto table = checks();
  const auto wire = wire_checks();
  std::set<std::string> seen;
  for (const IdlField& f : fields) {
    SCOPED_TRACE(f.name);
    seen.insert(f.name);
    EXPECT_GT(f.bound, 0u) << f.name << ": no bound in its type (string<N>, sequence<T, N>)";
    if (f.bound == 0) continue;
    if (f.text) {
      const auto w = wire.find(f.name);
      if (w == wire.end()) {
        ADD_FAILURE() << f.name << ": no wire check in this test (add one)";
        continue;
      }
      EXPECT_TRUE(w->second(f.bound, Wire::as_written)) << f.name << ": refused at its bound " << f.bound;
      EXPECT_FALSE(w->second(f.bound, Wire::grown)) << f.name << ": accepted past its bound " << f.bound;
      EXPECT_FALSE(w->second(f.bound, Wire::nul_inside)) << f.name << ": accepted with a NUL inside";
      continue;
    }
    const auto c = table.find(f.name);
    if (c == table.end()) {
      ADD_FAILURE() << f.name << ": no check in this test (add one, and to within_contract)";
      continue;
    }
    EXPECT_TRUE(c->second(f.bound)) << f.name << ": refused at its bound " << f.bound;
    EXPECT_FALSE(c->second(f.bound + 1)) << f.name << ": accepted past its bound " << f.bound;
  }
  for (const auto& [name, c] : table) {
    EXPECT_TRUE(seen.count(name)) << name << ": checked here but not found in the IDL";
  }
  for (const auto& [name, c] : wire) {
    EXPECT_TRUE(seen.count(name)) << name << ": checked here but not found in the IDL";
  }
}

}  // namespace
}  // namespace imp::dds
