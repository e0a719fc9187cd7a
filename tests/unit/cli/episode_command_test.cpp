// `imp episode`, the real binary: output, exit codes and messages.
#include "imp_test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>

namespace {

struct CommandResult {
  int code = -1;
  std::string out;  // stdout and stderr together
};

CommandResult imp(const std::string& args, bool merge_stderr = true) {
  const std::string cmd = std::string(IMP_CLI_PATH) + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string config(int n, const char* kind) {
  return imp::test::source_path(std::string("deploy/") + kind + "/paper-config" +
                                std::to_string(n) + ".json");
}

TEST(ImpEpisode, PrintsTheSummaryAsJson) {
  const CommandResult r = imp("episode --scene " + config(1, "scenes") + " --trajectory " +
                        config(1, "trajectories"),
                    false);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_EQ(j.at("steps_completed"), 360);
  EXPECT_EQ(j.at("scene"), "paper-config1");
  EXPECT_GT(j.at("mean_elastic_energy").get<double>(), 0.0);
  EXPECT_EQ(j.at("tracking_rmse").size(), 3u);
}

TEST(ImpEpisode, SameInputsGiveTheSameOutputAndCsv) {
  const std::string csv1 = ::testing::TempDir() + "imp_episode_1.csv";
  const std::string csv2 = ::testing::TempDir() + "imp_episode_2.csv";
  const std::string args =
      "episode --scene " + config(3, "scenes") + " --trajectory " + config(3, "trajectories");
  const CommandResult a = imp(args + " --csv " + csv1, false);
  const CommandResult b = imp(args + " --csv " + csv2, false);
  ASSERT_EQ(a.code, 0) << a.out;
  EXPECT_EQ(a.out, b.out);
  std::ifstream f1(csv1), f2(csv2);
  const std::string t1((std::istreambuf_iterator<char>(f1)), {});
  const std::string t2((std::istreambuf_iterator<char>(f2)), {});
  EXPECT_EQ(t1, t2);
  EXPECT_EQ(std::count(t1.begin(), t1.end(), '\n'), 361);  // header + 360 steps
  EXPECT_EQ(t1.rfind("time_s,q_target.teacher.J0_rad,", 0), 0u);  // units end the names
}

TEST(ImpEpisode, ImpedanceFlagsChangeTheResult) {
  const std::string base =
      "episode --scene " + config(1, "scenes") + " --trajectory " + config(1, "trajectories");
  const CommandResult stiff = imp(base, false);
  const CommandResult soft = imp(base + " --kp 2000,700,300 --ki 0,0,0", false);
  ASSERT_EQ(soft.code, 0) << soft.out;
  const auto a = nlohmann::json::parse(stiff.out);
  const auto b = nlohmann::json::parse(soft.out);
  EXPECT_GT(b["tracking_rmse"][0].get<double>(), a["tracking_rmse"][0].get<double>());
}

TEST(ImpEpisode, SeedChangesTheTrajectory) {
  const std::string base =
      "episode --scene " + config(1, "scenes") + " --trajectory " + config(1, "trajectories");
  EXPECT_NE(imp(base + " --seed 5", false).out, imp(base + " --seed 6", false).out);
}

TEST(ImpEpisode, BadInputExitsWith2AndSaysWhy) {
  const std::string bad_scene = imp::test::asset_path("scenes/bad-unknown-key.json");
  CommandResult r = imp("episode --scene " + bad_scene);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(bad_scene + ": $.gravty: unknown key"), std::string::npos) << r.out;

  r = imp("episode --scene " + config(1, "scenes") + " --trajectory " + config(1, "trajectories") +
          " --kp 1,2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--kp: expected 3 comma-separated values"), std::string::npos) << r.out;

  // The configuration-1 scene needs a partner path that the default trajectory lacks.
  r = imp("episode --scene " + config(1, "scenes"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("needs a trajectory with a partner path"), std::string::npos) << r.out;

  r = imp("episode --no-such-flag");
  EXPECT_EQ(r.code, 2);
  r = imp("episode --scene /nonexistent.json");
  EXPECT_EQ(r.code, 2);
}

TEST(ImpEpisode, HelpDescribesTheOptions) {
  const CommandResult r = imp("episode --help");
  EXPECT_EQ(r.code, 0);
  for (const char* opt : {"--scene", "--trajectory", "--impedance", "--kp", "--csv", "--seed"}) {
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
  }
}

}  // namespace
