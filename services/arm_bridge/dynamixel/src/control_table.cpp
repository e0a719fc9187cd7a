#include "imp/dynamixel/control_table.hpp"

#include <cmath>

namespace imp::dynamixel {
namespace units {

std::int32_t position_to_tick(double rad) {
  return kZeroTick + static_cast<std::int32_t>(std::lround(rad / kRadPerTick));
}
double tick_to_position(std::int32_t tick) { return (tick - kZeroTick) * kRadPerTick; }
std::int32_t velocity_to_units(double rad_s) {
  return static_cast<std::int32_t>(std::lround(rad_s / kRadPerSecPerUnit));
}
double units_to_velocity(std::int32_t u) { return u * kRadPerSecPerUnit; }
std::int32_t current_to_units(double amp) {
  return static_cast<std::int32_t>(std::lround(amp / kAmpPerUnit));
}
double units_to_current(std::int32_t u) { return u * kAmpPerUnit; }

}  // namespace units

namespace {
constexpr int kBauds[] = {9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000, 4500000};
}

std::optional<std::uint8_t> baud_register_for(int bps) {
  for (std::uint8_t i = 0; i < 8; ++i) {
    if (kBauds[i] == bps) return i;
  }
  return std::nullopt;
}

int baud_for_register(std::uint8_t value) { return value < 8 ? kBauds[value] : 0; }

}  // namespace imp::dynamixel
