// imp-arm-bridge's configuration file: a good file is read field by field; every bad field
// is an error naming the file and the field.
#include "imp/arm_bridge/bridge_config.hpp"
#include "imp/arm_bridge/servo_gains.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace imp::arm_bridge {
namespace {

nlohmann::json good() {
  return nlohmann::json::parse(R"({
    "arm_id": "omx",
    "serial": {"device": "/dev/ttyUSB0", "baud": 1000000},
    "mode": "host_torque",
    "control_rate_hz": 200,
    "torque_constant_nm_per_a": 1.5,
    "position_margin_rad": 0.05,
    "joints": [
      {"name": "joint1", "id": 11, "min_rad": -2.0, "max_rad": 2.0, "velocity_limit": 2.0,
       "current_limit_a": 1.2},
      {"name": "joint2", "id": 12, "min_rad": -1.5, "max_rad": 1.5, "velocity_limit": 2.0,
       "current_limit_a": 1.2, "kp_max": 10, "kd_max": 0.5}
    ],
    "safe_gains": {"kp": 1.0, "kd": 0.05, "torque_limit": 0.5},
    "rate_limits": {"kp_per_s": 5, "kd_per_s": 0.5},
    "activation_ramp_s": 2.0,
    "watchdog": {"hold_after_s": 0.05, "torque_off_after_s": 0.5, "bus_watchdog_s": 0.1,
                 "lost_link_reads": 4},
    "allowed_commanders": ["learner-1"]
  })");
}

std::string error_of(const nlohmann::json& j) {
  try {
    parse_bridge_config(config::Node(j, "arm.json"));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(BridgeConfig, AGoodFileIsReadFieldByField) {
  const BridgeConfig c = parse_bridge_config(config::Node(good(), "arm.json"));
  EXPECT_EQ(c.arm_id, "omx");
  EXPECT_EQ(c.device, "/dev/ttyUSB0");
  EXPECT_EQ(c.baud, 1000000);
  EXPECT_EQ(c.mode, DriveMode::host_torque);
  EXPECT_DOUBLE_EQ(c.control_rate_hz, 200);
  ASSERT_EQ(c.joints.size(), 2u);
  EXPECT_EQ(c.joints[1].servo_id, 12);
  EXPECT_DOUBLE_EQ(c.joints[1].kp_max, 10);
  EXPECT_DOUBLE_EQ(c.hold_after_s, 0.05);
  EXPECT_EQ(c.lost_link_reads, 4);
  EXPECT_EQ(c.allowed_commanders, std::vector<std::string>{"learner-1"});
  const DriverSetup s = c.driver_setup();
  EXPECT_DOUBLE_EQ(s.max_position_rad[1], 1.5);
  EXPECT_DOUBLE_EQ(s.current_limit_a[0], 1.2);
}

TEST(BridgeConfig, EveryBadFieldIsAnErrorNamingFileAndField) {
  struct Case { const char* pointer; nlohmann::json value; const char* expect; };
  const Case cases[] = {
      {"/serial/baud", 123456, "$.serial.baud"},
      {"/mode", "position", "$.mode"},
      {"/control_rate_hz", 5000, "$.control_rate_hz"},
      {"/joints/1/id", 11, "$.joints[1].id"},
      {"/joints/0/max_rad", -3.0, "$.joints[0].max_rad"},
      {"/joints/0/current_limit_a", 9.0, "$.joints[0].current_limit_a"},
      {"/watchdog/torque_off_after_s", 0.01, "$.watchdog.torque_off_after_s"},
      {"/watchdog/bus_watchdog_s", 0.01, "$.watchdog.bus_watchdog_s"},
      {"/allowed_commanders", nlohmann::json::array(), "$.allowed_commanders"},
      {"/arm_id", "", "$.arm_id"},
      {"/typo", 1, "typo"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good();
    j[nlohmann::json::json_pointer(c.pointer)] = c.value;
    const std::string err = error_of(j);
    EXPECT_NE(err.find("arm.json"), std::string::npos) << c.pointer << ": " << err;
    EXPECT_NE(err.find(c.expect), std::string::npos) << c.pointer << ": " << err;
  }
  nlohmann::json j = good();
  j.erase("joints");
  EXPECT_NE(error_of(j).find("joints"), std::string::npos);
}

TEST(BridgeConfig, AMissingFileIsAnErrorNamingIt) {
  try {
    load_bridge_config("/nonexistent/arm.json");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/arm.json"), std::string::npos);
  }
}

TEST(ServoGains, TheModeFiveModelMapsGainsToRegistersAndBack) {
  const ServoGainScale s = servo_gain_scale(1.78);
  // kp per P unit = kt * 2.69 mA * 4096 / (2 pi) / 128
  EXPECT_NEAR(s.kp_per_p_tbl, 1.78 * 2.69e-3 * 4096 / (2 * M_PI) / 128, 1e-12);
  EXPECT_NEAR(s.kd_per_d_tbl, 1.78 * 2.69e-3 * 4096 / (2 * M_PI) / 16 * 1e-3, 1e-15);
  const std::uint16_t p = gain_to_tbl(10.0, s.kp_per_p_tbl);
  EXPECT_NEAR(tbl_to_gain(p, s.kp_per_p_tbl), 10.0, s.kp_per_p_tbl / 2);
  EXPECT_EQ(gain_to_tbl(-1.0, s.kp_per_p_tbl), 0);
  EXPECT_EQ(gain_to_tbl(1e9, s.kp_per_p_tbl), kMaxGainTbl);
  const ServoGainScale o = servo_gain_scale(1.78, 0.5, 0.01);
  EXPECT_DOUBLE_EQ(o.kp_per_p_tbl, 0.5);
  EXPECT_EQ(gain_to_tbl(10.0, o.kp_per_p_tbl), 20);
}

}  // namespace
}  // namespace imp::arm_bridge
