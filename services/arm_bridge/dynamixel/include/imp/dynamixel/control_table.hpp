#pragma once
// XM430-W350 control table addresses (Protocol 2.0) and unit conversions
// (DYNAMIXEL-FACTS.md §4, §5). Shared by DynamixelArm and the emulator so the two cannot
// disagree on an address.

#include <cstdint>
#include <optional>

namespace imp::dynamixel {

struct Item {
  std::uint16_t address;
  std::uint16_t size;
};

namespace reg {
constexpr Item model_number{0, 2};
constexpr Item model_information{2, 4};
constexpr Item firmware_version{6, 1};
constexpr Item id{7, 1};
constexpr Item baud_rate{8, 1};
constexpr Item return_delay_time{9, 1};
constexpr Item drive_mode{10, 1};
constexpr Item operating_mode{11, 1};
constexpr Item secondary_id{12, 1};
constexpr Item protocol_type{13, 1};
constexpr Item homing_offset{20, 4};
constexpr Item moving_threshold{24, 4};
constexpr Item temperature_limit{31, 1};
constexpr Item max_voltage_limit{32, 2};
constexpr Item min_voltage_limit{34, 2};
constexpr Item pwm_limit{36, 2};
constexpr Item current_limit{38, 2};
constexpr Item acceleration_limit{40, 4};
constexpr Item velocity_limit{44, 4};
constexpr Item max_position_limit{48, 4};
constexpr Item min_position_limit{52, 4};
constexpr Item shutdown{63, 1};
constexpr Item torque_enable{64, 1};
constexpr Item led{65, 1};
constexpr Item status_return_level{68, 1};
constexpr Item registered_instruction{69, 1};
constexpr Item hardware_error_status{70, 1};
constexpr Item velocity_i_gain{76, 2};
constexpr Item velocity_p_gain{78, 2};
constexpr Item position_d_gain{80, 2};
constexpr Item position_i_gain{82, 2};
constexpr Item position_p_gain{84, 2};
constexpr Item feedforward_2nd_gain{88, 2};
constexpr Item feedforward_1st_gain{90, 2};
constexpr Item bus_watchdog{98, 1};
constexpr Item goal_pwm{100, 2};
constexpr Item goal_current{102, 2};
constexpr Item goal_velocity{104, 4};
constexpr Item profile_acceleration{108, 4};
constexpr Item profile_velocity{112, 4};
constexpr Item goal_position{116, 4};
constexpr Item realtime_tick{120, 2};
constexpr Item moving{122, 1};
constexpr Item moving_status{123, 1};
constexpr Item present_pwm{124, 2};
constexpr Item present_current{126, 2};
constexpr Item present_velocity{128, 4};
constexpr Item present_position{132, 4};
constexpr Item velocity_trajectory{136, 4};
constexpr Item position_trajectory{140, 4};
constexpr Item present_input_voltage{144, 2};
constexpr Item present_temperature{146, 1};
}  // namespace reg

// Blocks DynamixelArm moves in one Sync Read / Sync Write.
constexpr Item kStateBlock{126, 10};   // Present Current, Velocity, Position
constexpr Item kGoalBlock{102, 18};    // Goal Current, Velocity, Profile Acc/Vel, Goal Position
constexpr Item kGainBlock{80, 6};      // Position D, I, P gains
constexpr Item kAlertBlock{64, 7};     // Torque Enable .. Hardware Error Status

constexpr std::uint16_t kModelXM430W350 = 1020;
constexpr std::uint8_t kModeCurrent = 0;          // Operating Mode 0
constexpr std::uint8_t kModeCurrentPosition = 5;  // Operating Mode 5

namespace units {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerTick = 2.0 * kPi / 4096.0;   // Present/Goal Position
constexpr std::int32_t kZeroTick = 2048;             // tick 2048 = 0 rad
constexpr double kRadPerSecPerUnit = 0.0239691227;   // SDK model's velocity unit (~0.229 rpm)
constexpr double kAmpPerUnit = 0.00269;              // Goal/Present Current, Current Limit
constexpr double kBusWatchdogSecPerUnit = 0.02;

std::int32_t position_to_tick(double rad);
double tick_to_position(std::int32_t tick);
std::int32_t velocity_to_units(double rad_s);
double units_to_velocity(std::int32_t units);
std::int32_t current_to_units(double amp);  // rounded to nearest
double units_to_current(std::int32_t units);
}  // namespace units

/// Baud Rate register (8) value for bit/s, nullopt when the XM430 has none (§6.1).
std::optional<std::uint8_t> baud_register_for(int bits_per_second);
/// bit/s of a Baud Rate register value, 0 when unknown.
int baud_for_register(std::uint8_t value);

}  // namespace imp::dynamixel
