// URDF import (docs/urdf.md): the paper's arm and the OpenMANIPULATOR-X-like arm written as
// URDF give the shipped scenes' arms (within 1e-12, names and strings exactly), an episode of
// the imported scene equals the original's bit for bit (the real imp binary), and every part a
// scene cannot represent is refused with an error naming the link or joint.
#include "child_process.hpp"
#include "imp/cli/urdf_import.hpp"
#include "imp/common/json_config.hpp"
#include "imp/physics/scene_file.hpp"
#include "imp_test_support.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <string>

namespace fs = std::filesystem;
using imp::cli::arm_from_urdf;
using imp::cli::load_urdf_arm;
using imp::test::asset_path;
using imp::test::read_text;
using imp::test::run_child;
using imp::test::source_path;

namespace {

// Numbers within `tolerance` (relative, absolute near 0), everything else equal; the first
// difference is reported with its JSON path.
void expect_json_near(const nlohmann::json& got, const nlohmann::json& want, double tolerance,
                      const std::string& path = "$") {
  if (got.is_number() && want.is_number()) {
    const double a = got.get<double>();
    const double b = want.get<double>();
    EXPECT_LE(std::abs(a - b), tolerance * std::max(1.0, std::abs(b))) << path << ": " << a
                                                                       << " vs " << b;
    return;
  }
  ASSERT_EQ(got.type(), want.type()) << path << ": " << got.dump() << " vs " << want.dump();
  if (got.is_object()) {
    for (const auto& [key, value] : want.items()) {
      ASSERT_TRUE(got.contains(key)) << path << "." << key << " missing";
      expect_json_near(got.at(key), value, tolerance, path + "." + key);
    }
    EXPECT_EQ(got.size(), want.size()) << path << ": " << got.dump();
  } else if (got.is_array()) {
    ASSERT_EQ(got.size(), want.size()) << path;
    for (std::size_t i = 0; i < got.size(); ++i) {
      expect_json_near(got[i], want[i], tolerance, path + "[" + std::to_string(i) + "]");
    }
  } else {
    EXPECT_EQ(got, want) << path;
  }
}

// The arm of `scene_file` as scene_to_json writes it (defaults filled in).
nlohmann::json scene_arm(const imp::physics::Scene& scene) {
  return imp::physics::scene_to_json(scene).at("arms").at(0);
}

nlohmann::json imported_arm(const std::string& urdf, const imp::physics::Scene& template_scene) {
  imp::physics::Scene scene = template_scene;
  scene.arms[0] = load_urdf_arm(urdf, template_scene.arms[0]).arm;
  return scene_arm(scene);
}

// A minimal valid chain: pedestal P, one link A (length 2, mass 3, width 0.5), joint J;
// `joint_extra`/`link_extra` are inserted into the joint and the link, `tail` before </robot>.
std::string one_link(const std::string& joint_type = "revolute",
                     const std::string& inertial =
                         "<inertial><origin xyz=\"0 0 1\"/><mass value=\"3\"/>"
                         "<inertia ixx=\"1.0625\" ixy=\"0\" ixz=\"0\" iyy=\"1.0625\" iyz=\"0\" "
                         "izz=\"0.125\"/></inertial>",
                     const std::string& joint_extra = "", const std::string& tail = "",
                     const std::string& joint_origin = "0 0 1") {
  return "<robot name=\"r\"><link name=\"P\"/>"
         "<joint name=\"J\" type=\"" + joint_type + "\"><parent link=\"P\"/><child link=\"A\"/>"
         "<origin xyz=\"" + joint_origin + "\"/><axis xyz=\"0 1 0\"/>"
         "<limit lower=\"-1\" upper=\"1\" effort=\"5\" velocity=\"2\"/>" + joint_extra +
         "</joint><link name=\"A\">" + inertial + "</link>" + tail + "</robot>";
}

std::string error_of(const std::string& xml) {
  try {
    arm_from_urdf(xml, "t.urdf", imp::physics::paper_arm());
  } catch (const imp::config::ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST(UrdfImport, PaperArmGivesPaperConfig1sArm) {
  const imp::physics::Scene original = imp::physics::load_scene(
      source_path("deploy/scenes/paper-config1.json"));
  expect_json_near(imported_arm(asset_path("urdf/paper-arm.urdf"), original), scene_arm(original),
                   1e-12);
}

TEST(UrdfImport, OpenManipulatorXLikeUrdfGivesTheRealArmScenesArm) {
  const imp::physics::Scene original = imp::physics::load_scene(
      source_path("deploy/scenes/openmanipulator-x.json"));
  const auto imported = load_urdf_arm(asset_path("urdf/openmanipulator-x.urdf"), original.arms[0]);
  expect_json_near(imported_arm(asset_path("urdf/openmanipulator-x.urdf"), original),
                   scene_arm(original), 1e-12);
  // The world link's fixed joint is folded into the pedestal; the end-effector frame ignored.
  ASSERT_EQ(imported.notes.size(), 1u);
  EXPECT_NE(imported.notes[0].find("end_effector_joint"), std::string::npos) << imported.notes[0];
}

TEST(UrdfImport, GainsComeFromTheTemplateOnlyWhenItsJointsMatch) {
  // A one-joint URDF against the paper's three-joint arm: passive torque PID, noted.
  const auto one = arm_from_urdf(one_link(), "t.urdf", imp::physics::paper_arm());
  ASSERT_EQ(one.arm.joints.size(), 1u);
  EXPECT_EQ(one.arm.joints[0].actuation.kp, 0.0);
  EXPECT_EQ(one.arm.joints[0].actuation.kd, 0.0);
  EXPECT_EQ(one.arm.joints[0].actuation.torque_limit, 5.0);
  EXPECT_EQ(one.arm.joints[0].actuation.velocity_limit, 2.0);
  EXPECT_EQ(one.arm.links[0].length, 2.0);
  EXPECT_EQ(one.arm.links[0].mass, 3.0);
  EXPECT_NEAR(one.arm.links[0].width, 0.5, 1e-12);  // from izz = m w^2 / 6, no geometry
  EXPECT_EQ(one.arm.base_height, 1.0);
  ASSERT_EQ(one.notes.size(), 1u);
  EXPECT_NE(one.notes[0].find("kp = ki = kd = 0"), std::string::npos) << one.notes[0];
}

TEST(UrdfImport, CylinderIsTheSquareBoxWithItsInertia) {
  // A cylinder of radius r and a square box of width r sqrt(3) have the same inertia tensor.
  const double r = 0.1;
  const double m = 2.0;
  const double length = 1.0;
  const double izz = m * r * r / 2;
  const double ixx = m * (3 * r * r + length * length) / 12;
  char inertial[512];
  std::snprintf(inertial, sizeof inertial,
                "<inertial><origin xyz=\"0 0 0.5\"/><mass value=\"2\"/><inertia ixx=\"%.17g\" "
                "ixy=\"0\" ixz=\"0\" iyy=\"%.17g\" iyz=\"0\" izz=\"%.17g\"/></inertial>"
                "<collision><geometry><cylinder radius=\"0.1\" length=\"1\"/></geometry>"
                "</collision>",
                ixx, ixx, izz);
  const auto arm = arm_from_urdf(one_link("revolute", inertial), "t.urdf", imp::physics::paper_arm());
  EXPECT_NEAR(arm.arm.links[0].width, r * std::sqrt(3.0), 1e-12);
  const double w = arm.arm.links[0].width;
  EXPECT_NEAR(m * (w * w + length * length) / 12, ixx, 1e-12);
  EXPECT_NEAR(m * w * w / 6, izz, 1e-12);
}

// An ifstream on a FIFO blocked `imp scene-from-urdf` for ever; a device was read to 16 MiB.
TEST(UrdfImport, OnlyARegularFileIsRead) {
  const auto template_scene =
      imp::physics::load_scene(source_path("deploy/scenes/paper-config1.json"));
  const imp::test::TrapFifo fifo(
      (std::filesystem::temp_directory_path() / ("imp-urdf-fifo-" + std::to_string(::getpid())))
          .string());
  ASSERT_TRUE(fifo.made());
  for (const std::string& path : {fifo.path(), std::string("/dev/zero")}) {
    try {
      load_urdf_arm(path, template_scene.arms[0]);
      ADD_FAILURE() << path << " accepted";
    } catch (const imp::config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": not a regular file"), std::string::npos)
          << e.what();
    }
  }
}

TEST(UrdfImport, WhatASceneCannotRepresentIsAnErrorNamingIt) {
  struct Case {
    std::string name, xml, expected;
  };
  const std::string inertial_ok =
      "<inertial><origin xyz=\"0 0 1\"/><mass value=\"3\"/><inertia ixx=\"1.0625\" ixy=\"0\" "
      "ixz=\"0\" iyy=\"1.0625\" iyz=\"0\" izz=\"0.125\"/></inertial>";
  const std::vector<Case> cases = {
      {"prismatic", one_link("prismatic"), "joint 'J': prismatic"},
      {"continuous", one_link("continuous"), "joint 'J': continuous"},
      {"missing inertial", one_link("revolute", ""), "link 'A': no <inertial>"},
      {"not a uniform box",
       one_link("revolute",
                "<inertial><origin xyz=\"0 0 1\"/><mass value=\"3\"/><inertia ixx=\"2\" ixy=\"0\" "
                "ixz=\"0\" iyy=\"2\" iyz=\"0\" izz=\"0.125\"/></inertial>"),
       "link 'A': inertia (ixx, iyy, izz)"},
      {"inertia products",
       one_link("revolute",
                "<inertial><origin xyz=\"0 0 1\"/><mass value=\"3\"/><inertia ixx=\"1.0625\" "
                "ixy=\"0.1\" ixz=\"0\" iyy=\"1.0625\" iyz=\"0\" izz=\"0.125\"/></inertial>"),
       "link 'A': inertia products"},
      {"centre of mass off the middle",
       one_link("revolute",
                "<inertial><origin xyz=\"0.1 0 1\"/><mass value=\"3\"/><inertia ixx=\"1.0625\" "
                "ixy=\"0\" ixz=\"0\" iyy=\"1.0625\" iyz=\"0\" izz=\"0.125\"/></inertial>"),
       "link 'A': centre of mass"},
      {"branch",
       one_link("revolute", inertial_ok, "",
                "<joint name=\"K1\" type=\"revolute\"><parent link=\"A\"/><child link=\"B\"/>"
                "<origin xyz=\"0 0 2\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
                "velocity=\"1\"/></joint><link name=\"B\">" + inertial_ok + "</link>"
                "<joint name=\"K2\" type=\"revolute\"><parent link=\"A\"/><child link=\"C\"/>"
                "<origin xyz=\"0 0 2\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
                "velocity=\"1\"/></joint><link name=\"C\">" + inertial_ok + "</link>"),
       "link 'A': branches into the joints 'K1', 'K2'"},
      {"joint off the link's axis",
       one_link("revolute", inertial_ok, "",
                "<joint name=\"K\" type=\"revolute\"><parent link=\"A\"/><child link=\"B\"/>"
                "<origin xyz=\"0.3 0 2\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
                "velocity=\"1\"/></joint><link name=\"B\">" + inertial_ok + "</link>"),
       "joint 'K': origin (0.29999999999999999, 0, 2) is off the z axis of 'A'"},
      {"fixed joint to a mass after the tip",
       one_link("revolute", inertial_ok, "",
                "<joint name=\"F\" type=\"fixed\"><parent link=\"A\"/><child link=\"B\"/>"
                "</joint><link name=\"B\">" + inertial_ok + "</link>"),
       "joint 'F': a fixed joint to link 'B', which has mass"},
      {"friction", one_link("revolute", inertial_ok, "<dynamics damping=\"0.1\" friction=\"0.5\"/>"),
       "joint 'J': <dynamics friction=\"0.5\">"},
      {"mimic", one_link("revolute", inertial_ok, "<mimic joint=\"J\"/>"), "joint 'J': mimics 'J'"},
      {"limits wider than pi",
       "<robot name=\"r\"><link name=\"P\"/><joint name=\"J\" type=\"revolute\"><parent "
       "link=\"P\"/><child link=\"A\"/><origin xyz=\"0 0 1\"/><limit lower=\"-4\" upper=\"1\" "
       "effort=\"5\" velocity=\"2\"/></joint><link name=\"A\">" + inertial_ok + "</link></robot>",
       "joint 'J': limits [-4, 1]"},
      {"rolled first joint", one_link("revolute", inertial_ok, "", "", "0 0 1\" rpy=\"0.5 0 0"),
       "joint 'J': origin rpy 0.5"},
      {"no joint", "<robot name=\"r\"><link name=\"P\"/></robot>", "no revolute joint"},
      {"not XML", "<robot name=\"r\"><link", "t.urdf: not a URDF document urdfdom can read"},
  };
  for (const Case& c : cases) {
    const std::string what = error_of(c.xml);
    EXPECT_EQ(what.rfind("t.urdf: ", 0), 0u) << c.name << ": " << what;
    EXPECT_NE(what.find(c.expected), std::string::npos) << c.name << ": " << what;
  }
}

TEST(UrdfImport, EpisodeOfTheImportedSceneEqualsTheOriginalBitForBit) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("imp_urdf_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  struct Pair {
    std::string urdf, scene, trajectory;
  };
  // The real-arm scene has no shipped trajectory: a small lemniscate at its tip (test asset).
  for (const Pair& p :
       {Pair{"paper-arm.urdf", "paper-config1.json",
             source_path("deploy/trajectories/paper-config1.json")},
        Pair{"openmanipulator-x.urdf", "openmanipulator-x.json",
             asset_path("urdf/openmanipulator-x-trajectory.json")}}) {
    const std::string scene = source_path("deploy/scenes/" + p.scene);
    const std::string imported = (dir / ("imported-" + p.scene)).string();
    ASSERT_EQ(run_child(IMP_CLI_PATH,
                        {"scene-from-urdf", asset_path("urdf/" + p.urdf), "--template", scene,
                         "--out", imported},
                        (dir / "import.log").string()),
              0)
        << read_text((dir / "import.log").string());
    const std::vector<std::string> run{"episode", "--seed", "3", "--trajectory", p.trajectory};
    const auto episode = [&](const std::string& scene_file, const std::string& tag) {
      std::vector<std::string> args = run;
      args.insert(args.end(), {"--scene", scene_file, "--csv", (dir / (tag + ".csv")).string()});
      EXPECT_EQ(run_child(IMP_CLI_PATH, args, (dir / (tag + ".json")).string()), 0)
          << read_text((dir / (tag + ".json")).string());
      return read_text((dir / (tag + ".csv")).string());
    };
    const std::string original_csv = episode(scene, "original");
    const std::string imported_csv = episode(imported, "imported");
    ASSERT_GT(original_csv.size(), 1000u) << p.scene;
    EXPECT_TRUE(original_csv == imported_csv) << p.urdf << ": the per-step records differ";
    EXPECT_EQ(read_text((dir / "original.json").string()),
              read_text((dir / "imported.json").string()))
        << p.urdf;
  }
  // A URDF the scene cannot represent: exit 2, the message names the file.
  const std::string bad = (dir / "bad.urdf").string();
  std::ofstream(bad) << one_link("prismatic");
  EXPECT_EQ(run_child(IMP_CLI_PATH, {"scene-from-urdf", bad}, (dir / "bad.log").string()), 2);
  EXPECT_NE(read_text((dir / "bad.log").string()).find(bad + ": joint 'J': prismatic"),
            std::string::npos)
      << read_text((dir / "bad.log").string());
  fs::remove_all(dir);
}
