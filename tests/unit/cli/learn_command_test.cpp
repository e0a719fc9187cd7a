// `imp learn` and `imp plot`, the real binary: a run killed with SIGKILL and resumed ends
// bit-identical to an uninterrupted one; SIGTERM writes a checkpoint and exits cleanly.
#include "imp_test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// Starts `imp args...` with stdout/stderr to `log`; returns the pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(IMP_CLI_PATH)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(IMP_CLI_PATH, argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The only run directory under `parent`.
fs::path run_dir_in(const fs::path& parent) {
  for (const auto& e : fs::directory_iterator(parent)) return e.path();
  return {};
}

std::size_t checkpointed_evaluations(const fs::path& run) {
  std::ifstream in(run / "checkpoint.json");
  if (!in) return 0;
  try {
    return nlohmann::json::parse(in).at("optimizer").at("evaluations").get<std::size_t>();
  } catch (...) {
    return 0;  // being replaced right now
  }
}

class LearnRun : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) / ("imp_learn_" + std::to_string(getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path run_to_end(const std::string& name) {
    const fs::path out = root_ / name;
    fs::create_directories(out);
    const pid_t pid = spawn({"learn", experiment_, "--out", out.string(), "--quiet"},
                            root_ / (name + ".log"));
    EXPECT_EQ(wait_exit(pid), 0) << read_file(root_ / (name + ".log"));
    return run_dir_in(out);
  }

  // Starts a run, waits until a checkpoint covers `at_least` evaluations, sends `signal`.
  fs::path run_and_signal(const std::string& name, int signal, std::size_t at_least,
                          int* exit_code) {
    const fs::path out = root_ / name;
    fs::create_directories(out);
    const pid_t pid = spawn({"learn", experiment_, "--out", out.string(), "--quiet",
                             "--checkpoint-interval", "0.05"},
                            root_ / (name + ".log"));
    fs::path run;
    for (int i = 0; i < 3000; ++i) {  // at most 30 s
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (run.empty() && fs::exists(out) && !fs::is_empty(out)) run = run_dir_in(out);
      if (!run.empty() && checkpointed_evaluations(run) >= at_least) break;
    }
    kill(pid, signal);
    *exit_code = wait_exit(pid);
    return run;
  }

  fs::path root_;
  std::string experiment_ = imp::test::asset_path("experiments/tiny-config1.json");
};

TEST_F(LearnRun, KilledWithSigkillAndResumedEndsBitIdentical) {
  const fs::path whole = run_to_end("whole");
  int code = 0;
  const fs::path killed = run_and_signal("killed", SIGKILL, 200, &code);
  EXPECT_EQ(code, 128 + SIGKILL);
  ASSERT_FALSE(killed.empty());
  const std::size_t at_kill = checkpointed_evaluations(killed);
  EXPECT_GE(at_kill, 200u);
  EXPECT_LT(at_kill, 1200u) << "the run finished before the kill: make the budget larger";

  const pid_t pid = spawn({"learn", "--resume", killed.string(), "--quiet"}, root_ / "resume.log");
  ASSERT_EQ(wait_exit(pid), 0) << read_file(root_ / "resume.log");

  const auto a = nlohmann::json::parse(read_file(whole / "best.json"));
  const auto b = nlohmann::json::parse(read_file(killed / "best.json"));
  EXPECT_EQ(a.at("weights"), b.at("weights"));
  EXPECT_EQ(a.at("value").get<double>(), b.at("value").get<double>());
  // Every evaluation, in order, to the last bit.
  EXPECT_EQ(read_file(whole / "evaluations.csv"), read_file(killed / "evaluations.csv"));
  const auto summary = nlohmann::json::parse(read_file(killed / "summary.json"));
  EXPECT_EQ(summary.at("status"), "completed");
  EXPECT_EQ(summary.at("evaluations"), 1200);
}

TEST_F(LearnRun, SigtermWritesACheckpointAndExitsCleanly) {
  int code = -1;
  const fs::path run = run_and_signal("term", SIGTERM, 100, &code);
  EXPECT_EQ(code, 0) << read_file(root_ / "term.log");
  const auto summary = nlohmann::json::parse(read_file(run / "summary.json"));
  EXPECT_EQ(summary.at("status"), "interrupted");
  EXPECT_GE(checkpointed_evaluations(run), 100u);
  EXPECT_NE(read_file(root_ / "term.log").find("imp learn --resume"), std::string::npos);
}

TEST_F(LearnRun, PlotWritesThePngs) {
  const fs::path out = root_ / "plot";
  fs::create_directories(out);
  pid_t pid = spawn({"learn", experiment_, "--out", out.string(), "--quiet", "--budget", "40"},
                    root_ / "plot-learn.log");
  ASSERT_EQ(wait_exit(pid), 0) << read_file(root_ / "plot-learn.log");
  const fs::path run = run_dir_in(out);
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "gnuplot is not installed (deploy/setup.sh installs gnuplot-nox)";
  }
  pid = spawn({"plot", run.string()}, root_ / "plot.log");
  ASSERT_EQ(wait_exit(pid), 0) << read_file(root_ / "plot.log");
  for (const char* png : {"learning_curve.png", "best_tracking.png", "best_energy.png"}) {
    const std::string bytes = read_file(run / png);
    ASSERT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
}

TEST_F(LearnRun, BadExperimentExitsWith2) {
  const fs::path bad = root_ / "bad.json";
  std::ofstream(bad) << R"({"name": "x", "scene": "nope.json", "trajectory": {}, "policy": {}})";
  const pid_t pid = spawn({"learn", bad.string()}, root_ / "bad.log");
  EXPECT_EQ(wait_exit(pid), 2);
  EXPECT_NE(read_file(root_ / "bad.log").find("nope.json: cannot open file"), std::string::npos)
      << read_file(root_ / "bad.log");
}

}  // namespace
