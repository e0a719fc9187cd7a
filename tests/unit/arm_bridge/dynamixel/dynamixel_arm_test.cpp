// DynamixelArm (the real driver: termios on a serial device) against the emulator serving a
// real pseudo-terminal in a thread of this process: configure, torque, read/write cycles, the
// arm moving in mode 0 and mode 5, the Bus Watchdog, and each fault named in its error.
#include "imp/arm_emulator/emulator_server.hpp"
#include "imp/dynamixel/dynamixel_arm.hpp"
#include "imp/dynamixel/errors.hpp"
#include "imp/physics/scene_file.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

namespace imp::dynamixel {
namespace {

using arm_bridge::ArmReading;
using arm_bridge::DriveMode;
using arm_bridge::DriverSetup;
using arm_bridge::JointGoal;
using arm_emulator::EmulatedBus;

class DynamixelArmOnPty : public ::testing::Test {
 protected:
  void SetUp() override { start({1, 2, 3}); }

  void start(std::vector<std::uint8_t> arm_ids, int baud = 1000000) {
    arm_emulator::EmulatorConfig c;
    c.scene = physics::load_scene(std::string(IMP_SOURCE_DIR) + "/deploy/scenes/openmanipulator-x.json");
    c.ids = {1, 2, 3};
    c.baud = baud;
    c.return_delay_us = 0;
    server_ = std::make_unique<arm_emulator::EmulatorServer>(c);
    server_->start();
    DynamixelArmConfig a;
    a.device = server_->device_path();
    a.baud = baud;
    a.ids = std::move(arm_ids);
    a.latency_timer_ms = 40;  // generous timeouts: the test machine is shared
    arm_ = std::make_unique<DynamixelArm>(a);
  }

  static DriverSetup setup(DriveMode mode, double watchdog_s = 0.0) {
    DriverSetup s;
    s.mode = mode;
    s.current_limit_a = {2.0, 2.0, 2.0};
    s.min_position_rad = {-1.5, -1.5, -1.7};
    s.max_position_rad = {1.5, 1.4, 1.9};
    s.bus_watchdog_s = watchdog_s;
    return s;
  }

  // Read + write cycles for `seconds` at ~200 Hz with the same goals; the last reading.
  ArmReading cycle(const std::vector<JointGoal>& goals, double seconds) {
    ArmReading r;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      r = arm_->read();
      EXPECT_EQ(arm_->write(goals), "");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return arm_->read();
  }

  std::unique_ptr<arm_emulator::EmulatorServer> server_;
  std::unique_ptr<DynamixelArm> arm_;
};

TEST_F(DynamixelArmOnPty, ConfigureWritesAndReadsBackThenTorqueOn) {
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd, 0.5)), "");
  server_->with_bus([](EmulatedBus& bus) {
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(bus.servo(i).operating_mode(), 5);
      EXPECT_FALSE(bus.servo(i).torque_enabled());
    }
    return 0;
  });
  ArmReading r = arm_->read();
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.joints.size(), 3u);
  for (const auto& j : r.joints) {
    EXPECT_NEAR(j.position_rad, 0.0, 0.002);
    EXPECT_FALSE(j.torque_enabled);
  }
  ASSERT_EQ(arm_->set_torque(true), "");
  r = arm_->read();
  ASSERT_TRUE(r.ok) << r.error;
  for (const auto& j : r.joints) EXPECT_TRUE(j.torque_enabled);
  server_->with_bus([](EmulatedBus& bus) {
    for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(bus.servo(i).torque_enabled());
    return 0;
  });
  // EEPROM is locked now: the servo's own Access Error comes back by name.
  EXPECT_NE(arm_->bus().write_value(1, reg::operating_mode, 0).find("Access Error"), std::string::npos);
  ASSERT_EQ(arm_->set_torque(false), "");
}

