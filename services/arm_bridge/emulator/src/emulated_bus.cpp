#include "imp/arm_emulator/emulated_bus.hpp"

#include "imp/dynamixel/control_table.hpp"
#include "imp/dynamixel/errors.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace imp::arm_emulator {

namespace dxl = imp::dynamixel;
using dxl::Bytes;
using dxl::Packet;

EmulatedBus::EmulatedBus(EmulatorConfig config) : config_(std::move(config)), baud_(config_.baud), rng_(config_.faults.seed) {
  const auto baud_reg = dxl::baud_register_for(config_.baud);
  if (!baud_reg) {
    throw std::invalid_argument("baud " + std::to_string(config_.baud) +
                                " bit/s is not an XM430 rate (9600, 57600, 115200, 1M, 2M, 3M, 4M, 4.5M)");
  }
  if (!(config_.physics_dt > 0.0 && config_.physics_dt <= 0.002)) {
    throw std::invalid_argument("physics dt must be in (0, 0.002] s, got " + std::to_string(config_.physics_dt));
  }
  if (config_.return_delay_us < 0 || config_.return_delay_us > 508) {
    throw std::invalid_argument("return delay must be in [0, 508] us, got " + std::to_string(config_.return_delay_us));
  }
  arm_ = config_.scene.learner_index();
  const std::size_t joints = config_.scene.arms[arm_].joints.size();
  if (config_.ids.size() != joints) {
    throw std::invalid_argument(std::to_string(config_.ids.size()) + " servo ids for the scene's " +
                                std::to_string(joints) + " joints (arm '" + config_.scene.arms[arm_].name + "')");
  }
  std::set<std::uint8_t> seen;
  for (auto id : config_.ids) {
    if (id > dxl::kMaxId || !seen.insert(id).second) {
      throw std::invalid_argument("servo id " + std::to_string(id) + " is out of 0..252 or listed twice");
    }
    servos_.emplace_back(id, *baud_reg, static_cast<std::uint8_t>(config_.return_delay_us / 2));
  }
  world_ = std::make_unique<imp::physics::PhysicsWorld>(config_.scene);
  silent_.assign(servos_.size(), false);
  current_.assign(servos_.size(), 0.0);
  for (std::size_t i = 0; i < servos_.size(); ++i) {
    servos_[i].update_present(0.0, world_->q(arm_, i), world_->qd(arm_, i), 0.0);
  }
}

double EmulatedBus::joint_position(std::size_t i) const { return world_->q(arm_, i); }
double EmulatedBus::joint_velocity(std::size_t i) const { return world_->qd(arm_, i); }

ServoModel* EmulatedBus::find(std::uint8_t id) {
  for (auto& s : servos_) {
    if (s.id() == id) return &s;
  }
  return nullptr;
}

bool EmulatedBus::answers(const ServoModel& s) const {
  return !silent_[static_cast<std::size_t>(&s - servos_.data())];
}

void EmulatedBus::set_silent(std::uint8_t id, bool silent) {
  if (ServoModel* s = find(id)) silent_[static_cast<std::size_t>(s - servos_.data())] = silent;
}

void EmulatedBus::raise_hardware_error(std::uint8_t id, std::uint8_t bits) {
  if (ServoModel* s = find(id)) s->raise_hardware_error(bits);
}

void EmulatedBus::apply_timed_faults() {
  for (const auto& f : config_.faults.silent) {
    if (t_ >= f.after_s) set_silent(f.id, true);
  }
  for (auto& f : config_.faults.overload) {
    if (f.after_s >= 0 && t_ >= f.after_s) {
      raise_hardware_error(f.id, dxl::hardware_error::overload);
      f.after_s = -1;  // once
    }
  }
}

void EmulatedBus::add_reply(std::vector<Reply>& out, const ServoModel& s, std::uint8_t error, const Bytes& data) {
  Reply r;
  r.bytes = dxl::make_status(s.id(), static_cast<std::uint8_t>(error | s.alert()), data);
  const double start = bus_free_ + s.return_delay_register() * 2e-6;
  bus_free_ = start + static_cast<double>(r.bytes.size()) * byte_time();
  r.due = bus_free_;
  ++replies_;
  out.push_back(std::move(r));
}

