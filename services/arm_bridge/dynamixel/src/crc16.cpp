#include "imp/dynamixel/crc16.hpp"

#include <array>

namespace imp::dynamixel {
namespace {

// table[i] = CRC of the byte i shifted into the top of the register (MSB-first, poly 0x8005).
constexpr std::array<std::uint16_t, 256> make_table() {
  std::array<std::uint16_t, 256> table{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned crc = i << 8;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 0x8000u) ? ((crc << 1) ^ 0x8005u) : (crc << 1);
    table[i] = static_cast<std::uint16_t>(crc & 0xFFFFu);
  }
  return table;
}
constexpr std::array<std::uint16_t, 256> kTable = make_table();
static_assert(kTable[1] == 0x8005, "the SDK's table has 0x8005 at index 1");

}  // namespace

std::uint16_t crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t k = 0; k < n; ++k) {
    const unsigned i = ((crc >> 8) ^ data[k]) & 0xFFu;
    crc = static_cast<std::uint16_t>((crc << 8) ^ kTable[i]);
  }
  return crc;
}

}  // namespace imp::dynamixel
