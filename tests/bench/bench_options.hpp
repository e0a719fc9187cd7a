#pragma once
// Command-line numbers for the benchmark programs: checked, so that a typo is an error that
// names the option instead of a zero that runs (or divides by) nothing.

#include <cerrno>
#include <cstdio>
#include <cstdlib>

namespace bench {

/// The integer `text` given to option `name` of `program`, within [low, high]; otherwise a
/// message on stderr and exit status 2.
inline long integer_option(const char* program, const char* name, const char* text, long low,
                           long high) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < low || v > high) {
    std::fprintf(stderr, "%s: %s expects an integer from %ld to %ld, got '%s'\n", program, name,
                 low, high, text);
    std::exit(2);
  }
  return v;
}

}  // namespace bench
