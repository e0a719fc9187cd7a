#pragma once
// imp::arm_bridge::ArmDriver for N XM430-W350 servos on one serial line (DESIGN.md "Arm
// bridge"): SI units above, Protocol 2.0 below. Per control cycle:
//   read():  ONE Sync Read of 126..135 (Present Current, Velocity, Position) for all servos;
//            only when a status carries the Alert bit (0x80), one more Read of 64..70 (Torque
//            Enable .. Hardware Error Status) from that servo.
//   write(): ONE Sync Write of 102..119 (Goal Current, Goal Velocity = 0, Profile Acceleration
//            and Velocity = 0, Goal Position); in servo_pd, one more Sync Write of 80..85
//            (Position D, I = 0, P) only in a cycle where a P or D value changed.
// Conversions (DYNAMIXEL-FACTS.md §5): tick 2048 = 0 rad, 2π/4096 rad/tick,
// 0.0239691227 rad/s per velocity unit (SDK), 2.69 mA per current unit.
//
// A hardware error is not a failed read: the joint data is valid, ok stays true, the bits are in
// JointReading::hardware_error and ArmReading::error names them ("servo 2: hardware error:
// Overload Error"). ok = false only when the cycle's data could not be read.

#include "imp/arm_bridge/arm_driver.hpp"
#include "imp/dynamixel/bus.hpp"
#include "imp/dynamixel/serial_port.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace imp::dynamixel {

struct DynamixelArmConfig {
  std::string device;                     // e.g. /dev/ttyUSB0, or the emulator's pty
  int baud = 1000000;                     // bit/s; must match the servos' Baud Rate (8)
  std::vector<std::uint8_t> ids{1, 2, 3}; // one servo per joint, base to tip
  double latency_timer_ms = 16.0;         // what the timeouts allow for (Bus)
  int return_delay_us = -1;               // -1: leave Return Delay Time (9); else 0..508, written in configure()
};

class DynamixelArm : public imp::arm_bridge::ArmDriver {
 public:
  /// Opens the port; throws std::runtime_error naming the device, or a bad id list.
  explicit DynamixelArm(DynamixelArmConfig config);

  std::size_t joints() const override { return config_.ids.size(); }
  std::string configure(const imp::arm_bridge::DriverSetup& setup) override;
  std::string set_torque(bool on) override;
  imp::arm_bridge::ArmReading read() override;
  std::string write(const std::vector<imp::arm_bridge::JointGoal>& goals) override;

  // Beyond the seam: diagnostics and recovery.
  /// Reboot (clears a latched hardware error; torque comes back off), then configure again.
  std::string reboot(std::size_t joint);
  /// Bus Watchdog (98) of a joint's servo as the signed register value (-1: tripped), or nullopt.
  std::optional<int> bus_watchdog(std::size_t joint, std::string& error);
  Bus& bus() { return bus_; }
  const SerialPort& port() const { return *port_; }
  const DynamixelArmConfig& config() const { return config_; }
  std::size_t gain_writes() const { return gain_writes_; }

 private:
  std::string configure_servo(std::size_t joint, const imp::arm_bridge::DriverSetup& setup);

  DynamixelArmConfig config_;
  std::unique_ptr<SerialPort> port_;
  Bus bus_;
  bool configured_ = false;
  imp::arm_bridge::DriveMode mode_ = imp::arm_bridge::DriveMode::servo_pd;
  std::vector<std::int32_t> current_limit_units_;
  std::vector<std::int32_t> min_tick_, max_tick_;
  std::vector<bool> torque_on_;
  std::vector<std::optional<std::pair<std::uint16_t, std::uint16_t>>> gains_written_;  // (P, D)
  std::vector<Status> statuses_;  // scratch for the Sync Read
  std::size_t gain_writes_ = 0;
};

}  // namespace imp::dynamixel
