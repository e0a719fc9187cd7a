#include "imp/dynamixel/errors.hpp"

#include <cstdio>

namespace imp::dynamixel {

std::string status_error_to_string(std::uint8_t error_byte) {
  std::string out = (error_byte & kAlertBit) ? "Alert (hardware error)" : "";
  const std::uint8_t number = error_byte & 0x7Fu;
  const char* name = nullptr;
  switch (number) {
    case status_error::none: break;
    case status_error::result_fail: name = "Result Fail"; break;
    case status_error::instruction: name = "Instruction Error"; break;
    case status_error::crc: name = "CRC Error"; break;
    case status_error::data_range: name = "Data Range Error"; break;
    case status_error::data_length: name = "Data Length Error"; break;
    case status_error::data_limit: name = "Data Limit Error"; break;
    case status_error::access: name = "Access Error"; break;
    default: break;
  }
  char unknown[32];
  if (number != 0 && !name) {
    std::snprintf(unknown, sizeof unknown, "unknown error 0x%02x", number);
    name = unknown;
  }
  if (name) out += (out.empty() ? "" : " + ") + std::string(name);
  return out.empty() ? "no error" : out;
}

std::string hardware_error_to_string(std::uint8_t bits) {
  struct Bit { std::uint8_t mask; const char* name; };
  static const Bit kBits[] = {
      {hardware_error::input_voltage, "Input Voltage Error"},
      {hardware_error::overheating, "Overheating Error"},
      {hardware_error::motor_encoder, "Motor Encoder Error"},
      {hardware_error::electrical_shock, "Electrical Shock Error"},
      {hardware_error::overload, "Overload Error"},
  };
  std::string out;
  std::uint8_t known = 0;
  for (const Bit& b : kBits) {
    known = static_cast<std::uint8_t>(known | b.mask);
    if (bits & b.mask) out += (out.empty() ? "" : ", ") + std::string(b.name);
  }
  if (bits & ~known) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "unused bits 0x%02x", bits & ~known);
    out += (out.empty() ? "" : ", ") + std::string(buf);
  }
  return out.empty() ? "none" : out;
}

}  // namespace imp::dynamixel
