#include "imp/physics/interaction.hpp"

namespace imp::physics {

SpringState spring_between(const Eigen::Vector3d& self_pos, const Eigen::Vector3d& self_vel,
                           const Eigen::Vector3d& other_pos, const Eigen::Vector3d& other_vel,
                           double stiffness, double damping, double rest_length) {
  SpringState s;
  const Eigen::Vector3d d = other_pos - self_pos;
  const Eigen::Vector3d dv = other_vel - self_vel;
  const double length = d.norm();
  s.elongation = length - rest_length;
  s.elastic_energy = 0.5 * stiffness * s.elongation * s.elongation;
  if (rest_length == 0.0) {
    s.force_on_self = stiffness * d + damping * dv;
  } else if (length > 1e-12) {
    const Eigen::Vector3d u = d / length;
    s.force_on_self = (stiffness * s.elongation + damping * dv.dot(u)) * u;
  }
  return s;
}

}  // namespace imp::physics
