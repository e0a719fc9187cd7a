#include "imp/viewer/arm_kinematics.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>

namespace imp::viewer {
namespace {

void check(const physics::ArmSpec& arm, const std::vector<double>& v, const char* what) {
  if (v.size() != arm.joints.size() || arm.links.size() != arm.joints.size()) {
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(v.size()) +
                                " values for arm '" + arm.name + "' of " +
                                std::to_string(arm.joints.size()) + " joints");
  }
  for (double x : v) {
    if (!std::isfinite(x)) throw std::invalid_argument(std::string(what) + ": not finite");
  }
}

// Each link's orientation (world) and its joint's pivot (world).
struct Frames {
  std::vector<Eigen::Matrix3d> rotation;
  std::vector<Eigen::Vector3d> pivot;
  Eigen::Vector3d tip;
};

Frames frames(const physics::ArmSpec& arm, const std::vector<double>& q) {
  Frames f;
  Eigen::Matrix3d r = Eigen::AngleAxisd(arm.base_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d pivot = arm.base_position + r * Eigen::Vector3d(0, 0, arm.base_height);
  for (std::size_t i = 0; i < q.size(); ++i) {
    r = r * Eigen::AngleAxisd(q[i], arm.joints[i].axis.normalized()).toRotationMatrix();
    f.rotation.push_back(r);
    f.pivot.push_back(pivot);
    pivot += r * Eigen::Vector3d(0, 0, arm.links[i].length);
  }
  f.tip = pivot;
  return f;
}

}  // namespace

std::vector<Eigen::Vector3d> joint_points(const physics::ArmSpec& arm, const std::vector<double>& q) {
  check(arm, q, "joint angles");
  const Frames f = frames(arm, q);
  std::vector<Eigen::Vector3d> points{arm.base_position};
  points.insert(points.end(), f.pivot.begin(), f.pivot.end());
  points.push_back(f.tip);
  return points;
}

double mechanical_energy(const physics::ArmSpec& arm, const Eigen::Vector3d& gravity,
                         const std::vector<double>& q, const std::vector<double>& qd) {
  check(arm, q, "joint angles");
  check(arm, qd, "joint velocities");
  const Frames f = frames(arm, q);
  double energy = 0.0;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < q.size(); ++i) {
    const physics::LinkSpec& link = arm.links[i];
    const Eigen::Vector3d com = f.pivot[i] + f.rotation[i] * Eigen::Vector3d(0, 0, link.length / 2);
    // v = sum_j qd_j axis_j x (com - pivot_j): the chain's Jacobian at the link's centre.
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j <= i; ++j) {
      const Eigen::Vector3d axis = f.rotation[j] * arm.joints[j].axis.normalized();
      v += qd[j] * axis.cross(com - f.pivot[j]);
    }
    omega += qd[i] * (f.rotation[i] * arm.joints[i].axis.normalized());
    const Eigen::Vector3d w = f.rotation[i].transpose() * omega;  // in the link frame
    const double w2 = link.width * link.width, l2 = link.length * link.length;
    const Eigen::Vector3d inertia(link.mass / 12 * (w2 + l2), link.mass / 12 * (w2 + l2),
                                  link.mass / 12 * 2 * w2);
    energy += 0.5 * link.mass * v.squaredNorm() + 0.5 * inertia.dot(w.cwiseProduct(w)) -
              link.mass * gravity.dot(com);
  }
  return energy;
}

}  // namespace imp::viewer
