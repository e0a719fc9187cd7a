#include "imp/cli/urdf_import.hpp"

#include "imp/common/json_config.hpp"
#include "imp/common/regular_file.hpp"

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

namespace imp::cli {
namespace {

// Relative agreement asked of values the URDF states twice (geometry and inertia) or that the
// scene fixes (the centre of mass in the middle): URDF files print inertias with about seven
// significant digits.
constexpr double kAgree = 1e-6;
// Offsets that the scene cannot represent at all (a joint off the link's axis) must be zero up
// to rounding of the printed value.
constexpr double kZero = 1e-9;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec(const urdf::Vector3& v) {
  return "(" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + ")";
}

bool close(double a, double b, double tolerance) {
  return std::abs(a - b) <= tolerance * std::max({std::abs(a), std::abs(b), 1e-300});
}

// Collects urdfdom's messages (console_bridge) while it parses, so that a malformed document
// is one error naming the file instead of lines on stderr.
class CollectMessages : public console_bridge::OutputHandler {
 public:
  CollectMessages() { console_bridge::useOutputHandler(this); }
  ~CollectMessages() override { console_bridge::restorePreviousOutputHandler(); }
  CollectMessages(const CollectMessages&) = delete;
  CollectMessages& operator=(const CollectMessages&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

class Importer {
 public:
  Importer(std::string origin, const physics::ArmSpec& template_arm)
      : origin_(std::move(origin)), template_(template_arm) {}

  UrdfImport run(const std::string& xml) {
    urdf::ModelInterfaceSharedPtr model;
    {
      CollectMessages messages;
      model = urdf::parseURDF(xml);
      if (!model) {
        fail("not a URDF document urdfdom can read" +
             (messages.text().empty() ? std::string() : " (" + messages.text() + ")"));
      }
    }
    const urdf::LinkConstSharedPtr root = model->getRoot();
    if (!root) fail("no root link");

    UrdfImport out;
    physics::ArmSpec& arm = out.arm;
    arm.name = model->getName();
    arm.role = template_.role;
    arm.targets = template_.targets;
    arm.links.clear();
    arm.joints.clear();

    // The pedestal: the root and whatever fixed joints without rotation add to it.
    urdf::LinkConstSharedPtr link = root;
    urdf::Vector3 base(0, 0, 0);
    urdf::JointConstSharedPtr joint = only_child(*link);
    while (joint && joint->type == urdf::Joint::FIXED) {
      const urdf::Pose& p = joint->parent_to_joint_origin_transform;
      if (!no_rotation(p)) {
        fail("joint '" + joint->name + "': a fixed joint of the pedestal with a rotation; the scene's "
             "pedestal is vertical (rpy must be 0 0 0)");
      }
      base = base + p.position;
      link = model->getLink(joint->child_link_name);
      joint = only_child(*link);
    }
    if (!joint) fail("no revolute joint: the scene needs an arm of 1 to 32 revolute joints");
    {
      const urdf::Pose& p = joint->parent_to_joint_origin_transform;
      double roll = 0, pitch = 0, yaw = 0;
      p.rotation.getRPY(roll, pitch, yaw);
      if (std::abs(roll) > kZero || std::abs(pitch) > kZero) {
        fail("joint '" + joint->name + "': origin rpy " + num(roll) + " " + num(pitch) + " " +
             num(yaw) + "; the scene's first joint may turn about z only (rpy = 0 0 yaw)");
      }
      base = base + p.position;
      if (base.z < 0) {
        fail("joint '" + joint->name + "': the first joint sits at z = " + num(base.z) +
             "; the scene's pedestal height must be >= 0");
      }
      arm.base_position = {base.x, base.y, 0.0};
      arm.base_height = base.z;
      arm.base_yaw = yaw;
    }

    // The chain: one revolute joint and one moving link at a time.
    while (joint && joint->type != urdf::Joint::FIXED) {
      const urdf::LinkConstSharedPtr child = model->getLink(joint->child_link_name);
      arm.joints.push_back(to_joint(*joint));
      const urdf::JointConstSharedPtr next = only_child(*child);
      double length = 0;
      if (next && next->type != urdf::Joint::FIXED) {
        length = next_offset(*child, *next);
      } else {
        length = tip_length(*child);
      }
      arm.links.push_back(to_link(*child, length, out.notes));
      joint = next;
      link = child;
    }
    // Frames after the tip (an end-effector link): ignored when massless and unbranched.
    while (joint) {
      const urdf::LinkConstSharedPtr frame = model->getLink(joint->child_link_name);
      if (frame->inertial && frame->inertial->mass > 0) {
        fail("joint '" + joint->name + "': a fixed joint to link '" + frame->name +
             "', which has mass; the scene's arm has revolute joints only (merge the link into '" +
             link->name + "')");
      }
      out.notes.push_back("ignored the fixed joint '" + joint->name + "' to the frame '" +
                          frame->name + "' (no mass)");
      joint = only_child(*frame);
    }
    if (arm.links.size() > 32) {
      fail("a chain of " + std::to_string(arm.links.size()) +
           " revolute joints; the scene takes 1 to 32");
    }
    if (template_.joints.size() == arm.joints.size()) {
      for (std::size_t i = 0; i < arm.joints.size(); ++i) {
        physics::JointSpec& j = arm.joints[i];
        const physics::JointSpec& t = template_.joints[i];
        const physics::JointActuation urdf_limits = j.actuation;
        j.actuation = t.actuation;
        j.actuation.torque_limit = urdf_limits.torque_limit;
        j.actuation.velocity_limit = urdf_limits.velocity_limit;
        j.initial = std::min(std::max(t.initial, j.lower), j.upper);
        if (j.initial != t.initial) {
          out.notes.push_back("joint '" + j.name + "': the template's initial angle " +
                              num(t.initial) + " is outside the URDF's limits: " + num(j.initial));
        }
      }
    } else {
      out.notes.push_back("the template arm has " + std::to_string(template_.joints.size()) +
                          " joints, the URDF " + std::to_string(arm.joints.size()) +
                          ": every joint is a torque PID with kp = ki = kd = 0 (passive) and "
                          "starts at 0 rad or its nearest limit; set the gains in the scene");
    }
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw config::ConfigError(origin_ + ": " + what);
  }

  static bool no_rotation(const urdf::Pose& p) {
    double roll = 0, pitch = 0, yaw = 0;
    p.rotation.getRPY(roll, pitch, yaw);
    return std::abs(roll) <= kZero && std::abs(pitch) <= kZero && std::abs(yaw) <= kZero;
  }

  // The link's only child joint (null at the end of the chain); a branch is an error.
  urdf::JointConstSharedPtr only_child(const urdf::Link& link) const {
    if (link.child_joints.size() > 1) {
      std::string names;
      for (const auto& j : link.child_joints) names += (names.empty() ? "'" : ", '") + j->name + "'";
      fail("link '" + link.name + "': branches into the joints " + names +
           "; the scene's arm is a serial chain (one child joint per link)");
    }
    return link.child_joints.empty() ? nullptr : link.child_joints.front();
  }

  physics::JointSpec to_joint(const urdf::Joint& j) const {
    const std::string where = "joint '" + j.name + "': ";
    switch (j.type) {
      case urdf::Joint::REVOLUTE:
        break;
      case urdf::Joint::CONTINUOUS:
        fail(where + "continuous; the scene's joints are revolute with limits inside [-pi, pi]");
      case urdf::Joint::PRISMATIC:
        fail(where + "prismatic; the scene's joints are revolute");
      case urdf::Joint::FLOATING:
      case urdf::Joint::PLANAR:
        fail(where + (j.type == urdf::Joint::FLOATING ? "floating" : "planar") +
             "; the scene's joints are revolute");
      case urdf::Joint::FIXED:
        fail(where + "fixed inside the chain; the scene's links are joined by revolute joints "
             "(merge the two links)");
      default:
        fail(where + "of unknown type; the scene's joints are revolute");
    }
    if (j.mimic) fail(where + "mimics '" + j.mimic->joint_name + "'; the scene's joints are independent");
    physics::JointSpec out;
    out.name = j.name;
    const double axis_norm = std::sqrt(j.axis.x * j.axis.x + j.axis.y * j.axis.y + j.axis.z * j.axis.z);
    if (!(axis_norm > 1e-9)) fail(where + "axis " + vec(j.axis) + " has no direction");
    out.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z) / axis_norm;
    if (!j.limits) fail(where + "no <limit>; the scene needs lower, upper, effort and velocity");
    const urdf::JointLimits& lim = *j.limits;
    if (!(lim.lower >= -M_PI && lim.upper <= M_PI && lim.lower < lim.upper)) {
      fail(where + "limits [" + num(lim.lower) + ", " + num(lim.upper) +
           "]; the scene needs -pi <= lower < upper <= pi");
    }
    if (!(lim.effort > 0)) fail(where + "effort " + num(lim.effort) + "; the scene's torque limit must be > 0");
    if (!(lim.velocity > 0)) {
      fail(where + "velocity " + num(lim.velocity) + "; the scene's velocity limit must be > 0");
    }
    out.lower = lim.lower;
    out.upper = lim.upper;
    if (j.dynamics) {
      if (j.dynamics->friction != 0) {
        fail(where + "<dynamics friction=\"" + num(j.dynamics->friction) +
             "\">; the scene has viscous damping only (friction must be 0)");
      }
      if (!(j.dynamics->damping >= 0)) {
        fail(where + "<dynamics damping=\"" + num(j.dynamics->damping) + "\">; must be >= 0");
      }
      out.damping = j.dynamics->damping;
    } else {
      out.damping = 0;
    }
    // The actuation and the initial angle are not the URDF's to say: passive torque PID at 0
    // rad here, the template's when its joint count agrees (run()).
    out.actuation = physics::JointActuation{};
    out.actuation.kp = out.actuation.ki = out.actuation.kd = 0.0;
    out.initial = std::min(std::max(0.0, out.lower), out.upper);
    out.actuation.torque_limit = lim.effort;
    out.actuation.velocity_limit = lim.velocity;
    return out;
  }

  // The parent link's length: the next joint's offset along the parent's z axis.
  double next_offset(const urdf::Link& parent, const urdf::Joint& next) const {
    const urdf::Pose& p = next.parent_to_joint_origin_transform;
    const std::string where = "joint '" + next.name + "': ";
    if (!no_rotation(p)) {
      fail(where + "origin with a rotation; the scene's links point along z and its joints' frames "
           "are not rotated (rpy must be 0 0 0; turn the axis instead)");
    }
    if (!(p.position.z > 0)) {
      fail(where + "origin " + vec(p.position) + "; the scene needs the joint at (0, 0, length) of '" +
           parent.name + "' with length > 0");
    }
    const double length = p.position.z;
    if (std::abs(p.position.x) > kZero * length || std::abs(p.position.y) > kZero * length) {
      fail(where + "origin " + vec(p.position) + " is off the z axis of '" + parent.name +
           "'; the scene's links are straight along z (x = y = 0)");
    }
    return length;
  }

  // The last link's length: its centre of mass is in the middle.
  double tip_length(const urdf::Link& link) const {
    require_inertial(link);
    const double z = link.inertial->origin.position.z;
    if (!(z > 0)) {
      fail("link '" + link.name + "': centre of mass at " + vec(link.inertial->origin.position) +
           "; the last link's length is twice its height on the z axis, which must be > 0");
    }
    return 2 * z;
  }

  void require_inertial(const urdf::Link& link) const {
    if (!link.inertial) {
      fail("link '" + link.name + "': no <inertial>; the scene needs each moving link's mass and "
           "inertia");
    }
  }

  physics::LinkSpec to_link(const urdf::Link& link, double length,
                            std::vector<std::string>& notes) const {
    require_inertial(link);
    const urdf::Inertial& in = *link.inertial;
    const std::string where = "link '" + link.name + "': ";
    if (!(in.mass > 0)) fail(where + "mass " + num(in.mass) + "; must be > 0");
    if (!no_rotation(in.origin)) {
      fail(where + "<inertial> origin with a rotation; the scene's links are uniform boxes along z "
           "(rpy must be 0 0 0)");
    }
    const urdf::Vector3& com = in.origin.position;
    if (std::abs(com.x) > kZero * length || std::abs(com.y) > kZero * length ||
        !close(com.z, length / 2, kAgree)) {
      fail(where + "centre of mass at " + vec(com) + "; the scene's links are uniform, with the "
           "centre of mass at (0, 0, " + num(length / 2) + ") (half the length " + num(length) + ")");
    }
    const double scale = std::max({std::abs(in.ixx), std::abs(in.iyy), std::abs(in.izz)});
    if (std::abs(in.ixy) > kZero * scale || std::abs(in.ixz) > kZero * scale ||
        std::abs(in.iyz) > kZero * scale) {
      fail(where + "inertia products (ixy, ixz, iyz) = (" + num(in.ixy) + ", " + num(in.ixz) +
           ", " + num(in.iyz) + "); the scene's uniform boxes have none");
    }
    const double m = in.mass;
    const double from_inertia = std::sqrt(6 * in.izz / m);
    const double expected_ixx = m * (from_inertia * from_inertia + length * length) / 12;
    if (!(in.izz > 0) || !close(in.ixx, in.iyy, kAgree) || !close(in.ixx, expected_ixx, kAgree)) {
      fail(where + "inertia (ixx, iyy, izz) = (" + num(in.ixx) + ", " + num(in.iyy) + ", " +
           num(in.izz) + ") is not a uniform square box of length " + num(length) + " and mass " +
           num(m) + "; the scene needs ixx = iyy = m (w^2 + L^2) / 12 and izz = m w^2 / 6 (here: "
           "w = " + num(from_inertia) + ", ixx = " + num(expected_ixx) + ")");
    }
    physics::LinkSpec out;
    out.name = link.name;
    out.length = length;
    out.mass = m;
    out.width = from_inertia;
    // The geometry's width when it says the same: its printed value is exact, the square root
    // of the inertia only close.
    if (const double w = geometry_width(link); w > 0) {
      if (close(w, from_inertia, kAgree)) {
        out.width = w;
      } else {
        notes.push_back(where + "the geometry's width " + num(w) + " disagrees with the inertia's " +
                        num(from_inertia) + ": the inertia's is used");
      }
    }
    return out;
  }

  // The width of the link's first box (x = y) or cylinder (sqrt(3) r: a square box of that
  // width has the cylinder's inertia), 0 when there is neither.
  static double geometry_width(const urdf::Link& link) {
    const urdf::GeometrySharedPtr geometry = link.collision && link.collision->geometry
                                                 ? link.collision->geometry
                                             : link.visual ? link.visual->geometry
                                                           : nullptr;
    if (!geometry) return 0;
    if (geometry->type == urdf::Geometry::BOX) {
      const auto& box = static_cast<const urdf::Box&>(*geometry);
      return box.dim.x == box.dim.y ? box.dim.x : 0;
    }
    if (geometry->type == urdf::Geometry::CYLINDER) {
      return std::sqrt(3.0) * static_cast<const urdf::Cylinder&>(*geometry).radius;
    }
    return 0;
  }

  std::string origin_;
  const physics::ArmSpec& template_;
};

}  // namespace

UrdfImport arm_from_urdf(const std::string& xml, const std::string& origin,
                         const physics::ArmSpec& template_arm) {
  return Importer(origin, template_arm).run(xml);
}

UrdfImport load_urdf_arm(const std::string& path, const physics::ArmSpec& template_arm) {
  // A regular file only (an ifstream on a FIFO blocked for ever), of at most 16 MiB: the
  // largest arm description this importer has a use for is a few hundred KB.
  const std::string xml = files::read_regular_file(path, 16u << 20);
  return arm_from_urdf(xml, path, template_arm);
}

}  // namespace imp::cli
