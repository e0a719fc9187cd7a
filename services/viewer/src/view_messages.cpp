#include "imp/viewer/view_messages.hpp"

#include "imp/viewer/arm_kinematics.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace imp::viewer {

using nlohmann::json;

namespace {

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

const char* partner_name(physics::PartnerType t) {
  switch (t) {
    case physics::PartnerType::none: return "none";
    case physics::PartnerType::spring_to_path: return "spring_to_path";
    case physics::PartnerType::force: return "force";
    case physics::PartnerType::arm_coupling: return "arm_coupling";
  }
  return "none";
}

}  // namespace

std::string scene_message(const physics::Scene& scene, const std::vector<Eigen::Vector3d>& path) {
  json arms = json::array();
  for (const physics::ArmSpec& a : scene.arms) {
    json links = json::array(), joints = json::array();
    for (const auto& l : a.links) links.push_back({{"name", l.name}, {"length", l.length}, {"width", l.width}});
    for (const auto& j : a.joints) {
      joints.push_back({{"name", j.name}, {"axis", vec(j.axis)}, {"lower", j.lower}, {"upper", j.upper}});
    }
    arms.push_back({{"name", a.name},
                    {"role", a.role == physics::ArmRole::learner ? "learner" : "teacher"},
                    {"base", {{"position", vec(a.base_position)}, {"yaw", a.base_yaw}, {"height", a.base_height}}},
                    {"links", links},
                    {"joints", joints}});
  }
  json points = json::array();
  for (const auto& p : path) points.push_back(vec(p));
  return json{{"name", scene.name},
              {"gravity", vec(scene.gravity)},
              {"control_period", scene.timing.control_period},
              {"learner", scene.learner_index()},
              {"arms", arms},
              {"partner",
               {{"type", partner_name(scene.partner.type)},
                {"stiffness", scene.partner.stiffness},
                {"damping", scene.partner.damping},
                {"rest_length", scene.partner.rest_length},
                {"body_mass", scene.partner.body.mass}}},
              {"path", points}}
      .dump();
}

std::string arm_message(const physics::Scene& scene, const ArmStateView& s) {
  json m{{"arm_id", s.arm_id},
         {"sequence_number", s.sequence_number},
         {"time_ns", s.time_ns},
         {"cycle", s.cycle},
         {"mode", s.mode},
         {"lifecycle", s.lifecycle},
         {"torque_enabled", s.torque_enabled},
         {"q", s.q},
         {"qd", s.qd},
         {"effort", s.effort},
         {"q_target", s.q_target},
         {"force", s.force},
         {"fault_flags", s.fault_flags}};
  json points = json::array();
  json energy = nullptr;
  std::string error;
  try {
    const physics::ArmSpec& arm = scene.learner();
    for (const auto& p : joint_points(arm, s.q)) points.push_back(vec(p));
    if (s.qd.size() == s.q.size()) energy = mechanical_energy(arm, scene.gravity, s.q, s.qd);
  } catch (const std::invalid_argument& e) {
    points = json::array();
    error = std::string("state does not fit the scene's learner arm: ") + e.what();
  }
  m["points"] = points;
  m["end_effector"] = points.empty() ? json(nullptr) : points.back();
  m["energy"] = energy;
  m["error"] = error;
  return m.dump();
}

std::string partner_message(const PartnerStateView& s) {
  std::string error;
  const std::pair<const char*, const std::vector<double>*> vectors[] = {
      {"position", &s.position}, {"velocity", &s.velocity}, {"path", &s.path},
      {"anchor", &s.anchor},     {"force", &s.force}};
  for (const auto& [name, v] : vectors) {
    bool finite = true;
    for (double x : *v) finite = finite && std::isfinite(x);
    if (v->size() != 3 || !finite) {
      error = std::string(name) + ": expected 3 finite values, got " + std::to_string(v->size()) +
              (finite ? "" : " with a non-finite one");
      break;
    }
  }
  return json{{"arm_id", s.arm_id},
              {"sequence_number", s.sequence_number},
              {"time_ns", s.time_ns},
              {"sim_time", s.sim_time},
              {"kind", s.kind},
              {"position", s.position},
              {"velocity", s.velocity},
              {"path", s.path},
              {"anchor", s.anchor},
              {"force", s.force},
              {"spring_energy", s.spring_energy},
              {"error", error}}
      .dump();
}

