#pragma once
// The member type of a long bounded string of the contract (string<N> with N > 255 in idl/):
// a std::string that knows its bound. fastddsgen 2.3 makes every string<N> a fixed_string<N>,
// which holds N + 1 bytes inline in every object (1 MiB per Scene, 8 KiB per episode answer,
// zeroed at each construction); idl/bounded_strings.cmake puts this type in its place in the
// generated code. The bound is enforced where samples are read (the patched decoder refuses a
// longer string or one holding a NUL) and checked by writers; this type does not cut.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace imp::msg {

template <std::size_t N>
class bounded_text : public std::string {
 public:
  /// The bound, in characters (hides std::string::max_size() on purpose: it is what the
  /// patched decoder compares with, as for fixed_string<N>::max_size).
  static constexpr std::size_t max_size = N;

  bounded_text() = default;
  bounded_text(const std::string& s) : std::string(s) {}             // NOLINT: implicit on purpose
  bounded_text(std::string&& s) noexcept : std::string(std::move(s)) {}  // NOLINT
  bounded_text(const char* s) : std::string(s) {}                    // NOLINT
  bounded_text& operator=(const std::string& s) { std::string::operator=(s); return *this; }
  bounded_text& operator=(std::string&& s) noexcept { std::string::operator=(std::move(s)); return *this; }
  bounded_text& operator=(const char* s) { std::string::operator=(s); return *this; }

  /// As fixed_string<N>::to_string().
  const std::string& to_string() const { return *this; }
};

/// `strings` as a sequence<string<N>, M> member's vector (of fixed_string<N>, which would cut
/// a longer string: the writer checks the lengths).
template <class Sequence, class Strings>
Sequence to_sequence(const Strings& strings) {
  return Sequence(strings.begin(), strings.end());
}

}  // namespace imp::msg
