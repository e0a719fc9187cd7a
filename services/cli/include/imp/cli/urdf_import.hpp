#pragma once
// A URDF arm description as the project's scene arm (docs/urdf.md). The scene represents a
// serial chain of uniform square boxes along their z axes joined by revolute joints; the URDF
// must say exactly that, and whatever else it says is refused with an error naming the link or
// joint and what the scene would need, never approximated silently:
//   - the root link (and links joined to it by fixed joints without rotation) is the static
//     pedestal: the first revolute joint's origin is the base position (x, y), the pedestal
//     height (z) and the base yaw (rpy = 0 0 yaw);
//   - every other joint is revolute, with a <limit> inside [-pi, pi], effort > 0 (the servo's
//     torque limit) and velocity > 0 (the velocity motor's bound); its origin in the parent link
//     is (0, 0, parent length) without rotation (links point along z); <dynamics damping> is the
//     joint's viscous damping (friction must be 0; mimic joints are refused);
//   - every moving link has an <inertial>: mass > 0, centre of mass at (0, 0, length / 2), and
//     the inertia of a uniform box of width w and that length (ixx = iyy = m (w^2 + L^2) / 12,
//     izz = m w^2 / 6, no products); w is the <box> geometry's x = y size (or sqrt(3) times a
//     <cylinder>'s radius, which has the same inertia) when it agrees with the inertia, else
//     the width the inertia gives;
//   - the chain does not branch; after the last moving link only fixed joints to links without
//     inertial (end-effector frames) may follow, and they are ignored;
//   - the last link's length is twice its centre of mass height.
// What the URDF cannot say (gains, initial angles, the arm's role) comes from a template arm.

#include "imp/physics/scene.hpp"

#include <string>
#include <vector>

namespace imp::cli {

struct UrdfImport {
  physics::ArmSpec arm;
  std::vector<std::string> notes;  ///< what was ignored (frames, visuals), for the user
};

/// The arm that the URDF document `xml` describes. `origin` names it in errors (the file);
/// `template_arm` gives the name is not taken from it (the robot's name is), but its role,
/// targets and, joint by joint when the counts agree, the actuation (mode and gains) and the
/// initial angles; the torque and velocity limits always come from the URDF. Throws
/// config::ConfigError "<origin>: <link or joint>: <what is wrong>, <what the scene needs>".
UrdfImport arm_from_urdf(const std::string& xml, const std::string& origin,
                         const physics::ArmSpec& template_arm);

/// The same for a file (at most 16 MiB).
UrdfImport load_urdf_arm(const std::string& path, const physics::ArmSpec& template_arm);

}  // namespace imp::cli
