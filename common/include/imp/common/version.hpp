#pragma once
// The project's version (CMake's project(VERSION)) and the build id: `git describe --always
// --dirty` of the source tree when it was built, "unknown" outside a git checkout. Both live in
// a tiny .cpp that CMake regenerates at every build but rewrites only when the id changed, so a
// new commit recompiles that one file and relinks, nothing more (common/version_id.cmake).

#include <string>

namespace imp {

/// "0.1.0".
const char* version();
/// "f057f67-dirty", "v0.1.0-3-gf057f67", or "unknown".
const char* build_id();
/// What every program prints for --version: "<program> 0.1.0 (build f057f67)".
std::string version_line(const std::string& program);

}  // namespace imp
