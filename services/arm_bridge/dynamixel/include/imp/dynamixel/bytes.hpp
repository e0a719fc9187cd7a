#pragma once
// Byte buffers and little-endian fields (Protocol 2.0 puts every multi-byte field LSB first).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace imp::dynamixel {

using Bytes = std::vector<std::uint8_t>;

inline void put_u16(Bytes& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFFu));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
inline void put_u32(Bytes& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFu));
}
/// `size` (1, 2 or 4) little-endian bytes of v (two's complement for negative values).
inline void put_le(Bytes& out, std::int64_t v, std::size_t size) {
  const auto u = static_cast<std::uint64_t>(v);
  for (std::size_t i = 0; i < size; ++i) out.push_back(static_cast<std::uint8_t>((u >> (8 * i)) & 0xFFu));
}
inline std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
/// Signed value of `size` (1, 2 or 4) little-endian bytes.
inline std::int32_t get_signed(const std::uint8_t* p, std::size_t size) {
  if (size == 1) return static_cast<std::int8_t>(p[0]);
  if (size == 2) return static_cast<std::int16_t>(get_u16(p));
  return static_cast<std::int32_t>(get_u32(p));
}
/// Unsigned value of `size` (1, 2 or 4) little-endian bytes.
inline std::uint32_t get_unsigned(const std::uint8_t* p, std::size_t size) {
  if (size == 1) return p[0];
  if (size == 2) return get_u16(p);
  return get_u32(p);
}

}  // namespace imp::dynamixel