TEST_F(DynamixelArmOnPty, ModeZeroTheArmMovesUnderCurrent) {
  ASSERT_EQ(arm_->configure(setup(DriveMode::host_torque)), "");
  ASSERT_EQ(arm_->set_torque(true), "");
  std::vector<JointGoal> goals(3);
  goals[2].current_a = 0.3;  // ~0.53 N m on the wrist: it turns towards +q
  const ArmReading r = cycle(goals, 0.5);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_GT(r.joints[2].position_rad, 0.3);
  EXPECT_NEAR(r.joints[2].current_a, 0.3, 0.003);  // Present Current: what the bridge asked
}

TEST_F(DynamixelArmOnPty, ModeFiveGoesToTheGoalPositionWithGainsWrittenOnlyWhenChanged) {
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd)), "");
  ASSERT_EQ(arm_->set_torque(true), "");
  std::vector<JointGoal> goals(3);
  const double target[3] = {0.4, -0.3, 0.5};
  for (int j = 0; j < 3; ++j) {
    goals[j].position_rad = target[j];
    goals[j].current_a = 1.5;
    goals[j].position_p_tbl = 800;
    goals[j].position_d_tbl = 2000;
  }
  const ArmReading r = cycle(goals, 2.0);
  ASSERT_TRUE(r.ok) << r.error;
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(r.joints[j].position_rad, target[j], 0.05) << j;  // gravity leaves ~0.02 rad
    EXPECT_NEAR(r.joints[j].velocity_rad_s, 0.0, 0.1) << j;
  }
  EXPECT_EQ(arm_->gain_writes(), 1u);
  goals[1].position_p_tbl = 900;
  EXPECT_EQ(arm_->write(goals), "");
  EXPECT_EQ(arm_->write(goals), "");
  EXPECT_EQ(arm_->gain_writes(), 2u);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  Status s;
  ASSERT_EQ(arm_->bus().read(2, reg::position_p_gain.address, 2, s), "");
  EXPECT_EQ(get_u16(s.data.data()), 900);
}

TEST_F(DynamixelArmOnPty, BusWatchdogTripsWhenTheHostStopsSending) {
  // 0.5 s: long enough that a descheduled test thread on a loaded machine does not trip it early.
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd, 0.5)), "");
  ASSERT_EQ(arm_->set_torque(true), "");
  std::vector<JointGoal> goals(3);
  for (auto& g : goals) {
    g.current_a = 1.0;
    g.position_p_tbl = 800;
    g.position_d_tbl = 2000;
  }
  cycle(goals, 0.2);
  std::string err;
  EXPECT_EQ(arm_->bus_watchdog(0, err), 25) << err;
  std::this_thread::sleep_for(std::chrono::milliseconds(900));  // the host "dies"
  EXPECT_EQ(arm_->bus_watchdog(0, err), -1) << err;
  server_->with_bus([](EmulatedBus& bus) {
    for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(bus.servo(i).watchdog_tripped()) << i;
    return 0;
  });
  // Goals are read-only now: a direct Write is refused with Data Range Error.
  EXPECT_NE(arm_->bus().write_value(1, reg::goal_position, 2100).find("Data Range Error"), std::string::npos);
  // Configure again recovers (it writes 0 to the watchdog first).
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd, 0.5)), "");
  EXPECT_EQ(arm_->bus_watchdog(0, err), 25) << err;
  EXPECT_EQ(arm_->bus().write_value(1, reg::goal_position, 2100), "");
}

TEST_F(DynamixelArmOnPty, CorruptedReplyFailsTheReadByNameAndTheNextCycleRecovers) {
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd)), "");
  server_->with_bus([](EmulatedBus& bus) {
    bus.corrupt_next_reply();
    return 0;
  });
  ArmReading r = arm_->read();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("servo 1"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("bad CRC"), std::string::npos) << r.error;
  r = arm_->read();
  EXPECT_TRUE(r.ok) << r.error;
}

TEST_F(DynamixelArmOnPty, ACorruptedReplyFromTheMiddleServoNamesIt) {
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd)), "");
  server_->with_bus([](EmulatedBus& bus) {
    bus.corrupt_next_reply(2);
    return 0;
  });
  ArmReading r = arm_->read();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("servo 2: no valid status packet"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("bad CRC 1"), std::string::npos) << r.error;
  EXPECT_TRUE(arm_->read().ok);
}

