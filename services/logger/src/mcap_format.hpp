#pragma once
// MCAP's wire primitives (little-endian integers, u32-prefixed strings) and opcodes, shared by
// the writer and the reader.

#include <cstdint>
#include <cstring>
#include <string>

namespace imp::logger::mcap {

inline constexpr char magic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  statistics = 0x0B,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

inline void put_u8(std::string& b, std::uint8_t v) { b.push_back(static_cast<char>(v)); }
template <class T>
void put_le(std::string& b, T v) {
  for (unsigned i = 0; i < sizeof(T); ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
inline void put_u16(std::string& b, std::uint16_t v) { put_le(b, v); }
inline void put_u32(std::string& b, std::uint32_t v) { put_le(b, v); }
inline void put_u64(std::string& b, std::uint64_t v) { put_le(b, v); }
inline void put_string(std::string& b, const std::string& s) {
  put_u32(b, static_cast<std::uint32_t>(s.size()));
  b += s;
}
/// opcode, u64 content length, content.
inline std::string record(Op op, const std::string& content) {
  std::string r;
  r.reserve(9 + content.size());
  put_u8(r, op);
  put_u64(r, content.size());
  r += content;
  return r;
}

template <class T>
T get_le(const unsigned char* p) {
  T v = 0;
  for (unsigned i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(p[i]) << (8 * i));
  return v;
}

}  // namespace imp::logger::mcap
