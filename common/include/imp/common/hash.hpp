#pragma once
// Content hashes that name things sent by reference (scenes, trajectories): FNV-1a 64 as 16
// lower-case hex digits. Not cryptographic; collisions between a handful of scenes are
// not a concern.

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace imp {

inline std::uint64_t fnv1a64(std::string_view text, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

inline std::string content_hash(std::string_view text) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(text)));
  return buf;
}

}  // namespace imp
