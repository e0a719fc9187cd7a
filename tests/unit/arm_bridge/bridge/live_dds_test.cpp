// The live contract end to end over loopback DDS, with real processes:
//  - imp-arm-bridge on the emulator's pty: activated by a DDS command; kill -9 of the bridge
//    leaves the servos to their Bus Watchdog, which stops them; an e-stop on imp/arm/estop turns
//    torque off (its latency is measured and printed, not asserted); SIGTERM turns torque off.
//  - imp-physics --role live watched by `imp live`: the state stream arrives with increasing
//    sequence numbers.
#include "emulator_support.hpp"
#include "process_support.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/participant.hpp"
#include "imp/dds/topics.hpp"

#include <gtest/gtest.h>
#include <imp/msg/livePubSubTypes.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <regex>

namespace imp::arm_bridge::testing {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const std::string kConfig = source_file("services/arm_bridge/bridge/config/openmanipulator-x.json");

// The example configuration with watchdog times for a loaded, shared machine: the command
// watchdog's torque-off after 3 s (a test commander can stall), the Bus Watchdog 0.3 s.
std::string test_config() {
  nlohmann::json j = config::load_json_file(kConfig);
  j["watchdog"]["torque_off_after_s"] = 3.0;
  j["watchdog"]["bus_watchdog_s"] = 0.3;
  const std::string path = "/tmp/imp-arm-bridge-test-" + std::to_string(getpid()) + ".json";
  std::ofstream(path) << j.dump(2);
  return path;
}

template <class F>
bool wait_until(F&& done, std::chrono::milliseconds timeout, std::chrono::microseconds poll = 1ms) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(poll);
  }
  return done();
}

class BridgeProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    emu_ = start_emulator();
    dds::DdsConfig dc;
    dc.domain = domain_;
    dc.name = "bridge-test";
    node_ = std::make_unique<dds::Node>(dc);
    commands_ = std::make_unique<CommandWriter>(*node_, dds::topic::arm_command, dds::TopicKind::command);
    estops_ = std::make_unique<EStopWriter>(*node_, dds::topic::arm_estop, dds::TopicKind::state);
    bridge_ = std::make_unique<Child>(std::vector<std::string>{
        IMP_ARM_BRIDGE_PATH, "--arm-config", config_, "--device", emu_->device_path(),
        "--domain", std::to_string(domain_), "--log-level", "warn"});
  }
  void TearDown() override {
    bridge_.reset();
    emu_->stop();
    std::remove(config_.c_str());
  }

  bool servo_torque(std::size_t j) {
    return emu_->with_bus([&](arm_emulator::EmulatedBus& b) { return b.servo(j).torque_enabled(); });
  }
  bool all_torque(bool on) {
    for (std::size_t j = 0; j < 3; ++j) {
      if (servo_torque(j) != on) return false;
    }
    return true;
  }
  void send(msg::ImpedanceCommand& c, std::uint8_t request) {
    c.arm_id("omx");
    c.commander_id("operator");
    c.sequence_number(++seq_);
    c.request(request);
    c.kp({5.0, 5.0, 5.0});
    c.kd({0.1, 0.1, 0.1});
    c.torque_limit({1.0, 1.0, 1.0});
    c.q_target({0.2, 0.0, 0.0});
    commands_->write(c);
  }
  // Commands at 50 Hz (activate until the servos have torque) until `done` or the timeout.
  template <class F>
  bool command_until(F&& done, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      msg::ImpedanceCommand c;
      send(c, all_torque(true) ? 0 : 1);
      if (done()) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }

  using CommandWriter = dds::Writer<msg::ImpedanceCommandPubSubType, msg::ImpedanceCommand>;
  using EStopWriter = dds::Writer<msg::EStopPubSubType, msg::EStop>;
  int domain_ = test_domain(test_index());
  static int test_index() {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    return name.find("Kill9") != std::string::npos ? 0 : name.find("EStop") != std::string::npos ? 1 : 2;
  }
  std::string config_ = test_config();
  std::unique_ptr<arm_emulator::EmulatorServer> emu_;
  std::unique_ptr<dds::Node> node_;
  std::unique_ptr<CommandWriter> commands_;
  std::unique_ptr<EStopWriter> estops_;
  std::unique_ptr<Child> bridge_;
  std::uint64_t seq_ = 0;
};

