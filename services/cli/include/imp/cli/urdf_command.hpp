#pragma once
// `imp scene-from-urdf ARM.urdf`: a scene file whose arm is the URDF's (docs/urdf.md), the rest
// (timing, gravity, partner, gains) from a template scene.

#include <CLI/CLI.hpp>

#include <string>

namespace imp::cli {

struct UrdfArgs {
  std::string urdf_file;
  std::string template_file;  ///< empty: the paper's scene (default_scene())
  std::string arm;            ///< the template arm replaced; empty: its learner
  std::string name;           ///< the scene's name; empty: the template's
  std::string out_file;       ///< empty: stdout
};

CLI::App* add_urdf_command(CLI::App& app, UrdfArgs& args);
/// Exit codes: 0 written, 1 the output cannot be written, 2 bad input (the URDF cannot be
/// represented, a bad template; the message names the file and the link or joint).
int run_urdf_command(const UrdfArgs& args);

}  // namespace imp::cli
