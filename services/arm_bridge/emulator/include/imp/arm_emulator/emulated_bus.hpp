#pragma once
// N emulated XM430-W350 servos on one bus, driving the joints of one scene arm in the physics
// library: answers instruction packets as the servos would (who replies, in what order, after
// what delay on the wire) and steps the arm under the servo currents. No I/O and no clock of
// its own: the caller passes the time, so tests can run it without a pty or real time.
//
// Timing model (times in s on the emulator's clock):
//   an instruction of B bytes occupies the wire for B x 10 / baud after it arrived;
//   each replying servo then waits its Return Delay Time (2 us/unit) and sends its status,
//   which occupies the wire for its bytes' time; a Sync Read's servos reply one after another.
//   Reply::due is when the reply's last byte would have arrived at the host.
// Torque: tau = kTorqueConstant x current, current from ServoModel::control (ideal current loop).

#include "imp/arm_emulator/servo_model.hpp"
#include "imp/dynamixel/packet.hpp"
#include "imp/physics/physics_world.hpp"
#include "imp/physics/scene.hpp"

#include <memory>
#include <random>
#include <string>
#include <vector>

namespace imp::arm_emulator {

/// XM430-W350 torque per current: stall 4.1 N m at 2.3 A and 12 V (ROBOTIS spec, quoted from
/// memory: UNVERIFIED) = 1.78 N m/A; a fit to the e-Manual's torque-current graph on the ROBOTIS
/// forum gives a slope of 1.79 N m/A (with a -0.23 N m offset, i.e. friction, not modelled).
constexpr double kTorqueConstant = 1.78;

struct Faults {
  double drop_probability = 0.0;     ///< each reply byte is lost with this probability
  double corrupt_probability = 0.0;  ///< each reply byte gets a random bit flipped
  struct Timed {
    std::uint8_t id = 0;
    double after_s = 0.0;
  };
  std::vector<Timed> silent;    ///< this servo stops answering after t s
  std::vector<Timed> overload;  ///< this servo latches an Overload Error after t s
  std::uint32_t seed = 1;
};

struct EmulatorConfig {
  imp::physics::Scene scene;           ///< the learner arm is the emulated one
  std::vector<std::uint8_t> ids;       ///< one per joint of that arm, base to tip
  int baud = 1000000;                  ///< wire time; also the servos' Baud Rate register
  int return_delay_us = 500;           ///< initial Return Delay Time (factory: 500 us)
  double physics_dt = 0.0001;          ///< s, the servo loop and physics step (stability: docs)
  Faults faults;
};

struct Reply {
  double due = 0.0;  ///< s, when the last byte reaches the host
  imp::dynamixel::Bytes bytes;
};

class EmulatedBus {
 public:
  /// Throws std::invalid_argument on a bad configuration (ids vs joints, baud, dt).
  explicit EmulatedBus(EmulatorConfig config);

  /// An instruction packet that arrived complete at time t; returns the replies it causes.
  std::vector<Reply> handle(const imp::dynamixel::Packet& packet, std::size_t wire_bytes, double t);
  /// Steps servos and physics up to time t (whole physics steps).
  void advance(double t);
  /// Faults applied to outgoing bytes (drop / corrupt), deterministic for a seed.
  void apply_byte_faults(imp::dynamixel::Bytes& bytes);

  // Run-time fault injection (tests): the next reply loses n bytes from its middle / gets one
  // bit flipped in its middle (after the header, so the host sees a broken packet, not noise).
  void drop_in_next_reply(std::size_t n) { drop_next_ = n; }
  /// Corrupts the next reply from servo `id` (0xFF: from any servo).
  void corrupt_next_reply(std::uint8_t id = 0xFF) {
    corrupt_next_ = 1;
    corrupt_id_ = id;
  }
  void set_silent(std::uint8_t id, bool silent);
  void raise_hardware_error(std::uint8_t id, std::uint8_t bits);

  double time() const { return t_; }
  std::size_t servo_count() const { return servos_.size(); }
  const ServoModel& servo(std::size_t i) const { return servos_[i]; }
  double joint_position(std::size_t i) const;
  double joint_velocity(std::size_t i) const;
  double byte_time() const { return 10.0 / baud_; }
  std::uint64_t instructions() const { return instructions_; }
  std::uint64_t replies() const { return replies_; }

 private:
  ServoModel* find(std::uint8_t id);
  bool answers(const ServoModel& s) const;
  void add_reply(std::vector<Reply>& out, const ServoModel& s, std::uint8_t error,
                 const imp::dynamixel::Bytes& data);
  void apply_timed_faults();

  EmulatorConfig config_;
  std::unique_ptr<imp::physics::PhysicsWorld> world_;
  std::size_t arm_ = 0;
  std::vector<ServoModel> servos_;
  std::vector<bool> silent_;
  std::vector<double> current_;  // A, applied during the last step
  double t_ = 0.0;
  int baud_;
  double bus_free_ = 0.0;  // when the wire is next free
  std::mt19937 rng_;
  std::size_t drop_next_ = 0, corrupt_next_ = 0;
  std::uint8_t corrupt_id_ = 0xFF;
  std::uint64_t instructions_ = 0, replies_ = 0;
};

}  // namespace imp::arm_emulator
