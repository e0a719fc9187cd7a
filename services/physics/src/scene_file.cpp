#include "imp/physics/scene_file.hpp"

#include "imp/common/input_limits.hpp"

#include <cmath>
#include <set>

namespace imp::physics {
namespace {

using config::Node;

using limits::kMaxGain;

// A vector whose every component lies in [-bound, bound].
Eigen::Vector3d bounded_vector3(const Node& n, double bound, const char* bound_text) {
  const Eigen::Vector3d v = n.as_vector3();
  for (std::size_t i = 0; i < 3; ++i) {
    if (std::fabs(v[static_cast<int>(i)]) > bound) {
      n[i].fail(std::string("a number in [-") + bound_text + ", " + bound_text + "]");
    }
  }
  return v;
}

ActuationMode parse_mode(const std::string& text) {
  if (text == "none") return ActuationMode::none;
  if (text == "velocity_motor") return ActuationMode::velocity_motor;
  return ActuationMode::torque_pid;
}

// Defaults for a joint whose file gives a mode but not every gain: the paper arm's gains for
// torque_pid, and stable velocity-motor gains (PHYSICS-PITFALLS.md: kd < 1, kp dt < 2).
JointActuation default_actuation(ActuationMode mode, const JointActuation& paper) {
  JointActuation a = paper;
  a.mode = mode;
  if (mode == ActuationMode::velocity_motor) {
    a.kp = 5.0;
    a.ki = 0.0;
    a.kd = 0.1;
  } else if (mode == ActuationMode::none) {
    a.kp = a.ki = a.kd = 0.0;
  }
  return a;
}

JointActuation parse_actuation(const Node& n, const JointActuation& paper) {
  n.expect_keys({"mode", "kp", "ki", "kd", "torque_limit", "max_impulse", "velocity_limit"});
  const auto mode = parse_mode(n.choice_or("mode", {"none", "torque_pid", "velocity_motor"},
                                           to_string(paper.mode)));
  JointActuation a = default_actuation(mode, paper);
  a.kp = n.number_in_or("kp", 0.0, kMaxGain, a.kp);
  a.ki = n.number_in_or("ki", 0.0, kMaxGain, a.ki);
  a.kd = n.number_in_or("kd", 0.0, kMaxGain, a.kd);
  a.torque_limit = n.number_in_or("torque_limit", 1e-9, kMaxGain, a.torque_limit);
  a.max_impulse = n.number_in_or("max_impulse", 0.0, kMaxGain, a.max_impulse);
  a.velocity_limit = n.number_in_or("velocity_limit", 1e-9, 1e4, a.velocity_limit);
  return a;
}

LinkSpec parse_link(const Node& n, const LinkSpec& fallback) {
  n.expect_keys({"name", "length", "mass", "width"});
  LinkSpec l = fallback;
  l.name = n.string_or("name", l.name);
  l.length = n.number_in_or("length", 1e-6, 1e6, l.length);
  l.mass = n.number_in_or("mass", 1e-9, 1e9, l.mass);
  l.width = n.number_in_or("width", 1e-6, 1e6, l.width);
  return l;
}

JointSpec parse_joint(const Node& n, const JointSpec& fallback) {
  n.expect_keys({"name", "axis", "lower", "upper", "initial", "damping", "actuation"});
  JointSpec j = fallback;
  j.name = n.string_or("name", j.name);
  if (auto axis = n.find("axis")) {
    Eigen::Vector3d a = axis->as_vector3();
    if (a.norm() < 1e-9) axis->fail("a non-zero axis");
    j.axis = a.normalized();
  }
  j.lower = n.number_in_or("lower", -M_PI, M_PI, j.lower);
  j.upper = n.number_in_or("upper", -M_PI, M_PI, j.upper);
  if (!(j.lower < j.upper)) {
    n.at(n.has("upper") ? "upper" : "lower")
        .fail("upper > lower (lower " + std::to_string(j.lower) + ")");
  }
  j.initial = n.number_in_or("initial", -M_PI, M_PI, j.initial);
  if (j.initial < j.lower || j.initial > j.upper) {
    n.at("initial").fail("an angle inside [lower, upper] = [" + std::to_string(j.lower) + ", " +
                         std::to_string(j.upper) + "]");
  }
  j.damping = n.number_in_or("damping", 0.0, kMaxGain, j.damping);
  if (auto act = n.find("actuation")) j.actuation = parse_actuation(*act, fallback.actuation);
  return j;
}

ArmSpec parse_arm(const Node& n) {
  n.expect_keys({"name", "role", "targets", "base", "links", "joints"});
  const ArmSpec paper = paper_arm();
  ArmSpec arm = paper;
  arm.name = n.string_or("name", arm.name);
  arm.role = n.choice_or("role", {"learner", "teacher"}, "learner") == "teacher"
                 ? ArmRole::teacher
                 : ArmRole::learner;
  arm.targets = n.choice_or("targets", {"trajectory", "initial"}, "trajectory") == "initial"
                    ? TargetSource::initial
                    : TargetSource::trajectory;
  if (auto base = n.find("base")) {
    base->expect_keys({"position", "yaw", "height"});
    if (auto p = base->find("position")) arm.base_position = bounded_vector3(*p, 1e6, "1e6");
    arm.base_yaw = base->number_in_or("yaw", -2 * M_PI, 2 * M_PI, arm.base_yaw);
    arm.base_height = base->number_in_or("height", 0.0, 1e6, arm.base_height);
  }
  if (auto links = n.find("links")) {
    if (links->size() == 0 || links->size() > 32) links->fail("an array of 1 to 32 links");
    arm.links.clear();
    for (std::size_t i = 0; i < links->size(); ++i) {
      LinkSpec fallback = i < paper.links.size() ? paper.links[i] : LinkSpec{};
      if (fallback.name.empty()) fallback.name = "L" + std::to_string(i);
      arm.links.push_back(parse_link((*links)[i], fallback));
    }
  }
  const std::size_t count = arm.links.size();
  if (auto joints = n.find("joints")) {
    if (joints->size() != count) {
      joints->fail("an array of " + std::to_string(count) + " joints (one per link)");
    }
    arm.joints.clear();
    for (std::size_t i = 0; i < count; ++i) {
      JointSpec fallback = i < paper.joints.size() ? paper.joints[i] : paper.joints.back();
      fallback.name = "J" + std::to_string(i);
      arm.joints.push_back(parse_joint((*joints)[i], fallback));
    }
  } else {
    if (count != paper.joints.size()) {
      n.fail_message("has " + std::to_string(count) +
                     " links but no 'joints': give one joint per link");
    }
  }
  return arm;
}

// Bounds of the spring modulation: times within 1e6 s (longer than any episode the timing
// bounds allow at 1/60 s), at most 1000 steps, factors in [0, 1000].
constexpr double kMaxModulationTime = 1e6;
constexpr double kMaxSpringFactor = 1e3;
constexpr std::size_t kMaxSpringSteps = 1000;

// A time: a number, or [lo, hi] with lo <= hi that the modulation's seed draws from;
// `positive`: > 0, else >= 0; at most kMaxModulationTime.
DrawnTime parse_drawn_time(const Node& n, bool positive) {
  const char* what = positive
                         ? "a time in (0, 1e6] s or a range [lo, hi] of such times"
                         : "a time in [0, 1e6] s or a range [lo, hi] of such times";
  DrawnTime t;
  if (n.is_array()) {
    if (n.size() != 2) n.fail(what);
    t.lo = n[0].as_number();
    t.hi = n[1].as_number();
    if (!(t.lo <= t.hi)) n.fail("a range [lo, hi] with lo <= hi");
  } else if (n.is_number()) {
    t.lo = t.hi = n.as_number();
  } else {
    n.fail(what);
  }
  if ((positive ? !(t.lo > 0.0) : !(t.lo >= 0.0)) || t.hi > kMaxModulationTime) n.fail(what);
  return t;
}

// A factor of the spring's stiffness or damping; `base` x factor stays within kMaxGain.
double parse_spring_factor(const Node& n, double base, const char* what) {
  const double f = n.as_number();
  if (!(f >= 0.0 && f <= kMaxSpringFactor)) n.fail("a factor in [0, 1000]");
  if (base * f > kMaxGain) {
    n.fail_message(std::string("makes the spring's ") + what + " " + std::to_string(base * f) +
                   ", more than " + std::to_string(kMaxGain));
  }
  return f;
}

std::vector<double> parse_spring_factors(const Node& n, std::size_t count, double base,
                                         const char* what) {
  if (!n.is_array() || n.size() != count) {
    n.fail("an array of " + std::to_string(count) + " factors (one per time)");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(parse_spring_factor(n[i], base, what));
  return out;
}

SpringModulation parse_spring_modulation(const Node& n, const PartnerSpec& p) {
  if (!n.is_object()) n.fail("an object");
  SpringModulation m;
  const std::string type = n.choice("type", {"constant", "steps", "ramp"});
  if (type == "constant") {
    n.expect_keys({"type"});
    return m;
  }
  if (type == "steps") {
    n.expect_keys({"type", "times", "stiffness_factors", "damping_factors", "seed"});
    m.kind = SpringModulationKind::steps;
    const Node times = n.at("times");
    if (!times.is_array() || times.size() < 1 || times.size() > kMaxSpringSteps) {
      times.fail("an array of 1 to 1000 times (s)");
    }
    for (std::size_t i = 0; i < times.size(); ++i) {
      const DrawnTime t = parse_drawn_time(times[i], false);
      // Ordered whatever the seed draws: a range starts where the previous one ends, or later.
      if (i > 0 && t.lo < m.times.back().hi) {
        times[i].fail("a time not before the previous one (its latest is " +
                      std::to_string(m.times.back().hi) + " s)");
      }
      m.times.push_back(t);
    }
    if (!n.has("stiffness_factors") && !n.has("damping_factors")) {
      n.fail_message("needs 'stiffness_factors' or 'damping_factors' (or both)");
    }
    if (auto f = n.find("stiffness_factors")) {
      m.stiffness_factors = parse_spring_factors(*f, m.times.size(), p.stiffness, "stiffness");
    }
    if (auto f = n.find("damping_factors")) {
      m.damping_factors = parse_spring_factors(*f, m.times.size(), p.damping, "damping");
    }
  } else {
    n.expect_keys({"type", "start_time", "duration", "stiffness_factor", "damping_factor",
                   "shape", "seed"});
    m.kind = SpringModulationKind::ramp;
    if (auto t = n.find("start_time")) m.start_time = parse_drawn_time(*t, false);
    m.duration = parse_drawn_time(n.at("duration"), true);
    if (!n.has("stiffness_factor") && !n.has("damping_factor")) {
      n.fail_message("needs 'stiffness_factor' or 'damping_factor' (or both)");
    }
    if (auto f = n.find("stiffness_factor")) {
      m.stiffness_factor = parse_spring_factor(*f, p.stiffness, "stiffness");
    }
    if (auto f = n.find("damping_factor")) {
      m.damping_factor = parse_spring_factor(*f, p.damping, "damping");
    }
    m.cosine = n.choice_or("shape", {"linear", "cosine"}, "linear") == "cosine";
  }
  m.seed = static_cast<std::uint64_t>(n.integer_in_or("seed", 0, limits::kMaxSeed, 1));
  return m;
}

PartnerSpec parse_partner(const Node& n) {
  n.expect_keys({"type", "stiffness", "damping", "rest_length", "body", "spring_modulation"});
  PartnerSpec p;
  const std::string type =
      n.choice("type", {"none", "spring_to_path", "force", "arm_coupling"});
  if (type == "spring_to_path") p.type = PartnerType::spring_to_path;
  if (type == "force") p.type = PartnerType::force;
  if (type == "arm_coupling") p.type = PartnerType::arm_coupling;
  const bool spring = p.type == PartnerType::spring_to_path || p.type == PartnerType::arm_coupling;
  if (!spring) {
    for (const char* key : {"stiffness", "damping", "rest_length", "body", "spring_modulation"}) {
      if (n.has(key)) n.at(key).fail_message("only a spring partner takes this key");
    }
    return p;
  }
  p.stiffness = n.number_in("stiffness", 0.0, kMaxGain);
  p.damping = n.number_in_or("damping", 0.0, kMaxGain, 0.0);
  p.rest_length = n.number_in_or("rest_length", 0.0, 1e6, 0.0);
  if (auto body = n.find("body")) {
    if (p.type != PartnerType::spring_to_path) {
      body->fail_message("only a spring_to_path partner takes a body");
    }
    body->expect_keys({"mass", "stiffness", "damping"});
    p.body.mass = body->number_in("mass", 1e-9, 1e9);
    p.body.stiffness = body->number_in("stiffness", 0.0, kMaxGain);
    p.body.damping = body->number_in_or("damping", 0.0, kMaxGain, 0.0);
  }
  if (auto m = n.find("spring_modulation")) p.modulation = parse_spring_modulation(*m, p);
  return p;
}

}  // namespace

Scene parse_scene(const Node& n) {
  n.expect_keys({"name", "gravity", "timing", "arms", "partner"});
  Scene scene = default_scene();
  scene.name = n.string_or("name", scene.name);
  if (auto g = n.find("gravity")) scene.gravity = bounded_vector3(*g, 1e4, "1e4");
  if (auto t = n.find("timing")) {
    t->expect_keys({"control_period", "steps", "substeps"});
    scene.timing.control_period = t->number_in_or("control_period", 1e-6, 10.0,
                                                  scene.timing.control_period);
    scene.timing.steps = static_cast<std::size_t>(t->integer_in_or(
        "steps", 0, limits::kMaxEpisodeSteps, static_cast<long long>(scene.timing.steps)));
    scene.timing.substeps = static_cast<std::size_t>(t->integer_in_or(
        "substeps", 1, limits::kMaxSubsteps, static_cast<long long>(scene.timing.substeps)));
    // The cost of one episode is the product: bounded so that no scene makes a worker spend
    // hours on one episode (docs/input-limits.md).
    const unsigned long long physics_steps =
        static_cast<unsigned long long>(scene.timing.steps) * scene.timing.substeps;
    if (physics_steps > static_cast<unsigned long long>(limits::kMaxPhysicsStepsPerEpisode)) {
      t->fail_message("steps x substeps = " + std::to_string(physics_steps) +
                      " physics steps, at most " +
                      std::to_string(limits::kMaxPhysicsStepsPerEpisode) + " per episode");
    }
  }
  if (auto arms = n.find("arms")) {
    if (arms->size() == 0 || arms->size() > 2) arms->fail("an array of 1 or 2 arms");
    scene.arms.clear();
    std::set<std::string> names;
    int learners = 0;
    int teachers = 0;
    for (std::size_t i = 0; i < arms->size(); ++i) {
      ArmSpec arm = parse_arm((*arms)[i]);
      if (!(*arms)[i].has("name")) arm.name = i == 0 ? "arm" : "arm" + std::to_string(i);
      if (!names.insert(arm.name).second) {
        (*arms)[i].at("name").fail("a name no other arm has");
      }
      (arm.role == ArmRole::learner ? learners : teachers) += 1;
      scene.arms.push_back(arm);
    }
    if (learners != 1) arms->fail_message("needs exactly one arm with role 'learner'");
    if (teachers > 1) arms->fail_message("takes at most one arm with role 'teacher'");
  }
  if (auto p = n.find("partner")) {
    scene.partner = parse_partner(*p);
    if (scene.partner.type == PartnerType::arm_coupling &&
        scene.teacher_index() == scene.arms.size()) {
      p->at("type").fail_message("'arm_coupling' needs an arm with role 'teacher' in $.arms");
    }
  }
  return scene;
}

Scene load_scene(const std::string& path) {
  const nlohmann::json doc = config::load_json_file(path);
  return parse_scene(Node(doc, path));
}

nlohmann::json scene_to_json(const Scene& scene) {
  using nlohmann::json;
  auto vec = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json arms = json::array();
  for (const ArmSpec& arm : scene.arms) {
    json links = json::array();
    for (const LinkSpec& l : arm.links) {
      links.push_back({{"name", l.name}, {"length", l.length}, {"mass", l.mass},
                       {"width", l.width}});
    }
    json joints = json::array();
    for (const JointSpec& j : arm.joints) {
      const JointActuation& a = j.actuation;
      joints.push_back({{"name", j.name},
                        {"axis", vec(j.axis)},
                        {"lower", j.lower},
                        {"upper", j.upper},
                        {"initial", j.initial},
                        {"damping", j.damping},
                        {"actuation",
                         {{"mode", to_string(a.mode)},
                          {"kp", a.kp},
                          {"ki", a.ki},
                          {"kd", a.kd},
                          {"torque_limit", a.torque_limit},
                          {"max_impulse", a.max_impulse},
                          {"velocity_limit", a.velocity_limit}}}});
    }
    arms.push_back({{"name", arm.name},
                    {"role", arm.role == ArmRole::teacher ? "teacher" : "learner"},
                    {"targets", arm.targets == TargetSource::initial ? "initial" : "trajectory"},
                    {"base",
                     {{"position", vec(arm.base_position)},
                      {"yaw", arm.base_yaw},
                      {"height", arm.base_height}}},
                    {"links", links},
                    {"joints", joints}});
  }
  json partner = {{"type", to_string(scene.partner.type)}};
  if (scene.partner.type == PartnerType::spring_to_path ||
      scene.partner.type == PartnerType::arm_coupling) {
    partner["stiffness"] = scene.partner.stiffness;
    partner["damping"] = scene.partner.damping;
    partner["rest_length"] = scene.partner.rest_length;
    if (scene.partner.body.mass > 0.0) {
      partner["body"] = {{"mass", scene.partner.body.mass},
                         {"stiffness", scene.partner.body.stiffness},
                         {"damping", scene.partner.body.damping}};
    }
    const SpringModulation& m = scene.partner.modulation;
    auto time = [](const DrawnTime& t) { return t.lo == t.hi ? json(t.lo) : json::array({t.lo, t.hi}); };
    if (m.kind == SpringModulationKind::steps) {
      json times = json::array();
      for (const DrawnTime& t : m.times) times.push_back(time(t));
      json out = {{"type", "steps"}, {"times", times}, {"seed", m.seed}};
      if (!m.stiffness_factors.empty()) out["stiffness_factors"] = m.stiffness_factors;
      if (!m.damping_factors.empty()) out["damping_factors"] = m.damping_factors;
      partner["spring_modulation"] = out;
    } else if (m.kind == SpringModulationKind::ramp) {
      partner["spring_modulation"] = {{"type", "ramp"},
                                      {"start_time", time(m.start_time)},
                                      {"duration", time(m.duration)},
                                      {"stiffness_factor", m.stiffness_factor},
                                      {"damping_factor", m.damping_factor},
                                      {"shape", m.cosine ? "cosine" : "linear"},
                                      {"seed", m.seed}};
    }
  }
  return {{"name", scene.name},
          {"gravity", vec(scene.gravity)},
          {"timing",
           {{"control_period", scene.timing.control_period},
            {"steps", scene.timing.steps},
            {"substeps", scene.timing.substeps}}},
          {"arms", arms},
          {"partner", partner}};
}

}  // namespace imp::physics
