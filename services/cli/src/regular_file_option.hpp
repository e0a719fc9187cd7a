#pragma once
// The check for options that name an input file. CLI::ExistingFile accepts a FIFO or a device
// (/dev/zero), which then hangs the reader or never ends; this one accepts regular files only.

#include "imp/common/regular_file.hpp"

#include <CLI/CLI.hpp>

namespace imp::cli {

inline const CLI::Validator kRegularFile(
    [](std::string& path) { return files::regular_file_check(path); }, "FILE", "REGULAR_FILE");

}  // namespace imp::cli
