#pragma once
// The error a recording writer throws when the file system refuses: the file, what failed
// and errno's reason ("No space left on device", "Read-only file system"), read right after
// the failed call. Internal to the logger library.

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace imp::logger::detail {

inline std::runtime_error file_error(const std::string& path, const char* what) {
  const int e = errno;
  return std::runtime_error("recording file " + path + ": " + what +
                            (e != 0 ? std::string(": ") + std::strerror(e) : std::string()));
}

}  // namespace imp::logger::detail