TEST_F(BridgeProcess, TorqueIsOffUntilActivatedThenKill9LeavesTheBusWatchdogToStopTheServos) {
  std::this_thread::sleep_for(1500ms);  // configured, reading, no command yet
  EXPECT_TRUE(all_torque(false));
  ASSERT_TRUE(command_until([&] { return all_torque(true); }, 15s)) << "the bridge never activated";
  // Keep it commanded until the gains have ramped up (1 s) and it holds its target, then kill it
  // without any chance to clean up.
  command_until([] { return false; }, 2500ms);
  EXPECT_TRUE(all_torque(true));
  bridge_->signal(SIGKILL);
  const auto killed = Clock::now();
  ASSERT_NE(bridge_->wait_exit(5s), -1);
  auto tripped = [&] {
    return emu_->with_bus([](arm_emulator::EmulatedBus& b) {
      for (std::size_t j = 0; j < b.servo_count(); ++j) {
        if (!b.servo(j).watchdog_tripped()) return false;
      }
      return true;
    });
  };
  ASSERT_TRUE(wait_until(tripped, 3s, 200us)) << "the Bus Watchdog did not trip";
  const double trip_ms = std::chrono::duration<double, std::milli>(Clock::now() - killed).count();
  std::cout << "[ measured ] kill -9 to Bus Watchdog trip: " << trip_ms
            << " ms (Bus Watchdog 300 ms here)" << std::endl;
  RecordProperty("kill_to_watchdog_ms", std::to_string(trip_ms));
  // Tripped servos stop where they are (Goal Position = Present Position, goals read-only).
  auto positions = [&] {
    return emu_->with_bus([](arm_emulator::EmulatedBus& b) {
      return std::vector<double>{b.joint_position(0), b.joint_position(1), b.joint_position(2)};
    });
  };
  const std::vector<double> at_trip = positions();
  std::this_thread::sleep_for(500ms);
  const std::vector<double> later = positions();
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(later[j], at_trip[j], 0.05) << "joint " << j;
    EXPECT_TRUE(emu_->with_bus([&](arm_emulator::EmulatedBus& b) { return b.servo(j).watchdog_tripped(); }));
  }
}

TEST_F(BridgeProcess, AnEStopTurnsTorqueOffAndItsLatencyIsMeasured) {
  ASSERT_TRUE(command_until([&] { return all_torque(true); }, 15s));
  std::vector<double> latencies_ms;
  for (int round = 0; round < 3; ++round) {
    command_until([] { return false; }, 300ms);
    msg::EStop e;
    e.arm_id("omx");
    e.operator_id("test");
    e.engage(true);
    e.reason("latency round " + std::to_string(round));
    const auto sent = Clock::now();
    estops_->write(e);
    ASSERT_TRUE(wait_until([&] { return all_torque(false); }, 2s, 50us)) << "round " << round;
    latencies_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - sent).count());
    // Commands do not bring it back while engaged; release, then a new activation does.
    command_until([] { return false; }, 200ms);
    EXPECT_TRUE(all_torque(false));
    e.engage(false);
    estops_->write(e);
    ASSERT_TRUE(command_until([&] { return all_torque(true); }, 10s)) << "round " << round;
  }
  std::cout << "[ measured ] e-stop write to torque off on the emulated servos (100 Hz loop):";
  for (double l : latencies_ms) std::cout << " " << l << " ms";
  std::cout << std::endl;
}

TEST_F(BridgeProcess, SigtermTurnsTorqueOffBeforeTheBridgeExits) {
  ASSERT_TRUE(command_until([&] { return all_torque(true); }, 15s));
  command_until([] { return false; }, 300ms);
  bridge_->signal(SIGTERM);
  const int status = bridge_->wait_exit(10s);
  ASSERT_NE(status, -1);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_TRUE(all_torque(false));
  // Torque went off by command, not by the watchdog.
  EXPECT_FALSE(emu_->with_bus([](arm_emulator::EmulatedBus& b) { return b.servo(0).watchdog_tripped(); }));
}

