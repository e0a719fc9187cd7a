#pragma once
// imp-physics --role live (src/live_role.cpp): the DDS glue of the live role.

namespace imp::physics {

/// True when the command line asks for the live role (--role live).
bool is_live_role(int argc, char** argv);
/// Runs the live role; returns the exit code (0 ok, 2 bad usage/config, 1 runtime failure).
int run_live_role(int argc, char** argv);

}  // namespace imp::physics
