#include "imp/cli/urdf_command.hpp"

#include "imp/cli/urdf_import.hpp"
#include "imp/common/regular_file_option.hpp"
#include "imp/common/json_config.hpp"
#include "imp/physics/scene_file.hpp"

#include <fstream>
#include <iostream>

namespace imp::cli {

CLI::App* add_urdf_command(CLI::App& app, UrdfArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "scene-from-urdf",
      "Write a scene whose arm is a URDF's serial chain of revolute joints (docs/urdf.md)");
  cmd->add_option("urdf", a.urdf_file, "The arm's URDF file")
      ->required()
      ->check(files::kRegularFile);
  cmd->add_option("--template", a.template_file,
                  "Scene giving what a URDF does not say: timing, gravity, partner, the arm's "
                  "role, gains and initial angles (default: the paper's scene, no partner)")
      ->check(files::kRegularFile);
  cmd->add_option("--arm", a.arm, "Name of the template's arm to replace (default: its learner)");
  cmd->add_option("--name", a.name, "The scene's name (default: the template's)");
  cmd->add_option("--out", a.out_file, "Write the scene here (default: stdout)");
  return cmd;
}

int run_urdf_command(const UrdfArgs& a) {
  nlohmann::json doc;
  try {
    physics::Scene scene =
        a.template_file.empty() ? physics::default_scene() : physics::load_scene(a.template_file);
    std::size_t index = scene.learner_index();
    if (!a.arm.empty()) {
      index = scene.arms.size();
      for (std::size_t i = 0; i < scene.arms.size(); ++i) {
        if (scene.arms[i].name == a.arm) index = i;
      }
      if (index == scene.arms.size()) {
        throw config::ConfigError("--arm: the template has no arm named '" + a.arm + "'");
      }
    }
    const UrdfImport imported = load_urdf_arm(a.urdf_file, scene.arms[index]);
    for (const std::string& note : imported.notes) {
      std::cerr << "imp scene-from-urdf: note: " << note << "\n";
    }
    scene.arms[index] = imported.arm;
    if (!a.name.empty()) scene.name = a.name;
    doc = physics::scene_to_json(scene);
    // Through the scene parser, so that the file written is one load_scene accepts (names
    // unique, initial angles inside the limits, ...).
    physics::parse_scene(config::Node(doc, a.urdf_file + " as a scene"));
  } catch (const config::ConfigError& e) {
    std::cerr << "imp scene-from-urdf: " << e.what() << "\n";
    return 2;
  }
  const std::string text = doc.dump(2) + "\n";
  if (a.out_file.empty()) {
    std::cout << text;
    return 0;
  }
  std::ofstream out(a.out_file, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::cerr << "imp scene-from-urdf: cannot write " << a.out_file << "\n";
    return 1;
  }
  return 0;
}

}  // namespace imp::cli
