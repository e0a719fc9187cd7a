#pragma once
// CRC-16 of Protocol 2.0 (DYNAMIXEL-FACTS.md §2.1): polynomial 0x8005, initial 0, MSB first,
// no reflection, no final XOR (CRC-16/UMTS, a.k.a. BUYPASS). Table-driven as in the SDK.

#include <cstddef>
#include <cstdint>

namespace imp::dynamixel {

/// CRC over n bytes, continuing from `crc` (0 for a new packet).
std::uint16_t crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0);

}  // namespace imp::dynamixel
