// `imp live`: prints the arm state stream, a line per --rate samples:
//   HH:MM:SS.mmm <arm> #<seq> <mode> <lifecycle> torque=on|off q=[..] qd=[..] effort=[..] faults=0x..
// and a "status" line whenever the arm's state, faults or last error change.
#include "imp/cli/live_command.hpp"
#include "imp/common/printable.hpp"
#include "imp/common/teardown_watchdog.hpp"

#include "imp/dds/endpoints.hpp"
#include "imp/dds/participant.hpp"
#include "imp/dds/topics.hpp"

#include <imp/msg/livePubSubTypes.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

namespace imp::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_live_signal(int) { g_stop.store(true); }

const char* lifecycle_name(std::uint8_t s) {
  static const char* kNames[] = {"unconfigured", "inactive", "active", "fault", "estop"};
  return s < 5 ? kNames[s] : "?";
}

std::string clock_text(std::int64_t ns, bool utc) {
  const std::time_t secs = static_cast<std::time_t>(ns / 1000000000LL);
  std::tm tm{};
  if (utc) gmtime_r(&secs, &tm); else localtime_r(&secs, &tm);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d:%02d:%02d.%03d", tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>((ns / 1000000LL) % 1000));
  return buf;
}

std::string vec_text(const std::vector<double>& v) {
  std::ostringstream s;
  s << "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "%s%.4f", i ? " " : "", v[i]);
    s << buf;
  }
  s << "]";
  return s.str();
}

std::string state_line(const msg::ArmState& m, bool utc) {
  char flags[16];
  std::snprintf(flags, sizeof flags, "0x%x", m.fault_flags());
  std::ostringstream s;
  s << clock_text(m.time_ns(), utc) << " " << m.arm_id().to_string() << " #" << m.sequence_number()
    << " " << (m.mode() == 0 ? "servo_pd" : "host_torque") << " " << lifecycle_name(m.lifecycle())
    << " torque=" << (m.torque_enabled() ? "on" : "off") << " q=" << vec_text(m.q())
    << " qd=" << vec_text(m.qd()) << " effort=" << vec_text(m.effort()) << " faults=" << flags;
  return s.str();
}

std::string status_line(const msg::ArmStatus& m, bool utc) {
  std::ostringstream s;
  s << clock_text(m.time_ns(), utc) << " " << m.arm_id().to_string() << " status " << m.state().to_string()
    << " (" << m.service_id().to_string() << ", " << m.mode().to_string() << ")";
  if (!m.faults().empty()) {
    s << " faults:";
    for (const auto& f : m.faults()) s << " [" << f.to_string() << "]";
  }
  if (!m.last_error().to_string().empty()) s << " last error: " << m.last_error().to_string();
  s << " cycles=" << m.cycles() << " overruns=" << m.overruns() << " accepted="
    << m.commands_accepted() << " unknown=" << m.commands_unknown() << " stale="
    << m.commands_stale() << " invalid=" << m.commands_invalid();
  return s.str();
}

}  // namespace

CLI::App* add_live_command(CLI::App& app, LiveArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "live", "Watch an arm's live state (imp/arm/state, imp/arm/status) from imp-arm-bridge or "
              "imp-physics --role live");
  add_observe_dds_options(*cmd, a.dds);
  cmd->add_option("--arm", a.arm, "Only this arm id (default: every arm)");
  cmd->add_option("--count", a.count, "Stop after this many state lines (0: until stopped)");
  cmd->add_option("--rate", a.every, "Print one line per this many state samples")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000}));
  cmd->add_option("--duration", a.duration_s, "Stop after this many seconds (0: until stopped)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_flag("--no-status", a.no_status, "Do not print the arm's status changes");
  cmd->add_flag("--utc", a.utc, "Print times in UTC (default: local time)");
  cmd->add_flag("--activate", a.activate,
                "Operator: activate the arm (commander 'imp-live') and command it at 50 Hz with "
                "--kp/--kd/--torque-limit/--target while watching; deactivate when done");
  cmd->add_option("--kp", a.kp, "With --activate: stiffness of every joint, N m/rad")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--kd", a.kd, "With --activate: damping of every joint, N m s/rad")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--torque-limit", a.torque_limit, "With --activate: torque limit, N m")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--target", a.target, "With --activate: target angles, rad (one per joint)")
      ->delimiter(',');
  auto* estop = cmd->add_flag("--estop", a.estop, "Engage the e-stop of --arm (default every arm) and exit");
  cmd->add_flag("--release", a.release, "Release the e-stop of --arm (default every arm) and exit")
      ->excludes(estop);
  cmd->add_option("--reason", a.reason, "With --estop: why (logged by the arm)");
  return cmd;
}

