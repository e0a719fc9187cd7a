// The bridge's logic on the real codec and serial port against the emulator on a pty (no DDS):
// it closes a real loop in both modes, the servo_pd gain mapping agrees with the emulator's
// model of the mode-5 loop, and the safety rules hold on the wire (lost link, hardware error).
#include "emulator_support.hpp"
#include "imp/arm_bridge/arm_bridge.hpp"
#include "imp/arm_bridge/fixed_rate_loop.hpp"
#include "imp/arm_bridge/servo_gains.hpp"
#include "imp/arm_bridge/trajectory_run.hpp"
#include "imp/arm_emulator/servo_model.hpp"
#include "imp/dynamixel/dynamixel_arm.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::arm_bridge::testing {
namespace {

dynamixel::DynamixelArmConfig arm_config(const std::string& device) {
  dynamixel::DynamixelArmConfig d;
  d.device = device;
  d.baud = 1000000;
  d.ids = {1, 2, 3};
  d.latency_timer_ms = 16;  // the reply timeouts' allowance: generous on a loaded machine
  return d;
}

// Runs `cycles` cycles of the loop, sending the target with gains every cycle; returns the mean
// measured angles over the last quarter of the cycles (a loaded machine adds jitter).
std::vector<double> hold_target(ArmBridge& bridge, FixedRateLoop& loop, const std::vector<double>& q,
                                double kp, double kd, int cycles, std::uint64_t& seq, bool activate) {
  std::vector<double> mean(q.size(), 0.0);
  int averaged = 0;
  for (int k = 0; k < cycles; ++k) {
    ImpedanceCommand c;
    c.commander_id = "operator";
    c.sequence = seq++;
    // Asks again while inactive: on a loaded machine an activation's write can time out.
    c.request = activate && bridge.lifecycle() == Lifecycle::inactive ? Request::activate : Request::none;
    c.kp.assign(q.size(), kp);
    c.kd.assign(q.size(), kd);
    c.torque_limit.assign(q.size(), 2.0);
    c.q_target = q;
    const double now = loop.now_s();
    bridge.command(c, now);
    bridge.cycle(now);
    if (k >= cycles * 3 / 4) {
      for (std::size_t j = 0; j < q.size(); ++j) mean[j] += bridge.state().q[j];
      ++averaged;
    }
    bridge.add_overruns(loop.wait_next());
  }
  for (double& m : mean) m /= std::max(1, averaged);
  return mean;
}

TEST(BridgeOnEmulator, ServoPdAndHostTorqueTrackATarget) {
  for (DriveMode mode : {DriveMode::servo_pd, DriveMode::host_torque}) {
    auto emu = start_emulator();
    dynamixel::DynamixelArm arm(arm_config(emu->device_path()));
    // host_torque closes the loop on the host: the tip link's small inertia (6e-4 kg m^2) bounds
    // its gains at a given rate (kd dt / J < 1), so it runs at 200 Hz with softer gains.
    const bool host = mode == DriveMode::host_torque;
    BridgeConfig cfg = omx_config(mode);
    cfg.control_rate_hz = host ? 200.0 : 100.0;
    ArmBridge bridge(cfg, arm);
    ASSERT_EQ(bridge.configure(), "");
    FixedRateLoop loop(cfg.control_rate_hz);
    std::uint64_t seq = 1;
    const std::vector<double> target{0.3, -0.3, 0.2};
    // 3 s: the ramp takes 1 s, then it settles.
    const int cycles = static_cast<int>(3.0 * cfg.control_rate_hz);
    const std::vector<double> mean =
        hold_target(bridge, loop, target, host ? 6.0 : 15.0, host ? 0.05 : 0.3, cycles, seq, true);
    ASSERT_EQ(bridge.lifecycle(), Lifecycle::active) << bridge.status().last_error;
    for (std::size_t j = 0; j < 3; ++j) {
      // Gravity on the 0.4 kg arm (no compensation) deflects it by up to m g r / (kp - m g r):
      // about 0.02 rad at kp 15 and 0.05 rad at kp 6.
      EXPECT_NEAR(mean[j], target[j], host ? 0.1 : 0.06) << "mode " << static_cast<int>(mode) << " joint " << j;
      const double emulated = emu->with_bus([&](arm_emulator::EmulatedBus& b) { return b.joint_position(j); });
      EXPECT_NEAR(emulated, bridge.state().q[j], 0.01);
    }
    EXPECT_TRUE(bridge.state().torque_enabled);
    // A loaded machine can delay a reply past its timeout now and then; never many.
    EXPECT_LT(bridge.status().counters.read_failures, static_cast<std::uint64_t>(cycles / 20));
    bridge.stop("test over");
    EXPECT_FALSE(emu->with_bus([](arm_emulator::EmulatedBus& b) { return b.servo(0).torque_enabled(); }));
    emu->stop();
  }
}

// Calibration of the servo_pd mapping (servo_gains.hpp) against the emulator's mode-5 loop:
// the register values the bridge writes for kp, kd give back kp e - kd qd in N m.
TEST(BridgeOnEmulator, ServoPdGainsMapToTheEmulatorsModeFiveLoop) {
  const ServoGainScale scale = servo_gain_scale(1.78);
  for (double kp : {1.0, 5.0, 19.5}) {
    for (double kd : {0.0, 0.1, 0.4}) {
      arm_emulator::ServoModel servo(1);
      auto write = [&](std::uint16_t address, std::int64_t value, std::uint16_t size) {
        dynamixel::Bytes b;
        for (std::uint16_t i = 0; i < size; ++i) b.push_back(static_cast<std::uint8_t>((value >> (8 * i)) & 0xFF));
        ASSERT_EQ(servo.write(address, b), 0) << "address " << address;
      };
      write(11, 5, 1);                                  // current-based position
      write(64, 1, 1);                                  // torque on
      write(84, gain_to_tbl(kp, scale.kp_per_p_tbl), 2);
      write(80, gain_to_tbl(kd, scale.kd_per_d_tbl), 2);
      write(82, 0, 2);
      write(102, 1193, 2);                              // cap at the limit: never clips here
      write(116, 2048 + 100, 4);                        // target 100 ticks above the centre
      const double q = 0.0, qd = 0.2;
      const double e = 100 * 2 * M_PI / 4096;
      const double amps = servo.control(0.0, 1e-4, q, qd);
      const double tau = 1.78 * amps;
      const double expect = kp * e - kd * qd;
      // Register rounding: half a unit of each gain.
      const double tolerance = 0.5 * scale.kp_per_p_tbl * e + 0.5 * scale.kd_per_d_tbl * qd + 1e-9;
      EXPECT_NEAR(tau, expect, tolerance) << "kp " << kp << " kd " << kd;
    }
  }
}

TEST(BridgeOnEmulator, ASilentServoIsALostLinkAndTheOthersLoseTorque) {
  auto emu = start_emulator();
  dynamixel::DynamixelArm arm(arm_config(emu->device_path()));
  ArmBridge bridge(omx_config(), arm);
  ASSERT_EQ(bridge.configure(), "");
  FixedRateLoop loop(100.0);
  std::uint64_t seq = 1;
  hold_target(bridge, loop, {0.0, 0.0, 0.0}, 5.0, 0.1, 30, seq, true);
  ASSERT_EQ(bridge.lifecycle(), Lifecycle::active);
  emu->with_bus([](arm_emulator::EmulatedBus& b) { b.set_silent(2, true); return 0; });
  hold_target(bridge, loop, {0.0, 0.0, 0.0}, 5.0, 0.1, 20, seq, false);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::fault);
  ASSERT_FALSE(bridge.status().faults.empty());
  EXPECT_NE(bridge.status().faults[0].find("serial link lost"), std::string::npos) << bridge.status().faults[0];
  // The torque-off Sync Write still reaches the servos that answer.
  EXPECT_FALSE(emu->with_bus([](arm_emulator::EmulatedBus& b) { return b.servo(0).torque_enabled(); }));
  EXPECT_FALSE(emu->with_bus([](arm_emulator::EmulatedBus& b) { return b.servo(2).torque_enabled(); }));
  emu->stop();
}

