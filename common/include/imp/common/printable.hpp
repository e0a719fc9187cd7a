#pragma once
// Text from outside (bus samples, recordings, file contents, error messages quoting them) made
// safe to print on a terminal: one line, no escape sequence that could move the cursor, clear
// the screen, fake a log line or reorder text.

#include <cstddef>
#include <limits>
#include <string>
#include <string_view>

namespace imp::text {

/// `text` as one printable line, every byte of it still recoverable from the escapes:
///   newline, carriage return, tab -> \n \r \t;  a backslash -> \\ ;
///   other C0 controls and DEL, and bytes that are not UTF-8 -> \xNN;
///   C1 controls (U+0080-U+009F), line and paragraph separators (U+2028, U+2029) and the
///   bidirectional overrides and isolates (U+202A-U+202E, U+2066-U+2069) -> \uNNNN.
/// Valid UTF-8 otherwise stays as it is. Longer than `max_bytes` (after escaping): cut at a
/// character boundary and "..." appended.
std::string printable(std::string_view text,
                      std::size_t max_bytes = std::numeric_limits<std::size_t>::max());

}  // namespace imp::text
