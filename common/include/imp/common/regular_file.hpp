#pragma once
// Reading a file named by a user or a run directory: only a regular file, of bounded size.
// A FIFO, a device (/dev/zero), a directory or a socket passes an "it exists" check but would
// hang the reader or never end; they are refused with an error naming the file.

#include <cstddef>
#include <string>

namespace imp::files {

/// What kind of thing `path` is ("a FIFO", "a directory", ...), "missing" when it does not
/// exist, or "" when it is a regular file.
std::string not_regular_reason(const std::string& path);

/// The whole content of the regular file `path`. Throws config::ConfigError
/// "<path>: cannot open file [(<errno text>)]", "<path>: not a regular file (a FIFO)" or
/// "<path>: too large (N bytes, at most M)". Opened with O_NONBLOCK so that a FIFO cannot
/// block the open itself; fstat on the opened descriptor decides (no check-then-open race).
std::string read_regular_file(const std::string& path, std::size_t max_bytes);

/// A CLI11 validator for options that name an input file: "" when `path` is a regular file,
/// else the reason. Used instead of CLI::ExistingFile, which accepts FIFOs and devices.
std::string regular_file_check(const std::string& path);

}  // namespace imp::files
