#include "imp/dynamixel/dynamixel_arm.hpp"

#include "imp/dynamixel/errors.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace imp::dynamixel {

using imp::arm_bridge::ArmReading;
using imp::arm_bridge::DriveMode;
using imp::arm_bridge::DriverSetup;
using imp::arm_bridge::JointGoal;
using imp::arm_bridge::JointReading;

namespace {
constexpr std::int32_t kCurrentLimitMax = 1193;  // XM430-W350 Current Limit range 0..1193
constexpr std::uint16_t kGainMax = 16383;

std::string sid(std::uint8_t id) { return "servo " + std::to_string(id); }

std::unique_ptr<SerialPort> open_port(const DynamixelArmConfig& c) {
  if (c.ids.empty()) throw std::runtime_error(c.device + ": no servo ids configured");
  std::set<std::uint8_t> seen;
  for (auto id : c.ids) {
    if (id > kMaxId) throw std::runtime_error(c.device + ": servo id " + std::to_string(id) + " is not in 0..252");
    if (!seen.insert(id).second) throw std::runtime_error(c.device + ": servo id " + std::to_string(id) + " listed twice");
  }
  if (c.return_delay_us > 508) {
    throw std::runtime_error(c.device + ": return delay " + std::to_string(c.return_delay_us) +
                             " us is above the XM430's 508 us");
  }
  return std::make_unique<SerialPort>(c.device, c.baud);
}
}  // namespace

DynamixelArm::DynamixelArm(DynamixelArmConfig config)
    : config_(std::move(config)), port_(open_port(config_)), bus_(*port_, config_.latency_timer_ms) {
  const std::size_t n = config_.ids.size();
  current_limit_units_.assign(n, kCurrentLimitMax);
  min_tick_.assign(n, 0);
  max_tick_.assign(n, 4095);
  torque_on_.assign(n, false);
  gains_written_.assign(n, std::nullopt);
}

std::string DynamixelArm::configure(const DriverSetup& setup) {
  configured_ = false;
  const std::size_t n = joints();
  if (setup.current_limit_a.size() != n || setup.min_position_rad.size() != n || setup.max_position_rad.size() != n) {
    return "driver setup: current_limit_a, min_position_rad and max_position_rad need " + std::to_string(n) +
           " entries (one per joint), got " + std::to_string(setup.current_limit_a.size()) + ", " +
           std::to_string(setup.min_position_rad.size()) + ", " + std::to_string(setup.max_position_rad.size());
  }
  if (!(setup.bus_watchdog_s == 0.0 || (setup.bus_watchdog_s >= 0.02 && setup.bus_watchdog_s <= 2.54))) {
    return "driver setup: bus_watchdog_s must be 0 (off) or in [0.02, 2.54] s, got " +
           std::to_string(setup.bus_watchdog_s);
  }
  for (std::size_t j = 0; j < n; ++j) {
    const double limit = setup.current_limit_a[j];
    const auto units = units::current_to_units(limit);
    if (!(limit >= 0.0) || units > kCurrentLimitMax) {
      return "driver setup: joint " + std::to_string(j) + " current limit " + std::to_string(limit) +
             " A is outside [0, " + std::to_string(kCurrentLimitMax * units::kAmpPerUnit) + "] A";
    }
    const auto lo = units::position_to_tick(setup.min_position_rad[j]);
    const auto hi = units::position_to_tick(setup.max_position_rad[j]);
    if (!(lo >= 0 && hi <= 4095 && lo < hi)) {
      return "driver setup: joint " + std::to_string(j) + " position limits [" +
             std::to_string(setup.min_position_rad[j]) + ", " + std::to_string(setup.max_position_rad[j]) +
             "] rad are not an interval inside [-pi, pi)";
    }
    current_limit_units_[j] = units;
    min_tick_[j] = lo;
    max_tick_[j] = hi;
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (auto e = configure_servo(j, setup); !e.empty()) return e;
  }
  mode_ = setup.mode;
  gains_written_.assign(n, std::nullopt);  // the mode switch reset them: write them again
  configured_ = true;
  return "";
}

