#include "imp/arm_bridge/bridge_config.hpp"

#include <set>

namespace imp::arm_bridge {

DriverSetup BridgeConfig::driver_setup() const {
  DriverSetup s;
  s.mode = mode;
  for (const auto& j : joints) {
    s.current_limit_a.push_back(j.current_limit_a);
    s.min_position_rad.push_back(j.min_rad);
    s.max_position_rad.push_back(j.max_rad);
  }
  s.bus_watchdog_s = bus_watchdog_s;
  return s;
}

namespace {

// The baud rates an X-series servo can be set to (DYNAMIXEL-FACTS §6.1).
const std::set<long long> kBauds = {9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000,
                                    4500000};

JointConfig parse_joint(const config::Node& j) {
  j.expect_keys({"name", "id", "min_rad", "max_rad", "velocity_limit", "current_limit_a",
                 "kp_max", "kd_max"});
  JointConfig c;
  c.name = j.string("name");
  c.servo_id = static_cast<int>(j.integer_in("id", 0, 252));
  // One turn either side of the centre: what a 12-bit position in mode 0/5 can mean here.
  c.min_rad = j.number_in("min_rad", -3.14159, 3.14159);
  c.max_rad = j.number_in("max_rad", -3.14159, 3.14159);
  if (c.max_rad <= c.min_rad) j.at("max_rad").fail("a number above min_rad");
  c.velocity_limit = j.number_in("velocity_limit", 0.01, 20.0);
  c.current_limit_a = j.number_in("current_limit_a", 0.0, 3.2);  // Current Limit 1193 = 3.21 A
  c.kp_max = j.number_in_or("kp_max", 0.0, 1000.0, c.kp_max);
  c.kd_max = j.number_in_or("kd_max", 0.0, 100.0, c.kd_max);
  return c;
}

}  // namespace

BridgeConfig parse_bridge_config(const config::Node& n) {
  n.expect_keys({"arm_id", "serial", "mode", "control_rate_hz", "torque_constant_nm_per_a",
                 "position_margin_rad", "joints", "safe_gains", "rate_limits",
                 "activation_ramp_s", "watchdog", "allowed_commanders", "servo_pd"});
  BridgeConfig c;
  c.file = n.file();
  c.arm_id = n.string("arm_id");
  if (c.arm_id.empty() || c.arm_id.size() > 63) n.at("arm_id").fail("1 to 63 characters");

  const config::Node serial = n.at("serial");
  serial.expect_keys({"device", "baud", "latency_timer_ms", "return_delay_us"});
  c.latency_timer_ms = serial.number_in_or("latency_timer_ms", 0.0, 100.0, c.latency_timer_ms);
  c.return_delay_us = static_cast<int>(serial.integer_in_or("return_delay_us", -1, 508, -1));
  c.device = serial.string("device");
  if (c.device.empty()) serial.at("device").fail("a device path, e.g. /dev/ttyUSB0");
  const long long baud = serial.integer_in("baud", 9600, 4500000);
  if (!kBauds.count(baud)) {
    serial.at("baud").fail("one of 9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000, 4500000");
  }
  c.baud = static_cast<int>(baud);

  c.mode = n.choice("mode", {"servo_pd", "host_torque"}) == "servo_pd" ? DriveMode::servo_pd
                                                                      : DriveMode::host_torque;
  c.control_rate_hz = n.number_in("control_rate_hz", 1.0, 1000.0);
  c.torque_constant = n.number_in_or("torque_constant_nm_per_a", 0.01, 100.0, c.torque_constant);
  c.position_margin = n.number_in_or("position_margin_rad", 0.0, 0.5, c.position_margin);

  const config::Node joints = n.at("joints");
  if (!joints.is_array() || joints.size() == 0 || joints.size() > 16) {
    joints.fail("an array of 1 to 16 joints");
  }
  std::set<int> ids;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    c.joints.push_back(parse_joint(joints[i]));
    const JointConfig& j = c.joints.back();
    if (!ids.insert(j.servo_id).second) joints[i].at("id").fail("an id not used by another joint");
    if (j.max_rad - j.min_rad <= 2 * c.position_margin) {
      joints[i].fail_message("the range max_rad - min_rad must exceed twice position_margin_rad");
    }
  }

  if (auto g = n.find("safe_gains")) {
    g->expect_keys({"kp", "kd", "torque_limit"});
    c.safe_kp = g->number_in_or("kp", 0.0, 1000.0, c.safe_kp);
    c.safe_kd = g->number_in_or("kd", 0.0, 100.0, c.safe_kd);
    c.safe_torque_limit = g->number_in_or("torque_limit", 0.0, 10.0, c.safe_torque_limit);
  }
  if (auto r = n.find("rate_limits")) {
    r->expect_keys({"kp_per_s", "kd_per_s"});
    c.kp_rate = r->number_in_or("kp_per_s", 1e-3, 1e5, c.kp_rate);
    c.kd_rate = r->number_in_or("kd_per_s", 1e-3, 1e4, c.kd_rate);
  }
  c.activation_ramp_s = n.number_in_or("activation_ramp_s", 0.0, 60.0, c.activation_ramp_s);

  if (auto w = n.find("watchdog")) {
    w->expect_keys({"hold_after_s", "torque_off_after_s", "bus_watchdog_s", "lost_link_reads"});
    c.hold_after_s = w->number_in_or("hold_after_s", 0.005, 10.0, c.hold_after_s);
    c.torque_off_after_s = w->number_in_or("torque_off_after_s", 0.01, 60.0, c.torque_off_after_s);
    if (c.torque_off_after_s <= c.hold_after_s) {
      w->at("torque_off_after_s").fail("a time longer than hold_after_s");
    }
    c.bus_watchdog_s = w->number_in_or("bus_watchdog_s", 0.0, 2.54, c.bus_watchdog_s);
    if (c.bus_watchdog_s != 0.0 && c.bus_watchdog_s < 0.02) {
      w->at("bus_watchdog_s").fail("0 (off) or 0.02 to 2.54 s");
    }
    c.lost_link_reads = static_cast<int>(w->integer_in_or("lost_link_reads", 1, 1000, c.lost_link_reads));
  }
  // The servos must not time out between two of the bridge's cycles.
  if (c.bus_watchdog_s != 0.0 && c.bus_watchdog_s < 2.0 / c.control_rate_hz) {
    n.at("watchdog").fail_message("bus_watchdog_s must be at least two control periods");
  }

  const config::Node allowed = n.at("allowed_commanders");
  if (!allowed.is_array() || allowed.size() == 0) allowed.fail("an array of at least one id");
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    c.allowed_commanders.push_back(allowed[i].as_string());
    if (c.allowed_commanders.back().empty() || c.allowed_commanders.back().size() > 63) {
      allowed[i].fail("an id of 1 to 63 characters");
    }
  }

  if (auto s = n.find("servo_pd")) {
    s->expect_keys({"kp_per_p_tbl", "kd_per_d_tbl"});
    c.kp_per_p_tbl = s->number_in_or("kp_per_p_tbl", 1e-6, 100.0, 0.0);
    c.kd_per_d_tbl = s->number_in_or("kd_per_d_tbl", 1e-9, 10.0, 0.0);
  }
  return c;
}

BridgeConfig load_bridge_config(const std::string& path) {
  const nlohmann::json doc = config::load_json_file(path);
  return parse_bridge_config(config::Node(doc, path));
}

}  // namespace imp::arm_bridge
