#pragma once
// Scene files (JSON): every key optional, defaults are the paper's arm (default_scene()).
// The schema, with units and ranges, is in docs/scene-file.md. Unknown keys are errors.

#include "imp/common/json_config.hpp"
#include "imp/physics/scene.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace imp::physics {

/// Validates and reads a scene. Errors: config::ConfigError naming file, JSON path, expectation.
Scene parse_scene(const config::Node& node);
Scene load_scene(const std::string& path);
/// The scene as JSON in the file format (parse_scene(scene_to_json(s)) == s).
nlohmann::json scene_to_json(const Scene& scene);

}  // namespace imp::physics