TEST(LiveRole, ImpLiveSeesTheStateStreamWithIncreasingSequenceNumbers) {
  const int domain = test_domain(3);
  Child sim({IMP_PHYSICS_PATH, "--role", "live", "--scene",
             source_file("deploy/scenes/openmanipulator-x.json"), "--arm-config", kConfig,
             "--domain", std::to_string(domain), "--log-level", "warn", "--cycles", "3000"});
  const std::string cmd = std::string(IMP_CLI_PATH) + " live --domain " + std::to_string(domain) +
                          " --arm omx --count 15 --rate 5 --duration 20 --utc 2>&1";
  FILE* out = popen(cmd.c_str(), "r");
  ASSERT_NE(out, nullptr);
  std::vector<unsigned long long> seqs;
  bool saw_status = false;
  std::string other;  // anything else imp live printed (shown on failure)
  char line[4096];
  const std::regex state_re(R"( omx #(\d+) servo_pd inactive torque=off q=\[[-0-9. ]+\])");
  while (std::fgets(line, sizeof line, out)) {
    std::smatch m;
    const std::string s(line);
    if (std::regex_search(s, m, state_re)) seqs.push_back(std::stoull(m[1]));
    if (s.find(" omx status inactive ") != std::string::npos) saw_status = true;
    else if (!std::regex_search(s, m, state_re) && other.size() < 4000) other += s;
  }
  const int rc = pclose(out);
  EXPECT_EQ(WEXITSTATUS(rc), 0) << other;
  ASSERT_EQ(seqs.size(), 15u) << other;
  for (std::size_t i = 1; i < seqs.size(); ++i) EXPECT_GT(seqs[i], seqs[i - 1]);
  EXPECT_TRUE(saw_status);
  sim.signal(SIGTERM);
  const int status = sim.wait_exit(10s);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

TEST(LiveRole, ACommandActivatesItAndSetpointsMoveTheSimulatedArm) {
  const int d = test_domain(4);
  Child sim({IMP_PHYSICS_PATH, "--role", "live", "--scene",
             source_file("deploy/scenes/openmanipulator-x.json"), "--arm-config", kConfig,
             "--domain", std::to_string(d), "--log-level", "warn", "--cycles", "3000"});
  dds::DdsConfig dc;
  dc.domain = d;
  dc.name = "live-role-test";
  dds::Node node(dc);
  dds::Writer<msg::ImpedanceCommandPubSubType, msg::ImpedanceCommand> commands(
      node, dds::topic::arm_command, dds::TopicKind::command);
  dds::Writer<msg::SetpointPubSubType, msg::Setpoint> setpoints(node, dds::topic::arm_setpoint,
                                                                dds::TopicKind::command);
  dds::Reader<msg::ArmStatePubSubType, msg::ArmState> states(node, dds::topic::arm_state,
                                                            dds::TopicKind::sample);
  const std::vector<double> target{0.3, -0.2, 0.1};
  std::uint64_t seq = 0;
  msg::ArmState last;
  bool active = false, reached = false;
  const auto end = Clock::now() + 20s;
  while (Clock::now() < end && !reached) {
    for (const auto& s : states.take()) last = s;
    active = last.lifecycle() == 2;
    // The gains by command (activating while inactive), the targets by setpoint.
    msg::ImpedanceCommand c;
    c.arm_id("omx");
    c.commander_id("operator");
    c.sequence_number(++seq);
    c.request(active ? 0 : 1);
    c.kp({15.0, 15.0, 15.0});
    c.kd({0.3, 0.3, 0.3});
    c.torque_limit({2.0, 2.0, 2.0});
    commands.write(c);
    msg::Setpoint p;
    p.arm_id("omx");
    p.commander_id("operator");
    p.sequence_number(++seq);
    p.q(target);
    setpoints.write(p);
    if (active && last.q().size() == 3) {
      reached = true;
      for (std::size_t j = 0; j < 3; ++j) reached = reached && std::abs(last.q()[j] - target[j]) < 0.06;
    }
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_TRUE(active);
  ASSERT_EQ(last.q().size(), 3u);
  EXPECT_TRUE(reached) << "q = " << last.q()[0] << " " << last.q()[1] << " " << last.q()[2];
  EXPECT_TRUE(last.torque_enabled());
  sim.signal(SIGTERM);
  EXPECT_NE(sim.wait_exit(10s), -1);
}

}  // namespace
}  // namespace imp::arm_bridge::testing
