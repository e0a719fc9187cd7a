#pragma once
// The simulator's side of the live contract: the scene's learner arm as an ArmDriver, so that
// imp-physics --role live runs the very same bridge logic (lifecycle, limits, watchdog,
// e-stop) as imp-arm-bridge and cannot be told apart from it on the live topics.
//
// The servos are modelled as the emulator models them (docs/arm-bridge-emulator.md):
//   host_torque (mode 0): tau = kt x Goal Current (clamped to the Current Limit);
//   servo_pd (mode 5): every physics step, I = (P/128) e + (D/16) de per 1 ms in ticks and
//   current units (2.69 mA), clipped to Goal Current, tau = kt I;
//   torque off: no torque (the arm falls under gravity, as a real one does).
// Time: each read() first advances the world by one control period under the goals written
// last, then reports the state (so a cycle's goals act until the next cycle, as on a servo).
// Partner: with a path (LiveArmOptions::partner_path) the scene's spring_to_path partner acts
// as in an episode (physics/episode.cpp): the interaction spring pulls the end effector towards
// the path point, or towards a point-mass body that the path drives through its own spring; the
// path runs on the arm's simulated clock, for as long as the role runs. Without a path there is
// no partner, as on a real arm.
// No DDS, no clock: the caller decides when to call read().

#include "imp/arm_bridge/arm_driver.hpp"
#include "imp/physics/physics_world.hpp"
#include "imp/physics/scene.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace imp::physics {

/// The partner path at simulated time t (s, 0 at construction): position (m), velocity (m/s).
using PartnerPath = std::function<void(double t, Eigen::Vector3d& position, Eigen::Vector3d& velocity)>;

struct LiveArmOptions {
  double control_period = 0.01;   // s per read(): the bridge's control period
  double physics_dt = 0.0005;     // s per physics step (the servo loop's rate in servo_pd)
  double torque_constant = 1.78;  // N m/A, as the emulator's kTorqueConstant
  PartnerPath partner_path;       // empty: no partner (the scene's partner is ignored)
};

/// Where the partner is after the last read() (or at construction), world frame.
struct LivePartner {
  int kind = 0;  ///< 0 none, 1 spring to the path point, 2 spring to a body the path drives
  double time = 0.0;                                   ///< s, simulated
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, the spring's partner end
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s
  Eigen::Vector3d path = Eigen::Vector3d::Zero();      ///< m, the path point
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();    ///< m, the end effector
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     ///< N, the spring's force on the end effector
  double spring_energy = 0.0;                          ///< J
};

class LiveArm : public arm_bridge::ArmDriver {
 public:
  /// Throws std::invalid_argument for a bad period or step, or a partner path with a scene
  /// whose partner is not spring_to_path.
  LiveArm(const Scene& scene, LiveArmOptions options);
  ~LiveArm() override;

  std::size_t joints() const override { return n_; }
  std::string configure(const arm_bridge::DriverSetup& setup) override;
  std::string set_torque(bool on) override;
  arm_bridge::ArmReading read() override;
  std::string write(const std::vector<arm_bridge::JointGoal>& goals) override;

  /// Simulated time, s (whole physics steps).
  double time() const { return time_; }
  const PhysicsWorld& world() const { return *world_; }
  /// The partner after the last read(); kind 0 when there is none.
  const LivePartner& partner() const { return partner_; }
  /// Test hook: latch a hardware error on a joint (the servo turns its torque off).
  void raise_hardware_error(std::size_t joint, std::uint8_t bits);

 private:
  double joint_torque(std::size_t j, double q, double qd) const;
  /// The interaction spring's state now (the end effector to the body or path point).
  void update_partner();

  Scene scene_;
  LiveArmOptions options_;
  std::unique_ptr<PhysicsWorld> world_;
  std::size_t arm_;
  std::size_t n_;
  std::size_t substeps_;
  arm_bridge::DriverSetup setup_;
  bool configured_ = false;
  bool torque_ = false;
  std::vector<arm_bridge::JointGoal> goals_;
  std::vector<double> current_;        // A, last step's current per joint
  std::vector<std::uint8_t> hw_error_;
  double time_ = 0.0;
  bool has_partner_ = false, has_body_ = false;
  Eigen::Vector3d body_p_ = Eigen::Vector3d::Zero(), body_v_ = Eigen::Vector3d::Zero();
  LivePartner partner_;
};

}  // namespace imp::physics