std::string DynamixelArm::configure_servo(std::size_t j, const DriverSetup& setup) {
  const std::uint8_t id = config_.ids[j];
  PingInfo info;
  if (auto e = bus_.ping(id, info); !e.empty()) return e;
  if (info.model_number != kModelXM430W350) {
    return sid(id) + ": model number " + std::to_string(info.model_number) + ", expected " +
           std::to_string(kModelXM430W350) + " (XM430-W350; the unit conversions are for it)";
  }
  // Torque off first: EEPROM items (mode, limits) are locked while it is on.
  if (auto e = bus_.write_value(id, reg::torque_enable, 0); !e.empty()) return e;
  torque_on_[j] = false;
  if (config_.return_delay_us >= 0) {
    if (auto e = bus_.write_value(id, reg::return_delay_time, config_.return_delay_us / 2); !e.empty()) return e;
  }
  const std::uint8_t mode = setup.mode == DriveMode::servo_pd ? kModeCurrentPosition : kModeCurrent;
  if (auto e = bus_.write_value(id, reg::operating_mode, mode); !e.empty()) return e;
  if (auto e = bus_.write_value(id, reg::current_limit, current_limit_units_[j]); !e.empty()) return e;
  if (auto e = bus_.write_value(id, reg::max_position_limit, max_tick_[j]); !e.empty()) return e;
  if (auto e = bus_.write_value(id, reg::min_position_limit, min_tick_[j]); !e.empty()) return e;
  // 0 first: it also clears a watchdog error latched earlier (§5.6).
  if (auto e = bus_.write_value(id, reg::bus_watchdog, 0); !e.empty()) return e;
  const auto watchdog = static_cast<std::int32_t>(std::lround(setup.bus_watchdog_s / units::kBusWatchdogSecPerUnit));
  if (watchdog > 0) {
    if (auto e = bus_.write_value(id, reg::bus_watchdog, watchdog); !e.empty()) return e;
  }
  // Read back what was written.
  struct Check { Item item; std::int64_t expected; const char* name; };
  const Check checks[] = {
      {reg::torque_enable, 0, "Torque Enable"},
      {reg::operating_mode, mode, "Operating Mode"},
      {reg::current_limit, current_limit_units_[j], "Current Limit"},
      {reg::max_position_limit, max_tick_[j], "Max Position Limit"},
      {reg::min_position_limit, min_tick_[j], "Min Position Limit"},
      {reg::bus_watchdog, watchdog, "Bus Watchdog"},
  };
  for (const Check& c : checks) {
    Status s;
    if (auto e = bus_.read(id, c.item.address, c.item.size, s); !e.empty()) return e;
    const std::int64_t got = get_unsigned(s.data.data(), c.item.size);
    if (got != c.expected) {
      return sid(id) + ": " + c.name + " reads back " + std::to_string(got) + " after writing " +
             std::to_string(c.expected);
    }
  }
  if (config_.return_delay_us >= 0) {
    Status s;
    if (auto e = bus_.read(id, reg::return_delay_time.address, 1, s); !e.empty()) return e;
    if (s.data[0] != config_.return_delay_us / 2) {
      return sid(id) + ": Return Delay Time reads back " + std::to_string(s.data[0]);
    }
  }
  return "";
}

std::string DynamixelArm::set_torque(bool on) {
  if (on && !configured_) return "set_torque: configure() has not succeeded yet";
  std::vector<SyncWriteEntry> entries;
  for (auto id : config_.ids) entries.push_back({id, {static_cast<std::uint8_t>(on ? 1 : 0)}});
  if (auto e = bus_.sync_write(reg::torque_enable.address, 1, entries); !e.empty()) return e;
  // Confirm: a servo with a latched hardware error or a lost packet would silently differ.
  std::vector<Status> st;
  if (auto e = bus_.sync_read(reg::torque_enable.address, 1, config_.ids, st); !e.empty()) return e;
  std::string err;
  for (std::size_t j = 0; j < joints(); ++j) {
    torque_on_[j] = !st[j].data.empty() && st[j].data[0] == 1;
    if (torque_on_[j] != on && err.empty()) {
      err = sid(config_.ids[j]) + ": Torque Enable did not turn " + (on ? "on" : "off") +
            ((st[j].error & kAlertBit) ? " (hardware error latched)" : "");
    }
  }
  return err;
}

