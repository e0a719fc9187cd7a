#pragma once
// Payloads no well-behaved writer produces, for the reader tests. A string<N> member cannot
// hold more than N characters in its generated struct (fixed_string cuts on assignment), so a
// rogue's over-long id has to be written into the serialized bytes: serialize a sample whose
// string is a run of one marker character, then grow that run inside the payload.

#include <fastdds/rtps/common/SerializedPayload.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

namespace imp::test {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

/// What the generated type support writes for `sample` (the rogue's encoder).
template <class PubSub, class T>
Payload wire(T sample) {
  PubSub plain;
  Payload p(plain.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(plain.serialize(&sample, &p));
  return p;
}

/// Where the CDR string of `chars` times `fill` starts (its 4-byte length), or -1.
inline long find_string(const Payload& p, std::size_t chars, char fill) {
  const std::uint32_t length = static_cast<std::uint32_t>(chars + 1);  // CDR counts the NUL
  for (std::size_t at = 4; at + 4 + chars < p.length; at += 4) {
    std::uint32_t l;
    std::memcpy(&l, p.data + at, 4);
    if (l != length) continue;
    const auto* s = p.data + at + 4;
    if (std::all_of(s, s + chars, [&](auto c) { return c == static_cast<unsigned char>(fill); }) &&
        s[chars] == 0) {
      return static_cast<long>(at);
    }
  }
  return -1;
}

/// A payload holding `bytes`. SerializedPayload_t frees its buffer and copies shallowly, so
/// the test payloads live behind a unique_ptr and are never copied.
inline std::unique_ptr<Payload> payload_of(const std::vector<unsigned char>& bytes, const Payload& like) {
  auto out = std::make_unique<Payload>(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(out->data, bytes.data(), bytes.size());
  out->length = static_cast<std::uint32_t>(bytes.size());
  out->encapsulation = like.encapsulation;
  return out;
}

/// `p` with that string `extra` characters longer. `extra` a multiple of 8 keeps every later
/// member at the alignment it had, so only the string's length differs.
inline std::unique_ptr<Payload> grow_string(const Payload& p, std::size_t chars, char fill,
                                            std::size_t extra) {
  const long at = find_string(p, chars, fill);
  EXPECT_GE(at, 0) << "the marker string was not found in the payload";
  std::vector<unsigned char> bytes(p.data, p.data + p.length);
  if (at >= 0) {
    const std::uint32_t length = static_cast<std::uint32_t>(chars + extra + 1);
    std::memcpy(bytes.data() + at, &length, 4);
    bytes.insert(bytes.begin() + at + 4, extra, static_cast<unsigned char>(fill));
  }
  return payload_of(bytes, p);
}

/// `p` with a NUL in the middle of that string (same length).
inline std::unique_ptr<Payload> nul_inside(const Payload& p, std::size_t chars, char fill) {
  const long at = find_string(p, chars, fill);
  EXPECT_GE(at, 0) << "the marker string was not found in the payload";
  std::vector<unsigned char> bytes(p.data, p.data + p.length);
  if (at >= 0 && chars > 0) bytes[at + 4 + chars / 2] = 0;
  return payload_of(bytes, p);
}

}  // namespace imp::test
