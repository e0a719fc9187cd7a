// `imp episode --plot FILE.png`: the real binary writes a valid PNG (signature, IHDR, the size
// the script asks for) through gnuplot, also on a path with a quote; the script draws the
// columns the CSV header names (targets, angles, energies), with every step of the record.
#include "../../../services/cli/src/episode_plot.hpp"
#include "child_process.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp_test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;
using imp::test::read_text;
using imp::test::run_child;
using imp::test::source_path;

namespace {

std::uint32_t big_endian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

}  // namespace

TEST(EpisodePlot, WritesAValidPngOfTheEpisode) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "gnuplot is not installed (deploy/setup.sh installs gnuplot-nox)";
  }
  const fs::path dir = fs::path(::testing::TempDir()) / ("imp_episode_plot_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "it's here");
  const std::string png = (dir / "it's here" / "episode.png").string();
  const std::string log = (dir / "episode.log").string();
  ASSERT_EQ(run_child(IMP_CLI_PATH,
                      {"episode", "--scene", source_path("deploy/scenes/paper-config1.json"),
                       "--trajectory", source_path("deploy/trajectories/paper-config1.json"),
                       "--seed", "1", "--plot", png},
                      log),
            0)
      << read_text(log);
  const std::string bytes = read_text(png);
  ASSERT_GT(bytes.size(), 33u) << png;
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(big_endian(bytes, 16), 900u);             // width
  EXPECT_EQ(big_endian(bytes, 20), 220u * 4 + 60);    // 3 joint panels and the energy panel
  EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND");
  // The summary is still printed.
  EXPECT_NE(read_text(log).find("\"status\": \"ok\""), std::string::npos) << read_text(log);

  // A directory that does not exist: gnuplot cannot write, exit 1 with a message.
  const std::string missing = (dir / "no" / "such" / "dir.png").string();
  EXPECT_EQ(run_child(IMP_CLI_PATH, {"episode", "--plot", missing}, log), 1);
  EXPECT_NE(read_text(log).find("--plot: gnuplot failed to write " + missing), std::string::npos)
      << read_text(log);
  fs::remove_all(dir);
}

TEST(EpisodePlot, ScriptDrawsTheColumnsTheHeaderNames) {
  imp::physics::EpisodeRecord record;
  record.joint_names = {"arm.J0", "arm.J1"};
  for (int i = 0; i < 5; ++i) {
    imp::physics::StepRecord r;
    r.time = 0.1 * (i + 1);
    r.q_target = {0.1 * i, 0.2 * i};
    r.q = {0.09 * i, 0.19 * i};
    r.qd = {1, 2};
    r.torque = {3, 4};
    r.spring_energy = i;
    r.joint_spring_energy = 2 * i;
    r.energy_transferred = 3 * i;
    record.steps.push_back(r);
  }
  std::ostringstream csv;
  imp::physics::write_record_csv(csv, record);
  const std::string header = csv.str().substr(0, csv.str().find('\n'));
  const std::string script = imp::cli::episode_plot_script(record, "x.png", "t");

  // Every step is in the datablock, exactly as the CSV writes it.
  const std::string rows = csv.str().substr(header.size() + 1);
  EXPECT_NE(script.find("$episode << EOD\n" + rows + "EOD\n"), std::string::npos) << script;

  // The columns plotted are the header's: target and actual per joint, the three energies.
  std::smatch m;
  std::vector<std::size_t> used;
  std::string rest = script;
  while (std::regex_search(rest, m, std::regex("using 1:([0-9]+)"))) {
    used.push_back(std::stoul(m[1].str()));
    rest = m.suffix();
  }
  // The header's first column whose name starts with `prefix` (a unit suffix may follow).
  const auto col = [&](const std::string& prefix) {
    std::stringstream s(header);
    std::string field;
    for (std::size_t k = 1; std::getline(s, field, ','); ++k) {
      if (field.rfind(prefix, 0) == 0) return k;
    }
    return std::size_t{0};
  };
  const std::vector<std::size_t> expected{
      col("q_target.arm.J0"), col("q.arm.J0"), col("q_target.arm.J1"), col("q.arm.J1"),
      col("spring_energy"),   col("joint_spring_energy"), col("energy_transferred")};
  EXPECT_EQ(used, expected) << header << "\n" << script;
  for (std::size_t c : expected) EXPECT_GT(c, 0u) << header;
  EXPECT_EQ(col("time"), 1u) << header;

  // A control character in the output path cannot be written in a gnuplot literal.
  EXPECT_THROW(imp::cli::episode_plot_script(record, "a\nb.png", "t"), std::invalid_argument);
}
