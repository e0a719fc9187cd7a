#include "imp/arm_bridge/live_node.hpp"

#include "imp/arm_bridge/fixed_rate_loop.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/topics.hpp"

#include <imp/msg/livePubSubTypes.h>

#include <chrono>

namespace imp::arm_bridge {
namespace {

using StateWriter = dds::Writer<msg::ArmStatePubSubType, msg::ArmState>;
using StatusWriter = dds::Writer<msg::ArmStatusPubSubType, msg::ArmStatus>;
using CommandReader = dds::Reader<msg::ImpedanceCommandPubSubType, msg::ImpedanceCommand>;
using SetpointReader = dds::Reader<msg::SetpointPubSubType, msg::Setpoint>;
using EStopReader = dds::Reader<msg::EStopPubSubType, msg::EStop>;


const char* mode_name(DriveMode m) { return m == DriveMode::servo_pd ? "servo_pd" : "host_torque"; }

ImpedanceCommand from_message(const msg::ImpedanceCommand& m) {
  ImpedanceCommand c;
  c.commander_id = m.commander_id().to_string();
  c.sequence = m.sequence_number();
  c.time_ns = m.time_ns();
  c.request = static_cast<Request>(m.request());  // out-of-range values are rejected as invalid
  c.kp = m.kp();
  c.kd = m.kd();
  c.torque_limit = m.torque_limit();
  c.q_target = m.q_target();
  c.qd_target = m.qd_target();
  c.reference_period = m.reference_period();
  c.q_reference = m.q_reference();
  return c;
}

msg::ArmState to_message(const StateSample& s, const BridgeConfig& cfg, std::int64_t time_ns) {
  msg::ArmState m;
  m.arm_id(cfg.arm_id);
  m.sequence_number(s.sequence);
  m.time_ns(time_ns);
  m.cycle(s.cycle);
  m.mode(cfg.mode == DriveMode::servo_pd ? 0 : 1);
  m.lifecycle(static_cast<std::uint8_t>(s.lifecycle));
  m.torque_enabled(s.torque_enabled);
  m.q(s.q);
  m.qd(s.qd);
  m.effort(s.effort);
  m.q_target(s.q_target);
  m.fault_flags(s.fault_flags);
  return m;
}

msg::ArmStatus to_message(const StatusReport& s, const BridgeConfig& cfg, const std::string& id) {
  msg::ArmStatus m;
  m.arm_id(cfg.arm_id);
  m.service_id(id);
  m.state(to_string(s.lifecycle));
  m.mode(mode_name(cfg.mode));
  for (const auto& f : s.faults) {  // the contract holds 16 of 64 characters (live.idl)
    if (m.faults().size() == 16) break;
    m.faults().emplace_back(f.substr(0, 64));
  }
  m.last_error(s.last_error.substr(0, 255));
  m.estop_operator(s.estop_operator.substr(0, 63));
  m.time_ns(wall_clock_ns());
  m.control_rate_hz(cfg.control_rate_hz);
  m.ramp_progress(s.ramp_progress);
  m.cycles(s.counters.cycles);
  m.overruns(s.counters.overruns);
  m.read_failures(s.counters.read_failures);
  m.commands_accepted(s.counters.commands_accepted);
  m.commands_unknown(s.counters.commands_unknown);
  m.commands_stale(s.counters.commands_stale);
  m.commands_invalid(s.counters.commands_invalid);
  m.watchdog_holds(s.counters.watchdog_holds);
  m.clamps(s.counters.clamps);
  return m;
}

}  // namespace

struct LiveNode::Endpoints {
  explicit Endpoints(dds::Node& node)
      : state(node, dds::topic::arm_state, dds::TopicKind::sample),
        status(node, dds::topic::arm_status, dds::TopicKind::state),
        commands(node, dds::topic::arm_command, dds::TopicKind::command),
        setpoints(node, dds::topic::arm_setpoint, dds::TopicKind::command),
        estops(node, dds::topic::arm_estop, dds::TopicKind::state) {}
  StateWriter state;
  StatusWriter status;
  CommandReader commands;
  SetpointReader setpoints;
  EStopReader estops;
};

LiveNode::LiveNode(dds::ServiceRuntime& rt, ArmBridge& bridge, double status_period_s,
                   bool service_heartbeat)
    : rt_(rt),
      bridge_(bridge),
      status_period_s_(status_period_s),
      service_heartbeat_(service_heartbeat),
      endpoints_(std::make_unique<Endpoints>(rt.node())),
      last_lifecycle_(bridge.lifecycle()),
      last_error_(bridge.status().last_error) {
  publish_status();
}

LiveNode::~LiveNode() = default;

void LiveNode::publish_status() {
  endpoints_->status.write(to_message(bridge_.status(), bridge_.config(), rt_.id()));
}

// Ignored commands are counted on ArmStatus; the log names the sender, at most once a second.
void LiveNode::note_ignored(const Counters& before, const std::string& who, double now) {
  const Counters after = bridge_.status().counters;
  const char* why = after.commands_unknown > before.commands_unknown ? "unknown commander"
                    : after.commands_stale > before.commands_stale   ? "stale sequence number"
                    : after.commands_invalid > before.commands_invalid ? "invalid content"
                                                                       : nullptr;
  if (!why || now < next_ignored_log_s_) return;
  next_ignored_log_s_ = now + 1.0;
  rt_.log().warn("arm {}: ignored a command from '{}': {} (counted on imp/arm/status)",
                 bridge_.config().arm_id, who.substr(0, 64), why);
}

void LiveNode::take_inputs(double now, bool accept_commands) {
  const BridgeConfig& cfg = bridge_.config();
  // E-stops first: an e-stop and a command in the same cycle leave the arm stopped.
  for (const msg::EStop& e : endpoints_->estops.take()) {
    if (e.arm_id().to_string() != cfg.arm_id && e.arm_id().to_string() != "*") continue;
    if (e.engage()) {
      rt_.log().warn("e-stop engaged by '{}': {}", e.operator_id().to_string(), e.reason().to_string());
    } else {
      rt_.log().info("e-stop released by '{}'", e.operator_id().to_string());
    }
    bridge_.estop({e.operator_id().to_string(), e.engage(), e.reason().to_string()});
  }
  for (const msg::ImpedanceCommand& c : endpoints_->commands.take()) {
    if (c.arm_id().to_string() != cfg.arm_id) continue;
    if (!accept_commands) {
      if (++ignored_ == 1 || now >= next_ignored_log_s_) {
        next_ignored_log_s_ = now + 1.0;
        rt_.log().warn("arm {}: ignored a command from '{}': this bridge runs episodes for "
                       "learners (--worker); only e-stops act", cfg.arm_id,
                       c.commander_id().to_string().substr(0, 64));
      }
      continue;
    }
    const Counters before = bridge_.status().counters;
    bridge_.command(from_message(c), now);
    note_ignored(before, c.commander_id().to_string(), now);
  }
  for (const msg::Setpoint& s : endpoints_->setpoints.take()) {
    if (s.arm_id().to_string() != cfg.arm_id) continue;
    if (!accept_commands) {
      ++ignored_;
      continue;
    }
    const Counters before = bridge_.status().counters;
    bridge_.setpoint({s.commander_id().to_string(), s.sequence_number(), s.time_ns(), s.q(), s.qd()},
                     now);
    note_ignored(before, s.commander_id().to_string(), now);
  }
}

void LiveNode::published(const StateSample& sample, double now, std::int64_t time_ns) {
  const BridgeConfig& cfg = bridge_.config();
  endpoints_->state.write(to_message(sample, cfg, time_ns));
  const StatusReport report = bridge_.status();
  if (report.lifecycle != last_lifecycle_ || report.last_error != last_error_) {
    if (report.lifecycle != last_lifecycle_) {
      rt_.log().info("arm {}: {} -> {}{}", cfg.arm_id, to_string(last_lifecycle_),
                     to_string(report.lifecycle),
                     report.last_error.empty() ? "" : " (" + report.last_error + ")");
    } else if (!report.last_error.empty()) {
      rt_.log().warn("arm {}: {}", cfg.arm_id, report.last_error);
    }
    last_lifecycle_ = report.lifecycle;
    last_error_ = report.last_error;
    publish_status();
    next_status_s_ = now + status_period_s_;
  } else if (now >= next_status_s_) {
    publish_status();
    next_status_s_ = now + status_period_s_;
  }
  if (service_heartbeat_ && now >= next_service_s_) {  // imp/service/status: every service's
    rt_.publish_status(report.lifecycle == Lifecycle::active ? "busy" : "idle");
    next_service_s_ = now + 0.5;
  }
}

void LiveNode::finish(bool stopped) {
  if (stopped) {
    bridge_.stop("stopped by SIGINT/SIGTERM: torque off");
    rt_.log().info("arm {}: stopped, torque off", bridge_.config().arm_id);
  }
  publish_status();
  endpoints_->status.wait_acknowledged(std::chrono::milliseconds(300));
}

std::int64_t wall_clock_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

LiveRunResult run_live(dds::ServiceRuntime& rt, ArmBridge& bridge, const std::atomic<bool>& stop,
                       const LiveRunOptions& options) {
  LiveNode node(rt, bridge, options.status_period_s);
  FixedRateLoop loop(bridge.config().control_rate_hz);
  LiveRunResult result;
  while (!stop.load() && (options.max_cycles == 0 || result.cycles < options.max_cycles)) {
    const double now = loop.now_s();
    node.take_inputs(now, true);
    const StateSample& sample = bridge.cycle(now);
    const std::int64_t read_ns = wall_clock_ns();  // one stamp for the state on every topic
    node.published(sample, now, read_ns);
    if (options.after_cycle) options.after_cycle(sample, read_ns);
    ++result.cycles;
    bridge.add_overruns(loop.wait_next());
  }
  node.finish(stop.load());
  result.overruns = loop.overruns();
  return result;
}

}  // namespace imp::arm_bridge
