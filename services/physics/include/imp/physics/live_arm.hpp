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
// No DDS, no clock: the caller decides when to call read().

#include "imp/arm_bridge/arm_driver.hpp"
#include "imp/physics/physics_world.hpp"
#include "imp/physics/scene.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace imp::physics {

struct LiveArmOptions {
  double control_period = 0.01;   // s per read(): the bridge's control period
  double physics_dt = 0.0005;     // s per physics step (the servo loop's rate in servo_pd)
  double torque_constant = 1.78;  // N m/A, as the emulator's kTorqueConstant
};

class LiveArm : public arm_bridge::ArmDriver {
 public:
  /// Throws std::invalid_argument for a bad period or step.
  LiveArm(const Scene& scene, LiveArmOptions options);
  ~LiveArm() override;

  std::size_t joints() const override { return n_; }
  std::string configure(const arm_bridge::DriverSetup& setup) override;
  std::string set_torque(bool on) override;
  arm_bridge::ArmReading read() override;
  std::string write(const std::vector<arm_bridge::JointGoal>& goals) override;

  /// Simulated time, s (whole physics steps).
  double time() const { return time_; }
  /// The interaction force the scene's partner would measure is not modelled live: empty.
  const PhysicsWorld& world() const { return *world_; }
  /// Test hook: latch a hardware error on a joint (the servo turns its torque off).
  void raise_hardware_error(std::size_t joint, std::uint8_t bits);

 private:
  double joint_torque(std::size_t j, double q, double qd) const;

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
};

}  // namespace imp::physics
