#pragma once
// The seam between the bridge's safety/control layers and the servos (DESIGN.md, "Arm bridge"):
// everything above this interface is in SI units and knows nothing of Protocol 2.0; everything
// below it (DynamixelArm over a serial port, which the emulator answers on a pty) knows nothing
// of impedance or safety. Unit tests of the layers above use a fake of this interface.

#include <cstdint>
#include <string>
#include <vector>

namespace imp::arm_bridge {

// How the servos are driven (docs/arm-bridge.md gives the physics of each).
enum class DriveMode {
  servo_pd,     // Operating Mode 5, current-based position: the servo's own P/D loop, Goal Current caps it
  host_torque,  // Operating Mode 0, current: the bridge computes the torque and writes Goal Current
};

// Set once, with torque off (EEPROM items and the mode need it off).
struct DriverSetup {
  DriveMode mode = DriveMode::servo_pd;
  std::vector<double> current_limit_a;  // per joint, Current Limit (38); the hard ceiling
  std::vector<double> min_position_rad; // per joint, Min/Max Position Limit (52/48)
  std::vector<double> max_position_rad;
  double bus_watchdog_s = 0.1;          // Bus Watchdog (98): 0.02..2.54 s, 0 disables
};

// One servo's state from one cycle's Sync Read.
struct JointReading {
  double position_rad = 0;     // Present Position (132), tick 2048 = 0 rad
  double velocity_rad_s = 0;   // Present Velocity (128)
  double current_a = 0;        // Present Current (126), signed
  std::uint8_t hardware_error = 0;  // Hardware Error Status (70) bits, 0 = none
  bool torque_enabled = false;
};

struct ArmReading {
  bool ok = false;             // false: the cycle's read failed (timeout, CRC, missing servo)
  std::string error;           // why, when !ok (names the servo id when one is at fault)
  std::vector<JointReading> joints;
};

// What one cycle writes to one servo.
struct JointGoal {
  double position_rad = 0;     // servo_pd: Goal Position (116); ignored in host_torque
  double current_a = 0;        // servo_pd: Goal Current (102) as the torque cap (>= 0);
                               // host_torque: the signed current setpoint
  std::uint16_t position_p_tbl = 0;  // servo_pd: Position P Gain (84) register value
  std::uint16_t position_d_tbl = 0;  // servo_pd: Position D Gain (80) register value
};

class ArmDriver {
 public:
  virtual ~ArmDriver() = default;
  virtual std::size_t joints() const = 0;
  // Pings every servo, turns torque off, writes the mode, limits and the Bus Watchdog.
  // Returns "" on success, else what failed. Torque stays off.
  virtual std::string configure(const DriverSetup& setup) = 0;
  // Torque Enable (64) on every servo (one Sync Write). Returns "" or the error.
  virtual std::string set_torque(bool on) = 0;
  // One Sync Read of the present state of every servo.
  virtual ArmReading read() = 0;
  // One Sync Write of the goals (the gain registers are written, in one more Sync Write, only
  // in a cycle where they changed). Returns "" or the error.
  virtual std::string write(const std::vector<JointGoal>& goals) = 0;
};

}  // namespace imp::arm_bridge
