// Control-loop rate of DynamixelArm (one Sync Read + one Sync Write per cycle, nothing else)
// against 3 emulated XM430-W350 on a pty, at 1 and 4 Mbps with Return Delay Time 0, side by side
// with the wire-time limit of DYNAMIXEL-FACTS.md §6.2, plus the cycle-period jitter.
// The emulator holds each reply until its last byte would have crossed the wire, so the limit
// is what a real bus allows; the gap is host, scheduler and pty overhead.
// Usage: dynamixel_loop_bench [cycles per baud]
#include "imp/arm_emulator/emulator_server.hpp"
#include "imp/dynamixel/dynamixel_arm.hpp"
#include "imp/physics/scene_file.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace imp;

namespace {

struct Result {
  int baud = 0;
  std::size_t cycles = 0, failed = 0;
  double rate_hz = 0, p50_ms = 0, p99_ms = 0, max_ms = 0;
  std::string first_error;
};

Result run(int baud, std::size_t cycles) {
  arm_emulator::EmulatorConfig c;
  c.scene = physics::load_scene(std::string(IMP_SOURCE_DIR) + "/deploy/scenes/openmanipulator-x.json");
  c.ids = {1, 2, 3};
  c.baud = baud;
  c.return_delay_us = 0;
  arm_emulator::EmulatorServer server(c);
  server.start();
  dynamixel::DynamixelArmConfig a;
  a.device = server.device_path();
  a.baud = baud;
  a.ids = {1, 2, 3};
  a.latency_timer_ms = 5;  // timeouts ~12 ms: a pty has no USB latency, but this machine is shared
  dynamixel::DynamixelArm arm(a);
  arm_bridge::DriverSetup s;
  s.current_limit_a = {1.0, 1.0, 1.0};
  s.min_position_rad = {-1.5, -1.5, -1.7};
  s.max_position_rad = {1.5, 1.4, 1.9};
  Result r;
  r.baud = baud;
  if (auto e = arm.configure(s); !e.empty()) {
    r.first_error = e;
    return r;
  }
  arm.set_torque(true);
  std::vector<arm_bridge::JointGoal> goals(3);
  for (auto& g : goals) {
    g.current_a = 0.5;
    g.position_p_tbl = 800;
    g.position_d_tbl = 1000;
  }
  using Clock = std::chrono::steady_clock;
  std::vector<double> periods;
  periods.reserve(cycles);
  auto last = Clock::now();
  const auto start = last;
  for (std::size_t i = 0; i < cycles; ++i) {
    const auto reading = arm.read();
    if (!reading.ok) {
      ++r.failed;
      if (r.first_error.empty()) r.first_error = reading.error;
    }
    arm.write(goals);
    const auto now = Clock::now();
    periods.push_back(std::chrono::duration<double, std::milli>(now - last).count());
    last = now;
  }
  const double total = std::chrono::duration<double>(last - start).count();
  arm.set_torque(false);
  server.stop();
  std::sort(periods.begin(), periods.end());
  r.cycles = cycles;
  r.rate_hz = static_cast<double>(cycles) / total;
  r.p50_ms = periods[periods.size() / 2];
  r.p99_ms = periods[std::min(periods.size() - 1, periods.size() * 99 / 100)];
  r.max_ms = periods.back();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--help") {
    std::printf("usage: dynamixel_loop_bench [CYCLES]  (per baud rate, default 3000)\n");
    return 0;
  }
  const std::size_t cycles = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 3000;
  if (cycles < 10) {
    std::fprintf(stderr, "dynamixel_loop_bench: CYCLES must be at least 10\n");
    return 2;
  }
  // Bytes per cycle (facts §6.2): Sync Read of N x D = (14 + N) + N (11 + D); Sync Write of
  // N x D = 14 + N (1 + D). DynamixelArm reads D = 10 (126..135) and writes D = 18 (102..119).
  const int n = 3;
  const int read_bytes = (14 + n) + n * (11 + 10);
  const int write_bytes = 14 + n * (1 + 18);
  const int write4_bytes = 14 + n * (1 + 4);
  std::printf("3 servos, Return Delay Time 0; bytes per cycle: Sync Read %d + Sync Write %d = %d "
              "(the facts sheet's 4-byte goal write: %d + %d = %d)\n\n",
              read_bytes, write_bytes, read_bytes + write_bytes, read_bytes, write4_bytes, read_bytes + write4_bytes);
  std::printf("%-9s %12s %10s %13s %8s %9s %14s %9s %9s %9s %7s\n", "baud", "achieved Hz", "1/p50 Hz",
              "wire-limit Hz", "ratio", "p50 ratio", "4B-goal lim Hz", "p50 ms", "p99 ms", "max ms", "failed");
  int rc = 0;
  for (int baud : {1000000, 4000000}) {
    const Result r = run(baud, cycles);
    const double byte_s = 10.0 / baud;
    const double limit = 1.0 / ((read_bytes + write_bytes) * byte_s);
    const double limit4 = 1.0 / ((read_bytes + write4_bytes) * byte_s);
    if (r.cycles == 0) {
      std::printf("%-9d configure failed: %s\n", baud, r.first_error.c_str());
      rc = 1;
      continue;
    }
    std::printf("%-9d %12.0f %10.0f %13.0f %8.2f %9.2f %14.0f %9.3f %9.3f %9.3f %7zu\n", baud, r.rate_hz,
                1000.0 / r.p50_ms, limit, r.rate_hz / limit, 1000.0 / r.p50_ms / limit, limit4, r.p50_ms, r.p99_ms,
                r.max_ms, r.failed);
    if (!r.first_error.empty()) std::printf("          first failure: %s\n", r.first_error.c_str());
  }
  std::printf("\n(ratio = achieved / wire-time limit, p50 ratio = (1/p50) / limit; the limit assumes back-to-back\n"
              " packets and no host time; failed = cycles whose read timed out, typically a descheduled thread)\n");
  return rc;
}
