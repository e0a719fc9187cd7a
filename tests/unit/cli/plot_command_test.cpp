// `imp plot` on run directories whose paths hold quotes and shell syntax: gnuplot runs without
// a shell and every path is quoted for gnuplot, so the plots are written and nothing the path
// spells is executed (before: `std::system("gnuplot '" + path + "'")`, which failed on a quote
// and ran `$(...)` in the path).
#include "imp_test_support.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// Runs `imp args...` in `cwd` with stdout/stderr to `log`; returns its exit status.
int run_imp(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (::chdir(cwd.c_str()) != 0) _exit(126);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(IMP_CLI_PATH)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(IMP_CLI_PATH, argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

class PlotPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
      GTEST_SKIP() << "gnuplot is not installed (deploy/setup.sh installs gnuplot-nox)";
    }
    root_ = fs::path(::testing::TempDir()) / ("imp_plot_" + std::to_string(getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // A short run under root_/parent; returns its run directory.
  fs::path learn_into(const std::string& parent) {
    const fs::path out = root_ / parent;
    fs::create_directories(out);
    const std::string experiment =
        std::string(IMP_TEST_ASSETS) + "/experiments/tiny-config1.json";
    EXPECT_EQ(run_imp({"learn", experiment, "--out", out.string(), "--quiet", "--budget", "20"},
                      root_, root_ / "learn.log"),
              0)
        << read_file(root_ / "learn.log");
    for (const auto& e : fs::directory_iterator(out)) return e.path();
    return {};
  }

  void expect_pngs(const fs::path& run) {
    for (const char* png : {"learning_curve.png", "best_tracking.png", "best_energy.png"}) {
      const std::string bytes = read_file(run / png);
      ASSERT_GT(bytes.size(), 1000u) << png << " in " << run;
      EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
    }
  }

  fs::path root_;
};

TEST_F(PlotPaths, APathWithQuotesAndSpacesIsPlotted) {
  const fs::path run = learn_into("it's a \"run\" dir");
  ASSERT_FALSE(run.empty());
  ASSERT_EQ(run_imp({"plot", run.string()}, root_, root_ / "plot.log"), 0)
      << read_file(root_ / "plot.log");
  expect_pngs(run);
}

TEST_F(PlotPaths, ShellAndGnuplotSyntaxInThePathIsNotExecuted) {
  // A shell command substitution (old: reached /bin/sh) and a gnuplot statement break-out
  // (old: the path was pasted between single quotes into the script).
  const fs::path run = learn_into("x'$(touch SHELL_RAN)'; system('touch GNUPLOT_RAN'); '");
  ASSERT_FALSE(run.empty());
  const int rc = run_imp({"plot", run.string()}, root_, root_ / "plot.log");
  EXPECT_FALSE(fs::exists(root_ / "SHELL_RAN")) << "the shell ran a command from the path";
  EXPECT_FALSE(fs::exists(root_ / "GNUPLOT_RAN")) << "gnuplot ran a command from the path";
  ASSERT_EQ(rc, 0) << read_file(root_ / "plot.log");
  expect_pngs(run);
}

// gnuplot holds every point it draws: a run of 3 million evaluations took 52 s and 580 MB to
// plot. Past --max-points the learning curve draws every k-th evaluation, and says so.
TEST_F(PlotPaths, ALongRunsLearningCurveDrawsEveryKthEvaluationAndSaysSo) {
  const fs::path run = learn_into("long");
  ASSERT_FALSE(run.empty());
  ASSERT_EQ(run_imp({"plot", run.string(), "--max-points", "10"}, root_, root_ / "plot.log"), 0)
      << read_file(root_ / "plot.log");
  expect_pngs(run);
  const std::string script = read_file(run / "learning_curve.gp");
  // 20 evaluations, at most 10 drawn: every 2nd, in each of the curve's three series.
  std::size_t series = 0;
  for (std::size_t at = script.find(" every 2 using "); at != std::string::npos;
       at = script.find(" every 2 using ", at + 1)) {
    ++series;
  }
  EXPECT_EQ(series, 3u) << script;
  EXPECT_NE(script.find("every 2nd of 20 drawn"), std::string::npos) << script;
  EXPECT_NE(read_file(root_ / "plot.log").find("every 2nd"), std::string::npos)
      << read_file(root_ / "plot.log");
  // The default draws all of them.
  ASSERT_EQ(run_imp({"plot", run.string()}, root_, root_ / "plot.log"), 0);
  EXPECT_EQ(read_file(run / "learning_curve.gp").find(" every "), std::string::npos);
}

TEST_F(PlotPaths, AControlCharacterInThePathIsABadInputNotAScriptBreak) {
  const fs::path run = learn_into("new\nline");
  ASSERT_FALSE(run.empty());
  EXPECT_EQ(run_imp({"plot", run.string()}, root_, root_ / "plot.log"), 2)
      << read_file(root_ / "plot.log");
  EXPECT_NE(read_file(root_ / "plot.log").find("control character"), std::string::npos)
      << read_file(root_ / "plot.log");
}

}  // namespace
