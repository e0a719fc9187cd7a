#pragma once
// One emulated XM430-W350: its control table (EEPROM 0..63, RAM 64..146) with access rights,
// ranges and the error codes of DYNAMIXEL-FACTS.md §8, Operating Modes 0 and 5, Torque Enable,
// the Bus Watchdog and latched hardware errors. No I/O and no physics: the EmulatedBus feeds
// it instructions and joint state and asks it for a motor current.
//
// The mode-5 loop (docs/arm-bridge-emulator.md states it in SI units), in the table's units:
//   e   = Goal Position - Present Position                [ticks]
//   de  = -Present velocity in ticks per 1 ms sample      [ticks/ms]   (no derivative kick)
//   Ie += e per 1 ms sample                                [ticks x samples]
//   i   = P/128 * e + I/65536 * Ie + D/16 * de            [current units, 2.69 mA]
//   i is clipped to +-|Goal Current| and +-Current Limit; the current loop is ideal.
// Mode 0: i = Goal Current (clipped to Current Limit). Torque off or a latched hardware error:
// i = 0. Modes 1, 3, 4 and 16 are accepted by the table but drive no current (not emulated).

#include "imp/dynamixel/bytes.hpp"

#include <array>
#include <cstdint>

namespace imp::arm_emulator {

class ServoModel {
 public:
  static constexpr std::size_t kTableSize = 147;  // through Present Temperature (146)
  static constexpr std::uint8_t kFirmware = 48;   // an example value (facts §2.3)

  explicit ServoModel(std::uint8_t id, std::uint8_t baud_register = 3, std::uint8_t return_delay = 250);

  std::uint8_t id() const { return table_[7]; }
  /// Read of [address, address+length): the error byte (0 = ok) and the data.
  std::uint8_t read(std::uint16_t address, std::uint16_t length, imp::dynamixel::Bytes& out) const;
  /// Write of data at address: all items checked first, nothing applied on an error.
  std::uint8_t write(std::uint16_t address, const imp::dynamixel::Bytes& data);
  /// Reboot: RAM to its defaults, hardware error cleared, torque off; EEPROM kept.
  void reboot();

  /// The error byte's Alert bit while a hardware error is latched.
  std::uint8_t alert() const { return table_[70] != 0 ? 0x80 : 0x00; }
  std::uint8_t status_return_level() const { return table_[68]; }
  std::uint8_t return_delay_register() const { return table_[9]; }
  std::uint8_t baud_register() const { return table_[8]; }
  bool torque_enabled() const { return table_[64] == 1; }
  std::uint8_t operating_mode() const { return table_[11]; }
  bool watchdog_tripped() const { return table_[98] == 0xFF; }

  /// Any instruction packet seen on the bus at time t (s): feeds the Bus Watchdog.
  void note_instruction(double t) { last_instruction_t_ = t; }
  /// A hardware error (Hardware Error Status bits) from now on; torque goes off if Shutdown has it.
  void raise_hardware_error(std::uint8_t bits);

  /// One servo-loop step at time t (s) of length dt (s) given the joint state: checks the Bus
  /// Watchdog, returns the motor current (A) to apply during the step.
  double control(double t, double dt, double q, double qd);
  /// After the physics step: Present Position/Velocity/Current and the clock.
  void update_present(double t, double q, double qd, double current_a);

 private:
  std::int32_t get(std::uint16_t address, std::uint16_t size) const;
  void set(std::uint16_t address, std::uint16_t size, std::int64_t value);
  void reset_ram();
  void apply_mode_defaults();

  std::array<std::uint8_t, kTableSize> table_{};
  double last_instruction_t_ = 0.0;
  double integral_ = 0.0;  // ticks x samples
  bool powered_ = false;   // Goal Position = Present Position at the first update
};

}  // namespace imp::arm_emulator