std::vector<Reply> EmulatedBus::handle(const Packet& p, std::size_t wire_bytes, double t) {
  advance(t);
  std::vector<Reply> out;
  ++instructions_;
  bus_free_ = std::max(bus_free_, t) + static_cast<double>(wire_bytes) * byte_time();
  for (auto& s : servos_) s.note_instruction(t);
  namespace inst = dxl::instruction;
  namespace e = dxl::status_error;
  const bool broadcast = p.id == dxl::kBroadcastId;

  if (p.instruction == inst::sync_read) {
    const auto req = dxl::decode_sync_read(p.params);
    if (!broadcast || !req) return out;  // malformed: nobody can tell it was for them
    for (auto id : req->ids) {
      ServoModel* s = find(id);
      if (!s || !answers(*s)) continue;
      Bytes data;
      const std::uint8_t error = s->read(req->address, req->length, data);
      add_reply(out, *s, error, data);
    }
    return out;
  }
  if (p.instruction == inst::sync_write) {
    const auto req = dxl::decode_sync_write(p.params);
    if (!broadcast || !req) return out;
    for (const auto& entry : req->entries) {
      if (ServoModel* s = find(entry.id); s && answers(*s)) s->write(req->address, entry.data);
    }
    return out;
  }
  // Instructions for one id or for all (broadcast).
  for (auto& s : servos_) {
    if (!(broadcast || s.id() == p.id) || !answers(s)) continue;
    const std::uint8_t level = s.status_return_level();
    switch (p.instruction) {
      case inst::ping: {  // always answered, broadcast included
        Bytes d;
        dxl::put_u16(d, dxl::kModelXM430W350);
        d.push_back(ServoModel::kFirmware);
        add_reply(out, s, e::none, d);
        break;
      }
      case inst::read: {
        const auto req = dxl::decode_read(p.params);
        Bytes data;
        const std::uint8_t error = req ? s.read(req->address, req->length, data) : e::data_length;
        if (!broadcast && level >= 1) add_reply(out, s, error, error ? Bytes{} : data);
        break;
      }
      case inst::write: {
        const auto req = dxl::decode_write(p.params);
        const std::uint8_t error = req ? s.write(req->address, req->data) : e::data_length;
        if (!broadcast && level >= 2) add_reply(out, s, error, {});
        break;
      }
      case inst::reboot: {
        if (!broadcast && level >= 2) add_reply(out, s, e::none, {});
        s.reboot();
        break;
      }
      default:  // Reg Write, Action, Factory Reset, Clear, Bulk Read/Write: not emulated
        if (!broadcast && level >= 2) add_reply(out, s, e::instruction, {});
        break;
    }
  }
  return out;
}

void EmulatedBus::advance(double t) {
  const double dt = config_.physics_dt;
  while (t_ + dt <= t + 1e-12) {
    apply_timed_faults();
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      current_[i] = servos_[i].control(t_, dt, world_->q(arm_, i), world_->qd(arm_, i));
      world_->add_joint_torque(arm_, i, kTorqueConstant * current_[i]);
    }
    world_->step(dt);
    t_ += dt;
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      servos_[i].update_present(t_, world_->q(arm_, i), world_->qd(arm_, i), current_[i]);
    }
  }
}

void EmulatedBus::apply_byte_faults(Bytes& bytes) {
  if (bytes.empty()) return;
  if (drop_next_ > 0) {  // a run of bytes lost from the middle of this reply
    const std::size_t at = std::min<std::size_t>(8, bytes.size() - 1);
    const std::size_t n = std::min(drop_next_, bytes.size() - at);
    bytes.erase(bytes.begin() + static_cast<std::ptrdiff_t>(at), bytes.begin() + static_cast<std::ptrdiff_t>(at + n));
    drop_next_ = 0;
  }
  if (corrupt_next_ > 0 && bytes.size() > 9 && (corrupt_id_ == 0xFF || bytes[4] == corrupt_id_)) {
    bytes[bytes.size() - 3] = static_cast<std::uint8_t>(bytes[bytes.size() - 3] ^ 0x10);
    corrupt_next_ = 0;
  }
  const auto& f = config_.faults;
  if (f.drop_probability <= 0 && f.corrupt_probability <= 0) return;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Bytes out;
  out.reserve(bytes.size());
  for (std::uint8_t b : bytes) {
    if (f.drop_probability > 0 && u(rng_) < f.drop_probability) continue;
    if (f.corrupt_probability > 0 && u(rng_) < f.corrupt_probability) {
      b = static_cast<std::uint8_t>(b ^ (1u << (rng_() % 8)));
    }
    out.push_back(b);
  }
  bytes.swap(out);
}

}  // namespace imp::arm_emulator