TEST_F(DynamixelArmOnPty, DroppedBytesFailTheReadByNameAndTheNextCycleRecovers) {
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd)), "");
  server_->with_bus([](EmulatedBus& bus) {
    bus.drop_in_next_reply(4);
    return 0;
  });
  ArmReading r = arm_->read();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("servo 1"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("truncated"), std::string::npos) << r.error;
  r = arm_->read();
  EXPECT_TRUE(r.ok) << r.error;
}

TEST_F(DynamixelArmOnPty, ASilentServoIsNamed) {
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd)), "");
  server_->with_bus([](EmulatedBus& bus) {
    bus.set_silent(2, true);
    return 0;
  });
  ArmReading r = arm_->read();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("servo 2: no valid status packet"), std::string::npos) << r.error;
  server_->with_bus([](EmulatedBus& bus) {
    bus.set_silent(2, false);
    return 0;
  });
  r = arm_->read();
  EXPECT_TRUE(r.ok) << r.error;
}

TEST_F(DynamixelArmOnPty, AnOverloadIsReportedByNameAndTorqueIsOff) {
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd)), "");
  ASSERT_EQ(arm_->set_torque(true), "");
  server_->with_bus([](EmulatedBus& bus) {
    bus.raise_hardware_error(3, hardware_error::overload);
    return 0;
  });
  ArmReading r = arm_->read();
  ASSERT_TRUE(r.ok) << r.error;  // the data is valid; the fault is in the joint and the message
  EXPECT_EQ(r.joints[2].hardware_error, hardware_error::overload);
  EXPECT_FALSE(r.joints[2].torque_enabled);
  EXPECT_TRUE(r.joints[0].torque_enabled);
  EXPECT_EQ(r.error, "servo 3: hardware error: Overload Error");
  // Torque cannot come back while it is latched; a reboot clears it.
  EXPECT_NE(arm_->set_torque(true).find("servo 3"), std::string::npos);
  ASSERT_EQ(arm_->reboot(2), "");
  ASSERT_EQ(arm_->configure(setup(DriveMode::servo_pd)), "");
  r = arm_->read();
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.joints[2].hardware_error, 0);
  EXPECT_EQ(r.error, "");
}

TEST_F(DynamixelArmOnPty, ConfigureNamesAMissingServoAndABadSetup) {
  start({1, 2, 9});
  EXPECT_NE(arm_->configure(setup(DriveMode::servo_pd)).find("servo 9: no valid status packet for Ping"),
            std::string::npos);
  DriverSetup bad = setup(DriveMode::servo_pd);
  bad.current_limit_a = {1.0, 5.0, 1.0};
  EXPECT_NE(arm_->configure(bad).find("joint 1 current limit"), std::string::npos);
  bad = setup(DriveMode::servo_pd);
  bad.max_position_rad.pop_back();
  EXPECT_NE(arm_->configure(bad).find("need 3 entries"), std::string::npos);
  EXPECT_NE(arm_->set_torque(true).find("configure()"), std::string::npos);
}

TEST(SerialPort, OpeningAMissingDeviceNamesIt) {
  try {
    SerialPort p("/dev/does-not-exist-dxl", 1000000);
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/does-not-exist-dxl"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SerialPort("/dev/null", 0), std::runtime_error);
}

TEST(SerialPort, StandardAndCustomRatesOnAPty) {
  arm_emulator::PseudoTerminal pty;
  SerialPort standard(pty.slave_path(), 4000000);
  EXPECT_EQ(standard.baud_method(), "B4000000");
  EXPECT_EQ(standard.latency_timer_ms(), -1);  // no USB adapter behind a pty
  EXPECT_NE(standard.low_latency().find("not applicable"), std::string::npos) << standard.low_latency();
  // 4.5 Mbps has no B-constant: termios2 BOTHER (Linux ptys accept it).
  SerialPort custom(pty.slave_path(), 4500000);
  EXPECT_EQ(custom.baud_method(), "termios2 BOTHER 4500000");
}

}  // namespace
}  // namespace imp::dynamixel