namespace {

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// --estop / --release: one EStop sample, kept by the writer until the arm acknowledged it.
int send_estop(dds::Node& node, const LiveArgs& a) {
  dds::Writer<msg::EStopPubSubType, msg::EStop> w(node, dds::topic::arm_estop, dds::TopicKind::state);
  msg::EStop e;
  e.arm_id(a.arm.empty() ? "*" : a.arm);
  e.operator_id("imp-live");
  e.engage(a.estop);
  e.reason(a.reason.substr(0, 255));
  e.time_ns(wall_ns());
  // Wait (bounded) for an arm to match, so that the sample is not written into the void.
  for (int i = 0; i < 50 && w.matched() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (w.matched() == 0) {
    std::cerr << "imp live: no arm is listening on " << dds::topic::arm_estop << "\n";
    return 1;
  }
  w.write(e);
  w.wait_acknowledged(std::chrono::milliseconds(2000));
  std::cout << (a.estop ? "e-stop engaged for " : "e-stop released for ")
            << text::printable(e.arm_id().to_string())
            << std::endl;
  return 0;
}

// --activate: the commands of one cycle of the operator.
struct Operator {
  const LiveArgs& a;
  dds::Writer<msg::ImpedanceCommandPubSubType, msg::ImpedanceCommand> writer;
  std::uint64_t sequence = static_cast<std::uint64_t>(wall_ns());  // newer than any earlier run
  std::chrono::steady_clock::time_point next_send{}, next_activate{};
  Operator(dds::Node& node, const LiveArgs& args)
      : a(args), writer(node, dds::topic::arm_command, dds::TopicKind::command) {}

  void send(const std::string& arm, std::size_t joints, std::uint8_t request) {
    msg::ImpedanceCommand c;
    c.arm_id(arm);
    c.commander_id("imp-live");
    c.sequence_number(++sequence);
    c.time_ns(wall_ns());
    c.request(request);
    c.kp(std::vector<double>(joints, a.kp));
    c.kd(std::vector<double>(joints, a.kd));
    c.torque_limit(std::vector<double>(joints, a.torque_limit));
    if (a.target.size() == joints) c.q_target(a.target);
    writer.write(c);
  }
  // Called with each state sample: 50 Hz commands, an activation request while inactive.
  void on_state(const msg::ArmState& s) {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_send) return;
    next_send = now + std::chrono::milliseconds(20);
    std::uint8_t request = 0;
    if (s.lifecycle() == 1 && now >= next_activate) {
      request = 1;
      next_activate = now + std::chrono::milliseconds(1000);
    }
    send(s.arm_id().to_string(), s.q().size(), request);
  }
};

}  // namespace

int run_live_command(const LiveArgs& a) {
  g_stop.store(false);
  auto old_int = std::signal(SIGINT, on_live_signal);
  auto old_term = std::signal(SIGTERM, on_live_signal);
  int code = 0;
  try {
    dds::DdsConfig cfg;
    cfg.domain = a.dds.domain;
    cfg.profile_file = a.dds.profile_file;
    cfg.name = "imp-live";
    dds::Node node(cfg);
    if (a.estop || a.release) {
      const int sent = send_estop(node, a);
      imp::set_teardown_exit_status(sent);  // its verdict is in: a hung teardown keeps it
      return sent;
    }
    std::unique_ptr<Operator> op;
    if (a.activate) {
      if (a.arm.empty()) {
        std::cerr << "imp live: --activate needs --arm\n";
        return 2;
      }
      op = std::make_unique<Operator>(node, a);
    }
    std::string last_arm;
    std::size_t last_joints = 0;
    dds::Reader<msg::ArmStatePubSubType, msg::ArmState> states(node, dds::topic::arm_state,
                                                              dds::TopicKind::sample);
    dds::Reader<msg::ArmStatusPubSubType, msg::ArmStatus> statuses(node, dds::topic::arm_status,
                                                                  dds::TopicKind::state);
    const auto start = std::chrono::steady_clock::now();
    std::map<std::string, std::uint64_t> received;
    std::map<std::string, std::string> last_status;
    std::uint64_t printed = 0;
    while (!g_stop.load()) {
      if (a.duration_s > 0 && std::chrono::steady_clock::now() - start >=
                                  std::chrono::duration<double>(a.duration_s)) {
        break;
      }
      if (!a.no_status) {
        for (const auto& s : statuses.take()) {
          const std::string arm = s.arm_id().to_string();
          if (!a.arm.empty() && arm != a.arm) continue;
          // Print changes only: the status repeats at 10 Hz.
          const std::string key = s.state().to_string() + "|" + s.last_error().to_string() + "|" +
                                  std::to_string(s.faults().size()) + "|" + s.service_id().to_string();
          if (last_status[arm] == key) continue;
          last_status[arm] = key;
          std::cout << text::printable(status_line(s, a.utc)) << std::endl;
        }
      }
      for (const auto& m : states.wait_take(std::chrono::milliseconds(50))) {
        const std::string arm = m.arm_id().to_string();
        if (!a.arm.empty() && arm != a.arm) continue;
        if (op) {
          if (!a.target.empty() && a.target.size() != m.q().size()) {
            std::cerr << "imp live: --target has " << a.target.size() << " values, arm " << arm
                      << " has " << m.q().size() << " joints\n";
            return 2;
          }
          op->on_state(m);
          last_arm = arm;
          last_joints = m.q().size();
        }
        if (received[arm]++ % a.every != 0) continue;
        std::cout << text::printable(state_line(m, a.utc)) << std::endl;
        if (a.count > 0 && ++printed >= a.count) g_stop.store(true);
        if (g_stop.load()) break;
      }
    }
    if (op && last_joints > 0) {  // leave the arm as found: torque off
      op->send(last_arm, last_joints, 2);
      op->writer.wait_acknowledged(std::chrono::milliseconds(500));
      std::cout << "deactivated " << last_arm << std::endl;
    }
    imp::set_teardown_exit_status(0);  // the arm is left as found: a hung teardown is no failure
  } catch (const std::exception& e) {
    std::cerr << "imp live: " << e.what() << "\n";
    code = 1;
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  return code;
}

}  // namespace imp::cli
