#pragma once
// Names for the status packet's error byte (§1.2) and the Hardware Error Status bits (§4.3).

#include <cstdint>
#include <string>

namespace imp::dynamixel {

constexpr std::uint8_t kAlertBit = 0x80;

namespace status_error {
constexpr std::uint8_t none = 0x00;
constexpr std::uint8_t result_fail = 0x01;
constexpr std::uint8_t instruction = 0x02;
constexpr std::uint8_t crc = 0x03;
constexpr std::uint8_t data_range = 0x04;
constexpr std::uint8_t data_length = 0x05;
constexpr std::uint8_t data_limit = 0x06;
constexpr std::uint8_t access = 0x07;
}  // namespace status_error

namespace hardware_error {
constexpr std::uint8_t input_voltage = 0x01;
constexpr std::uint8_t overheating = 0x04;
constexpr std::uint8_t motor_encoder = 0x08;
constexpr std::uint8_t electrical_shock = 0x10;
constexpr std::uint8_t overload = 0x20;
}  // namespace hardware_error

/// "Access Error", "Alert + Data Range Error", "no error", "unknown error 0x0b".
std::string status_error_to_string(std::uint8_t error_byte);
/// "Overload Error, Overheating Error", or "none".
std::string hardware_error_to_string(std::uint8_t bits);

}  // namespace imp::dynamixel