TEST(BridgeOnEmulator, AnOverloadStopsTheArmAndIsReportedByName) {
  auto emu = start_emulator();
  dynamixel::DynamixelArm arm(arm_config(emu->device_path()));
  ArmBridge bridge(omx_config(), arm);
  ASSERT_EQ(bridge.configure(), "");
  FixedRateLoop loop(100.0);
  std::uint64_t seq = 1;
  hold_target(bridge, loop, {0.0, 0.0, 0.0}, 5.0, 0.1, 30, seq, true);
  ASSERT_EQ(bridge.lifecycle(), Lifecycle::active);
  emu->with_bus([](arm_emulator::EmulatedBus& b) { b.raise_hardware_error(3, 0x20); return 0; });
  hold_target(bridge, loop, {0.0, 0.0, 0.0}, 5.0, 0.1, 10, seq, false);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::fault);
  ASSERT_FALSE(bridge.status().faults.empty());
  EXPECT_EQ(bridge.status().faults[0], "joint joint4 (id 3): overload");
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_FALSE(emu->with_bus([&](arm_emulator::EmulatedBus& b) { return b.servo(j).torque_enabled(); })) << j;
  }
  emu->stop();
}

TEST(BridgeOnEmulator, ATrajectoryRunReturnsOneRecordPerCycle) {
  auto emu = start_emulator();
  dynamixel::DynamixelArm arm(arm_config(emu->device_path()));
  BridgeConfig cfg = omx_config(DriveMode::host_torque);
  cfg.activation_ramp_s = 0.2;
  ArmBridge bridge(cfg, arm);
  ASSERT_EQ(bridge.configure(), "");
  FixedRateLoop loop(100.0);
  TrajectoryRequest req;
  req.commander_id = "learner";
  for (int k = 0; k <= 100; ++k) {
    const double a = 0.2 * std::sin(2 * M_PI * k / 100.0);
    req.q_reference.insert(req.q_reference.end(), {a, -a, 0.0});
  }
  req.kp = {10, 10, 10};
  req.kd = {0.2, 0.2, 0.2};
  req.torque_limit = {2, 2, 2};
  req.steps = 100;
  const TrajectoryRecord rec = run_trajectory(bridge, loop, req);
  EXPECT_TRUE(rec.ok) << rec.error;
  ASSERT_EQ(rec.steps.size(), 100u);
  for (std::size_t k = 1; k < rec.steps.size(); ++k) {
    EXPECT_EQ(rec.steps[k].sequence, rec.steps[k - 1].sequence + 1);
  }
  bridge.stop("done");
  emu->stop();
}

}  // namespace
}  // namespace imp::arm_bridge::testing