const char* const scene_schema = R"schema({
  "title": "imp/viewer/scene",
  "description": "What imp-viewer draws: the scene's arms (base, links, joints), the partner and its path (m, world frame, z up)",
  "type": "object",
  "properties": {
    "name": {"type": "string"},
    "gravity": {"type": "array", "items": {"type": "number"}, "description": "m/s^2"},
    "control_period": {"type": "number", "description": "s"},
    "learner": {"type": "integer", "description": "index of the live arm in arms"},
    "arms": {"type": "array", "items": {"type": "object", "properties": {
      "name": {"type": "string"}, "role": {"type": "string"},
      "base": {"type": "object", "properties": {"position": {"type": "array", "items": {"type": "number"}}, "yaw": {"type": "number"}, "height": {"type": "number"}}},
      "links": {"type": "array", "items": {"type": "object", "properties": {"name": {"type": "string"}, "length": {"type": "number"}, "width": {"type": "number"}}}},
      "joints": {"type": "array", "items": {"type": "object", "properties": {"name": {"type": "string"}, "axis": {"type": "array", "items": {"type": "number"}}, "lower": {"type": "number"}, "upper": {"type": "number"}}}}
    }}},
    "partner": {"type": "object", "properties": {"type": {"type": "string"}, "stiffness": {"type": "number"}, "damping": {"type": "number"}, "rest_length": {"type": "number"}, "body_mass": {"type": "number"}}},
    "path": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}, "description": "partner path points, m"}
  }
})schema";

const char* const arm_schema = R"schema({
  "title": "imp/viewer/arm",
  "description": "One imp/arm/state sample of the live arm with its drawing (joint positions from the scene's kinematics)",
  "type": "object",
  "properties": {
    "arm_id": {"type": "string"},
    "sequence_number": {"type": "integer"},
    "time_ns": {"type": "integer", "description": "ns since the Unix epoch"},
    "cycle": {"type": "integer"},
    "mode": {"type": "integer", "description": "0 servo_pd, 1 host_torque"},
    "lifecycle": {"type": "integer", "description": "0 unconfigured, 1 inactive, 2 active, 3 fault, 4 estop"},
    "torque_enabled": {"type": "boolean"},
    "q": {"type": "array", "items": {"type": "number"}, "description": "rad"},
    "qd": {"type": "array", "items": {"type": "number"}, "description": "rad/s"},
    "effort": {"type": "array", "items": {"type": "number"}, "description": "N m"},
    "q_target": {"type": "array", "items": {"type": "number"}, "description": "rad"},
    "force": {"type": "array", "items": {"type": "number"}, "description": "N"},
    "fault_flags": {"type": "integer"},
    "points": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}, "description": "pedestal foot, joint pivots, tip; m, world"},
    "end_effector": {"type": ["array", "null"], "items": {"type": "number"}, "description": "m, world"},
    "energy": {"type": ["number", "null"], "description": "kinetic + potential energy of the links, J"},
    "error": {"type": "string", "description": "why points are empty, or empty"}
  }
})schema";

const char* const partner_schema = R"schema({
  "title": "imp/viewer/partner",
  "description": "One imp/arm/partner sample: the arm's partner and the interaction spring (m, N, world frame, z up)",
  "type": "object",
  "properties": {
    "arm_id": {"type": "string"},
    "sequence_number": {"type": "integer", "description": "that of the imp/arm/state sample of the same cycle"},
    "time_ns": {"type": "integer", "description": "ns since the Unix epoch"},
    "sim_time": {"type": "number", "description": "s, the partner path's clock"},
    "kind": {"type": "integer", "description": "1 spring to the path point, 2 spring to a body the path drives"},
    "position": {"type": "array", "items": {"type": "number"}, "description": "the spring's partner end (body or path point), m"},
    "velocity": {"type": "array", "items": {"type": "number"}, "description": "m/s"},
    "path": {"type": "array", "items": {"type": "number"}, "description": "the path point, m"},
    "anchor": {"type": "array", "items": {"type": "number"}, "description": "the spring's end on the arm (end effector), m"},
    "force": {"type": "array", "items": {"type": "number"}, "description": "spring force on the end effector, N"},
    "spring_energy": {"type": "number", "description": "J"},
    "error": {"type": "string", "description": "why the sample cannot be drawn, or empty"}
  }
})schema";

}  // namespace imp::viewer
