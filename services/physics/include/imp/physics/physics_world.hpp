#pragma once
// The scene's arms as Bullet btMultiBody chains (Featherstone, double precision) in one
// btMultiBodyDynamicsWorld. Joint limits are btMultiBodyJointLimitConstraints solved by the
// engine; velocity motors are btMultiBodyJointMotors. Bullet types stay in the .cpp.
//
// Use: set inputs (joint torques, motor targets, end-effector forces), step(), read the state.
// Inputs apply to the next step() only. Not thread-safe; one world per thread.

#include "imp/physics/scene.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <memory>

namespace imp::physics {

struct EndEffectorState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, world frame (tip of the last link)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s, world frame
};

class PhysicsWorld {
 public:
  explicit PhysicsWorld(const Scene& scene);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  /// Back to the scene's initial state exactly (initial angles, zero velocities, no forces,
  /// no solver history), so that an episode after a reset repeats bit for bit.
  void reset();

  std::size_t arm_count() const;
  std::size_t joint_count(std::size_t arm) const;
  double q(std::size_t arm, std::size_t joint) const;   ///< rad
  double qd(std::size_t arm, std::size_t joint) const;  ///< rad/s
  EndEffectorState end_effector(std::size_t arm) const;
  /// Kinetic + gravitational potential energy of the arm's links (J), potential zero at z = 0.
  double mechanical_energy(std::size_t arm) const;

  void add_joint_torque(std::size_t arm, std::size_t joint, double torque);  ///< N m
  /// Velocity-motor joints: the target velocity (rad/s) and max impulse (N m s) of this step.
  void set_motor(std::size_t arm, std::size_t joint, double velocity, double max_impulse);
  /// A force (N, world frame) at the arm's end effector (applied as force + torque at the COM).
  void add_end_effector_force(std::size_t arm, const Eigen::Vector3d& force);

  /// One physics step of dt seconds; clears the inputs afterwards.
  void step(double dt);

  /// Torque the motor applied during the last step (impulse / dt), N m; 0 for other joints.
  double motor_torque(std::size_t arm, std::size_t joint) const;
  /// Whether the joint's limit constraint pushed during the last step.
  bool limit_active(std::size_t arm, std::size_t joint) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imp::physics
