#include "imp/arm_emulator/servo_model.hpp"

#include "imp/dynamixel/control_table.hpp"
#include "imp/dynamixel/errors.hpp"

#include <algorithm>
#include <cmath>

namespace imp::arm_emulator {

namespace dxl = imp::dynamixel;
namespace err = imp::dynamixel::status_error;
using dxl::Bytes;

namespace {

enum class Access { r, rw };

struct ItemSpec {
  std::uint16_t address;
  std::uint16_t size;
  Access access;
  std::int64_t min, max;  // raw register range (Data Range Error outside)
};

// The emulated items (facts §4.1, §4.2). Ranges marked UNVERIFIED there are taken as written.
constexpr ItemSpec kItems[] = {
    {0, 2, Access::r, 0, 65535},        {2, 4, Access::r, 0, 0},
    {6, 1, Access::r, 0, 255},          {7, 1, Access::rw, 0, 252},
    {8, 1, Access::rw, 0, 7},           {9, 1, Access::rw, 0, 254},
    {10, 1, Access::rw, 0, 5},          {11, 1, Access::rw, 0, 16},
    {12, 1, Access::rw, 0, 255},        {13, 1, Access::rw, 1, 2},
    {20, 4, Access::rw, -1044479, 1044479}, {24, 4, Access::rw, 0, 1023},
    {31, 1, Access::rw, 0, 100},        {32, 2, Access::rw, 95, 160},
    {34, 2, Access::rw, 95, 160},       {36, 2, Access::rw, 0, 885},
    {38, 2, Access::rw, 0, 1193},       {40, 4, Access::rw, 0, 32767},
    {44, 4, Access::rw, 0, 1023},       {48, 4, Access::rw, 0, 4095},
    {52, 4, Access::rw, 0, 4095},       {63, 1, Access::rw, 0, 0x3D},
    {64, 1, Access::rw, 0, 1},          {65, 1, Access::rw, 0, 1},
    {68, 1, Access::rw, 0, 2},          {69, 1, Access::r, 0, 1},
    {70, 1, Access::r, 0, 255},         {76, 2, Access::rw, 0, 16383},
    {78, 2, Access::rw, 0, 16383},      {80, 2, Access::rw, 0, 16383},
    {82, 2, Access::rw, 0, 16383},      {84, 2, Access::rw, 0, 16383},
    {88, 2, Access::rw, 0, 16383},      {90, 2, Access::rw, 0, 16383},
    {98, 1, Access::rw, 0, 127},        {100, 2, Access::rw, -885, 885},
    {102, 2, Access::rw, -1193, 1193},  {104, 4, Access::rw, -1023, 1023},
    {108, 4, Access::rw, 0, 32767},     {112, 4, Access::rw, 0, 32767},
    {116, 4, Access::rw, -1048575, 1048575}, {120, 2, Access::r, 0, 32767},
    {122, 1, Access::r, 0, 1},          {123, 1, Access::r, 0, 255},
    {124, 2, Access::r, -885, 885},     {126, 2, Access::r, -32768, 32767},
    {128, 4, Access::r, INT32_MIN, INT32_MAX}, {132, 4, Access::r, INT32_MIN, INT32_MAX},
    {136, 4, Access::r, INT32_MIN, INT32_MAX}, {140, 4, Access::r, INT32_MIN, INT32_MAX},
    {144, 2, Access::r, 0, 65535},      {146, 1, Access::r, 0, 255},
};

const ItemSpec* item_at(std::uint16_t address) {
  for (const ItemSpec& it : kItems) {
    if (it.address == address) return &it;
  }
  return nullptr;
}

bool is_goal(std::uint16_t address) { return address >= 100 && address < 120; }
bool valid_mode(std::int64_t m) { return m == 0 || m == 1 || m == 3 || m == 4 || m == 5 || m == 16; }

std::int64_t decode(const std::uint8_t* p, std::uint16_t size, bool is_signed) {
  return is_signed ? static_cast<std::int64_t>(dxl::get_signed(p, size))
                   : static_cast<std::int64_t>(dxl::get_unsigned(p, size));
}

}  // namespace

ServoModel::ServoModel(std::uint8_t id, std::uint8_t baud_register, std::uint8_t return_delay) {
  // EEPROM defaults (facts §4.1).
  set(0, 2, dxl::kModelXM430W350);
  set(6, 1, kFirmware);
  set(7, 1, id);
  set(8, 1, baud_register);
  set(9, 1, return_delay);
  set(11, 1, 3);
  set(12, 1, 255);
  set(13, 1, 2);
  set(24, 4, 10);
  set(31, 1, 80);
  set(32, 2, 160);
  set(34, 2, 95);
  set(36, 2, 885);
  set(38, 2, 1193);
  set(40, 4, 32767);
  set(44, 4, 350);
  set(48, 4, 4095);
  set(52, 4, 0);
  set(63, 1, 0x34);
  reset_ram();
}

std::int32_t ServoModel::get(std::uint16_t address, std::uint16_t size) const {
  return dxl::get_signed(table_.data() + address, size);
}

void ServoModel::set(std::uint16_t address, std::uint16_t size, std::int64_t value) {
  const auto u = static_cast<std::uint64_t>(value);
  for (std::uint16_t i = 0; i < size; ++i) table_[address + i] = static_cast<std::uint8_t>((u >> (8 * i)) & 0xFFu);
}

void ServoModel::reset_ram() {
  const std::int32_t present = get(132, 4);
  std::fill(table_.begin() + 64, table_.end(), 0);
  set(68, 1, 2);
  set(132, 4, present);
  set(144, 2, 120);  // 12.0 V supply
  set(146, 1, 40);   // 40 degC
  apply_mode_defaults();
  set(116, 4, present);  // hold where it is when torque comes on
  integral_ = 0.0;
}

// What an Operating Mode change resets (facts §5.5). The mode-5 defaults are UNVERIFIED; these
// are the table's initial values.
void ServoModel::apply_mode_defaults() {
  set(76, 2, 1920);
  set(78, 2, 100);
  set(80, 2, 0);
  set(82, 2, 0);
  set(84, 2, 800);
  set(88, 2, 0);
  set(90, 2, 0);
  set(108, 4, 0);
  set(112, 4, 0);
  set(100, 2, get(36, 2));
  set(102, 2, get(38, 2));
  integral_ = 0.0;
}

std::uint8_t ServoModel::read(std::uint16_t address, std::uint16_t length, Bytes& out) const {
  out.clear();
  if (length == 0 || static_cast<std::size_t>(address) + length > kTableSize) return err::access;
  out.assign(table_.begin() + address, table_.begin() + address + length);
  return err::none;
}

std::uint8_t ServoModel::write(std::uint16_t address, const Bytes& data) {
  const std::size_t end = static_cast<std::size_t>(address) + data.size();
  if (data.empty() || end > kTableSize) return err::access;
  if (!item_at(address)) return err::access;  // must start on an item
  // Pass 1: check every item the write covers; gaps between items are skipped.
  for (std::size_t a = address; a < end;) {
    const ItemSpec* it = item_at(static_cast<std::uint16_t>(a));
    if (!it) {
      ++a;
      continue;
    }
    if (a + it->size > end) return err::data_length;
    if (it->access != Access::rw) return err::access;
    if (it->address < 64 && torque_enabled()) return err::access;  // EEPROM locked
    if (is_goal(it->address) && watchdog_tripped()) return err::data_range;
    const std::uint8_t* p = data.data() + (a - address);
    const bool is_signed = it->min < 0;
    const std::int64_t v = decode(p, it->size, is_signed);
    if (it->address == 98) {
      // Bus Watchdog: 0 clears, 1..127 arms; anything else (incl. -1) is refused.
      if (v < 0 || v > 127) return err::data_range;
    } else if (v < it->min || v > it->max) {
      return err::data_range;
    }
    if (it->address == 11 && !valid_mode(v)) return err::data_range;
    if (it->address == 64 && v == 1 && table_[70] != 0) return err::result_fail;  // UNVERIFIED code
    // Goal values beyond their limit items (Data Limit Error; facts §8 marks the code UNVERIFIED).
    if (it->address == 102 && std::abs(v) > get(38, 2)) return err::data_limit;
    if (it->address == 100 && std::abs(v) > get(36, 2)) return err::data_limit;
    if (it->address == 104 && std::abs(v) > get(44, 4)) return err::data_limit;
    if (it->address == 116 && operating_mode() == 3 && (v < get(52, 4) || v > get(48, 4))) return err::data_limit;
    a += it->size;
  }
  // Pass 2: apply, with the side effects.
  const std::uint8_t old_mode = operating_mode();
  const bool was_on = torque_enabled();
  for (std::size_t a = address; a < end;) {
    const ItemSpec* it = item_at(static_cast<std::uint16_t>(a));
    if (!it) {
      ++a;
      continue;
    }
    std::copy(data.begin() + static_cast<std::ptrdiff_t>(a - address),
              data.begin() + static_cast<std::ptrdiff_t>(a - address + it->size), table_.begin() + it->address);
    a += it->size;
  }
  if (operating_mode() != old_mode) apply_mode_defaults();
  if (!was_on && torque_enabled()) integral_ = 0.0;
  return err::none;
}

void ServoModel::reboot() {
  table_[70] = 0;
  reset_ram();
}

void ServoModel::raise_hardware_error(std::uint8_t bits) {
  table_[70] = static_cast<std::uint8_t>(table_[70] | bits);
  if (table_[63] & bits) table_[64] = 0;  // Shutdown: torque off, output 0
}

double ServoModel::control(double t, double dt, double q, double qd) {
  const std::int32_t watchdog = static_cast<std::int8_t>(table_[98]);
  if (torque_enabled() && watchdog > 0 && t - last_instruction_t_ > watchdog * dxl::units::kBusWatchdogSecPerUnit) {
    // Trip (facts §5.6): -1, goals read-only, the servo stops. Position modes hold the present
    // position; current mode drops its current to 0 (UNVERIFIED: what "stops" means there).
    table_[98] = 0xFF;
    set(116, 4, get(132, 4));
    if (operating_mode() == 0) set(102, 2, 0);
  }
  if (!torque_enabled() || table_[70] != 0) {
    integral_ = 0.0;
    return 0.0;
  }
  const double limit = get(38, 2);
  double units = 0.0;
  if (operating_mode() == 0) {
    units = std::clamp<double>(get(102, 2), -limit, limit);
  } else if (operating_mode() == 5) {
    const double ticks = q / dxl::units::kRadPerTick + dxl::units::kZeroTick;
    const double e = get(116, 4) - std::round(ticks);           // the encoder has whole ticks
    const double de = -qd / dxl::units::kRadPerTick * 1e-3;     // ticks per 1 ms sample
    integral_ += e * dt / 1e-3;
    const double i_gain = get(82, 2) / 65536.0;
    // Anti-windup (ROBOTIS's Ka is not published): the integral alone never exceeds the limit.
    if (i_gain > 0) integral_ = std::clamp(integral_, -limit / i_gain, limit / i_gain);
    units = get(84, 2) / 128.0 * e + i_gain * integral_ + get(80, 2) / 16.0 * de;
    const double cap = std::min<double>(std::abs(get(102, 2)), limit);
    units = std::clamp(units, -cap, cap);
  }
  return units * dxl::units::kAmpPerUnit;
}

void ServoModel::update_present(double t, double q, double qd, double current_a) {
  set(132, 4, dxl::units::position_to_tick(q));
  const std::int32_t vel = dxl::units::velocity_to_units(qd);
  set(128, 4, vel);
  set(126, 2, std::clamp<std::int32_t>(static_cast<std::int32_t>(std::lround(current_a / dxl::units::kAmpPerUnit)),
                                       -32768, 32767));
  set(120, 2, static_cast<std::int64_t>(std::fmod(t * 1000.0, 32768.0)));
  set(122, 1, std::abs(vel) > get(24, 4) ? 1 : 0);
  set(136, 4, vel);
  set(140, 4, get(116, 4));
  if (!powered_) {
    set(116, 4, get(132, 4));
    powered_ = true;
  }
}

}  // namespace imp::arm_emulator