ArmReading DynamixelArm::read() {
  ArmReading r;
  r.joints.resize(joints());
  if (auto e = bus_.sync_read(kStateBlock.address, kStateBlock.size, config_.ids, statuses_); !e.empty()) {
    r.error = e;
    return r;
  }
  r.ok = true;
  for (std::size_t j = 0; j < joints(); ++j) {
    const Status& s = statuses_[j];
    JointReading& jr = r.joints[j];
    const std::uint8_t id = config_.ids[j];
    if (s.error & 0x7F) {
      r.ok = false;
      r.error = describe_refusal(id, "Sync Read 126 (10 bytes)", s.error);
      return r;
    }
    const std::uint8_t* d = s.data.data();
    jr.current_a = units::units_to_current(get_signed(d, 2));
    jr.velocity_rad_s = units::units_to_velocity(get_signed(d + 2, 4));
    jr.position_rad = units::tick_to_position(get_signed(d + 6, 4));
    jr.torque_enabled = torque_on_[j];
    if (s.error & kAlertBit) {
      Status a;
      if (auto e = bus_.read(id, kAlertBlock.address, kAlertBlock.size, a); !e.empty()) {
        r.ok = false;
        r.error = e;
        return r;
      }
      jr.torque_enabled = a.data[0] == 1;
      torque_on_[j] = jr.torque_enabled;
      jr.hardware_error = a.data[6];
      // Every faulty servo is named, in joint order.
      r.error += (r.error.empty() ? "" : "; ") + sid(id) + ": hardware error: " +
                 hardware_error_to_string(jr.hardware_error);
    }
  }
  return r;
}

std::string DynamixelArm::write(const std::vector<JointGoal>& goals) {
  if (goals.size() != joints()) {
    return "write: " + std::to_string(goals.size()) + " goals for " + std::to_string(joints()) + " joints";
  }
  std::vector<SyncWriteEntry> entries(joints());
  bool gains_changed = false;
  for (std::size_t j = 0; j < joints(); ++j) {
    const JointGoal& g = goals[j];
    if (!std::isfinite(g.position_rad) || !std::isfinite(g.current_a)) {
      return "write: joint " + std::to_string(j) + " goal is not finite";
    }
    const std::int32_t lim = current_limit_units_[j];
    std::int32_t current = 0;
    if (mode_ == DriveMode::servo_pd) {
      current = std::clamp(units::current_to_units(std::max(0.0, g.current_a)), 0, lim);  // a cap, >= 0
    } else {
      current = std::clamp(units::current_to_units(g.current_a), -lim, lim);
    }
    const std::int32_t tick = std::clamp(units::position_to_tick(g.position_rad), min_tick_[j], max_tick_[j]);
    SyncWriteEntry& e = entries[j];
    e.id = config_.ids[j];
    e.data.reserve(kGoalBlock.size);
    put_le(e.data, current, 2);  // 102 Goal Current
    put_le(e.data, 0, 4);        // 104 Goal Velocity (unused in modes 0 and 5)
    put_le(e.data, 0, 4);        // 108 Profile Acceleration: 0 = none (the host shapes motion)
    put_le(e.data, 0, 4);        // 112 Profile Velocity: 0 = none
    put_le(e.data, tick, 4);     // 116 Goal Position
    if (mode_ == DriveMode::servo_pd) {
      const auto p = std::min(g.position_p_tbl, kGainMax);
      const auto d = std::min(g.position_d_tbl, kGainMax);
      if (!gains_written_[j] || gains_written_[j]->first != p || gains_written_[j]->second != d) gains_changed = true;
    }
  }
  if (auto e = bus_.sync_write(kGoalBlock.address, kGoalBlock.size, entries); !e.empty()) return e;
  if (gains_changed) {
    std::vector<SyncWriteEntry> gains(joints());
    for (std::size_t j = 0; j < joints(); ++j) {
      const auto p = std::min(goals[j].position_p_tbl, kGainMax);
      const auto d = std::min(goals[j].position_d_tbl, kGainMax);
      gains[j].id = config_.ids[j];
      put_u16(gains[j].data, d);  // 80 Position D
      put_u16(gains[j].data, 0);  // 82 Position I: the bridge uses none
      put_u16(gains[j].data, p);  // 84 Position P
      gains_written_[j] = std::make_pair(p, d);
    }
    ++gain_writes_;
    if (auto e = bus_.sync_write(kGainBlock.address, kGainBlock.size, gains); !e.empty()) return e;
  }
  return "";
}

std::string DynamixelArm::reboot(std::size_t joint) {
  if (joint >= joints()) return "reboot: no joint " + std::to_string(joint);
  configured_ = false;
  torque_on_[joint] = false;
  return bus_.reboot(config_.ids[joint]);
}

std::optional<int> DynamixelArm::bus_watchdog(std::size_t joint, std::string& error) {
  if (joint >= joints()) {
    error = "bus_watchdog: no joint " + std::to_string(joint);
    return std::nullopt;
  }
  Status s;
  error = bus_.read(config_.ids[joint], reg::bus_watchdog.address, 1, s);
  if (!error.empty()) return std::nullopt;
  return static_cast<int>(static_cast<std::int8_t>(s.data[0]));
}

}  // namespace imp::dynamixel
