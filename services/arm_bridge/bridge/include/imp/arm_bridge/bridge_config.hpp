#pragma once
// imp-arm-bridge's configuration file (JSON; docs/arm-bridge.md gives every field). Every
// field is checked; an error names the file, the JSON path and what was expected.

#include "imp/arm_bridge/arm_driver.hpp"
#include "imp/common/json_config.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace imp::arm_bridge {

struct JointConfig {
  std::string name;
  int servo_id = 1;                  // DYNAMIXEL ID, 0..252
  double min_rad = -1.5;             // joint position limits, rad (also the servos' EEPROM limits)
  double max_rad = 1.5;
  double velocity_limit = 2.0;       // rad/s: targets move no faster; a faster joint is braked
  double current_limit_a = 1.5;      // A: the goal current never exceeds it (Current Limit 38)
  double kp_max = 20.0;              // N m/rad: commanded stiffness is clamped to it
  double kd_max = 1.0;               // N m s/rad
};

struct BridgeConfig {
  std::string file;                  // where it was read from (for messages)
  std::string arm_id = "arm";
  std::string device;                // serial port, e.g. /dev/ttyUSB0
  int baud = 1000000;
  double latency_timer_ms = 16.0;    // the USB adapter's latency timer the read timeouts allow for
  int return_delay_us = -1;          // Return Delay Time to write (0..508 us); -1 leaves it
  DriveMode mode = DriveMode::servo_pd;
  double control_rate_hz = 100.0;
  double torque_constant = 1.78;     // N m/A at the output shaft (XM430-W350: 4.1 N m / 2.3 A)
  double position_margin = 0.05;     // rad inside each limit that targets may not enter
  std::vector<JointConfig> joints;
  double safe_kp = 2.0;              // N m/rad: the hold after a command watchdog timeout
  double safe_kd = 0.1;              // N m s/rad
  double safe_torque_limit = 1.0;    // N m
  double kp_rate = 20.0;             // N m/rad per s: how fast kp may change
  double kd_rate = 1.0;              // N m s/rad per s
  double activation_ramp_s = 1.0;    // s over which the gains go from the safe to the commanded
  double hold_after_s = 0.1;         // no valid command for this long: hold with safe gains
  double torque_off_after_s = 1.0;   // and for this long: torque off (back to inactive)
  double bus_watchdog_s = 0.1;       // the servos' Bus Watchdog (0.02..2.54 s, 0 = off)
  int lost_link_reads = 5;           // failed reads in a row that mean the link is lost
  std::vector<std::string> allowed_commanders;  // ids allowed to command (at least one)
  // servo_pd: the gain register per SI gain (servo_gains.hpp); 0 = from the mode-5 model.
  double kp_per_p_tbl = 0.0;         // N m/rad per Position P Gain unit
  double kd_per_d_tbl = 0.0;         // N m s/rad per Position D Gain unit

  double period_s() const { return 1.0 / control_rate_hz; }
  DriverSetup driver_setup() const;
};

/// Reads and checks a configuration document; `node.file()` names it in errors.
BridgeConfig parse_bridge_config(const config::Node& node);
/// Throws config::ConfigError naming the file (missing, bad JSON, bad field).
BridgeConfig load_bridge_config(const std::string& path);

}  // namespace imp::arm_bridge
