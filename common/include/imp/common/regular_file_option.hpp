#pragma once
// The check for options that name an input file. CLI::ExistingFile accepts a FIFO or a device
// (/dev/zero), which then hangs the reader or never ends; this one accepts regular files only.
// Header-only, for the programs that parse with CLI11 (the services' shared options, imp).

#include "imp/common/regular_file.hpp"

#include <CLI/CLI.hpp>

namespace imp::files {

inline const CLI::Validator kRegularFile(
    [](std::string& path) { return regular_file_check(path); }, "FILE", "REGULAR_FILE");

}  // namespace imp::files
