#pragma once
// Files of a run directory, written so that a crash at any instant leaves a usable state.

#include <nlohmann/json.hpp>

#include <string>

namespace imp::learn {

/// Writes `text` to `path` atomically: a temporary file in the same directory, fsync, rename,
/// fsync of the directory. Throws std::runtime_error naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& text);
void write_json_atomically(const std::string& path, const nlohmann::json& value);

/// Creates the directory and its parents (like mkdir -p).
void make_directories(const std::string& path);

/// Creates and returns "<parent>/<name>-YYYYMMDD-HHMMSS" (local time), with "-2", "-3"... if
/// that exists; processes creating one at the same time each get their own.
std::string new_run_directory(const std::string& parent, const std::string& name);

}  // namespace imp::learn
