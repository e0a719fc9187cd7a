// imp-arm-emulator: N XM430-W350 servos on a pseudo-terminal, backed by the physics library
// (docs/arm-bridge-emulator.md). Prints the pty path on the first line of stdout; the bridge
// opens that path (or the --link symlink) as its serial port. Thin glue around
// arm_emulator::EmulatorServer. Exit 0 on SIGINT/SIGTERM or --duration, 2 on a bad
// configuration, 1 on a runtime failure.
#include "imp/arm_emulator/emulator_server.hpp"
#include "imp/common/json_config.hpp"
#include "imp/common/version.hpp"
#include "imp/physics/scene_file.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

// "ID:SECONDS" -> Timed fault.
bool parse_timed(const std::string& text, imp::arm_emulator::Faults::Timed& out) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) return false;
  try {
    std::size_t used = 0;
    const int id = std::stoi(text.substr(0, colon), &used);
    if (used != colon || id < 0 || id > 252) return false;
    const std::string t = text.substr(colon + 1);
    const double s = std::stod(t, &used);
    if (used != t.size() || !(s >= 0)) return false;
    out.id = static_cast<std::uint8_t>(id);
    out.after_s = s;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace imp;
  CLI::App app{"imp-arm-emulator: emulated XM430-W350 servos (DYNAMIXEL Protocol 2.0) on a pseudo-terminal,\n"
               "moving a physics-library arm in real time. Prints the pty path, then serves until\n"
               "SIGINT/SIGTERM (or --duration)."};
  std::string scene_file = std::string(IMP_SOURCE_DIR) + "/deploy/scenes/openmanipulator-x.json";
  std::vector<int> ids;
  int baud = 1000000;
  int return_delay_us = 500;
  double physics_dt = 0.0001;
  std::string link;
  std::uint32_t seed = 1;
  double drop = 0, corrupt = 0, duration = 0, print_every = 0;
  std::vector<std::string> silent, overload;
  app.add_option("--scene", scene_file, "Scene file; its learner arm is the emulated arm")->capture_default_str();
  app.add_option("--ids", ids, "Servo ids, one per joint, base to tip (default 1..N)")->delimiter(',');
  app.add_option("--baud", baud, "Bit/s for the wire-time model and the Baud Rate register "
                                 "(57600, 115200, 1000000, 2000000, 3000000, 4000000, 4500000)")->capture_default_str();
  app.add_option("--return-delay-us", return_delay_us, "Initial Return Delay Time, 0..508 us (factory 500)")
      ->capture_default_str();
  app.add_option("--physics-dt", physics_dt, "Servo loop and physics step, s (0, 0.002]")->capture_default_str();
  app.add_option("--link", link, "Also make this symlink to the pty (replaced if it is a symlink)");
  app.add_option("--seed", seed, "Seed of the byte-fault generator")->capture_default_str();
  app.add_option("--drop-prob", drop, "Probability that a reply byte is lost")->check(CLI::Range(0.0, 1.0));
  app.add_option("--corrupt-prob", corrupt, "Probability that a reply byte has a bit flipped")->check(CLI::Range(0.0, 1.0));
  app.add_option("--silent", silent, "ID:SECONDS - this servo stops answering after SECONDS (repeatable)");
  app.add_option("--overload", overload, "ID:SECONDS - this servo latches an Overload Error after SECONDS (repeatable)");
  app.add_option("--duration", duration, "Stop after this many seconds (0: run until a signal)")->check(CLI::NonNegativeNumber);
  app.add_option("--print-state", print_every, "Print joint angles (rad) to stderr every this many seconds (0: never)")
      ->check(CLI::NonNegativeNumber);
  app.set_version_flag("--version", imp::version_line("imp-arm-emulator"));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help (0) or the error; bad usage exits 2
    return code == 0 ? 0 : 2;
  }

  arm_emulator::EmulatorConfig config;
  std::unique_ptr<arm_emulator::EmulatorServer> server;
  try {
    config.scene = physics::load_scene(scene_file);
    const std::size_t joints = config.scene.learner().joints.size();
    if (ids.empty()) {
      for (std::size_t i = 0; i < joints; ++i) config.ids.push_back(static_cast<std::uint8_t>(i + 1));
    } else {
      for (int id : ids) {
        if (id < 0 || id > 252) throw std::invalid_argument("--ids: " + std::to_string(id) + " is not in 0..252");
        config.ids.push_back(static_cast<std::uint8_t>(id));
      }
    }
    config.baud = baud;
    config.return_delay_us = return_delay_us;
    config.physics_dt = physics_dt;
    config.faults.seed = seed;
    config.faults.drop_probability = drop;
    config.faults.corrupt_probability = corrupt;
    for (const auto& s : silent) {
      arm_emulator::Faults::Timed t;
      if (!parse_timed(s, t)) throw std::invalid_argument("--silent: expected ID:SECONDS, got '" + s + "'");
      config.faults.silent.push_back(t);
    }
    for (const auto& s : overload) {
      arm_emulator::Faults::Timed t;
      if (!parse_timed(s, t)) throw std::invalid_argument("--overload: expected ID:SECONDS, got '" + s + "'");
      config.faults.overload.push_back(t);
    }
    server = std::make_unique<arm_emulator::EmulatorServer>(config, link);
  } catch (const config::ConfigError& e) {
    std::cerr << "imp-arm-emulator: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "imp-arm-emulator: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-arm-emulator: " << e.what() << "\n";
    return 1;
  }

  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::cout << server->slave_path() << std::endl;
  std::cerr << "imp-arm-emulator: " << config.ids.size() << " XM430-W350 servos (ids";
  for (auto id : config.ids) std::cerr << " " << static_cast<int>(id);
  std::cerr << ") on " << server->device_path() << ", " << baud << " bit/s, scene '" << config.scene.name << "'\n";

  server->start();
  const auto t0 = std::chrono::steady_clock::now();
  double next_print = print_every;
  while (!g_stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (duration > 0 && t >= duration) break;
    if (print_every > 0 && t >= next_print) {
      next_print += print_every;
      server->with_bus([&](arm_emulator::EmulatedBus& bus) {
        std::fprintf(stderr, "t=%.2f q=", bus.time());
        for (std::size_t i = 0; i < bus.servo_count(); ++i) std::fprintf(stderr, "%s%.4f", i ? "," : "", bus.joint_position(i));
        std::fprintf(stderr, " torque=");
        for (std::size_t i = 0; i < bus.servo_count(); ++i) std::fprintf(stderr, "%d", bus.servo(i).torque_enabled() ? 1 : 0);
        std::fprintf(stderr, "\n");
        return 0;
      });
    }
  }
  server->stop();
  const auto st = server->stats();
  std::cerr << "imp-arm-emulator: stopped after " << st.instructions << " instructions, " << st.replies_sent
            << " replies (" << st.replies_dropped << " dropped: host not reading), received "
            << st.parser.describe_bad() << "\n";
  return 0;
}
