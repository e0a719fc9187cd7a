// Hostile file inputs through the real `imp` binary (issue 10 item 5): each case crashed,
// hung, ran without end or exited 0/1 with a bare library message before. Now: exit 2 (bad
// input) or 3 (a run with no valid evaluation) with a message naming the file and the field.
#include "imp_test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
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

struct ImpRun {
  int code = -1;
  std::string out;  // stdout and stderr together
};

// Runs `imp args...`; killed after 60 s (a hang fails the test instead of blocking it).
ImpRun run_imp(const std::vector<std::string>& args, const fs::path& log) {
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
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return {-2, "killed after 60 s: " + read_file(log)};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), read_file(log)};
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class InputLimits : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) / ("imp_limits_" + std::to_string(getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = root_ / name;
    std::ofstream(p) << text;
    return p;
  }
  ImpRun imp(const std::vector<std::string>& args) { return run_imp(args, root_ / "imp.log"); }

  // The tiny experiment of the test assets with `edit` applied, written as root_/name.
  fs::path experiment(const std::string& name, const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(
        read_file(std::string(IMP_TEST_ASSETS) + "/experiments/tiny-config1.json"));
    const std::string deploy = std::string(IMP_SOURCE_DIR) + "/deploy";
    j["scene"] = deploy + "/scenes/paper-config1.json";
    j["trajectory"] = deploy + "/trajectories/paper-config1.json";
    edit(j);
    return write(name, j.dump(2));
  }
  std::size_t entries(const fs::path& dir) {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
    return n;
  }

  fs::path root_;
};

TEST_F(InputLimits, NumberOutOfDoubleRangeIsAnErrorNamingFileAndField) {
  const fs::path scene = write("huge.json", R"({"timing": {"control_period": 1e309}})");
  const ImpRun r = imp({"episode", "--scene", scene.string()});
  EXPECT_EQ(r.code, 2) << r.out;  // was SIGABRT (uncaught out_of_range)
  EXPECT_TRUE(contains(r.out, scene.string() + ": $.timing.control_period: number overflow"))
      << r.out;
}

TEST_F(InputLimits, DeepNestingIsAnError) {
  const std::string deep = "{\"scene\": " + std::string(200000, '[') + std::string(200000, ']') + "}";
  const fs::path file = write("deep.json", deep);
  const ImpRun r = imp({"learn", file.string(), "--out", root_.string()});
  EXPECT_EQ(r.code, 2) << r.out.substr(0, 400);  // was SIGSEGV (stack overflow)
  EXPECT_TRUE(contains(r.out, "nested deeper than 64 levels")) << r.out.substr(0, 400);
}

TEST_F(InputLimits, FifoAndDeviceRefusedWithoutHanging) {
  const fs::path fifo = root_ / "scene.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ImpRun r = imp({"episode", "--scene", fifo.string()});
  EXPECT_EQ(r.code, 2) << r.out;  // was a hang (no writer ever comes)
  EXPECT_TRUE(contains(r.out, "not a regular file (a FIFO)")) << r.out;
  r = imp({"learn", "/dev/zero"});
  EXPECT_EQ(r.code, 2) << r.out;  // was reading without end
  EXPECT_TRUE(contains(r.out, "not a regular file (a character device)")) << r.out;
  r = imp({"log-read", "/dev/zero"});
  EXPECT_EQ(r.code, 2) << r.out;
}

TEST_F(InputLimits, EpisodeCostIsBounded) {
  // timing.steps 1e8 was inside the documented range and allocated until bad_alloc.
  ImpRun r = imp({"episode", "--scene", write("long.json", R"({"timing": {"steps": 100000000}})").string()});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "$.timing.steps: expected an integer in [0, 1000000]")) << r.out;
  r = imp({"episode", "--scene",
           write("product.json", R"({"timing": {"steps": 100000, "substeps": 1000}})").string()});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "$.timing: steps x substeps = 100000000 physics steps, at most "
                              "20000000 per episode"))
      << r.out;
}

TEST_F(InputLimits, GainsHaveAnUpperBound) {
  // kp 1e308 gave status ok, exit 0 and NaN energies.
  ImpRun r = imp({"episode", "--kp", "1e308,1e308,1e308"});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "kp of joint 0 must be in [0, 1e9], got 1e+308")) << r.out;
  r = imp({"episode", "--impedance", write("imp.json", R"({"kp": [1, 2, 1e12]})").string()});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "$.kp[2]: expected a value in [0, 1e9]")) << r.out;
  r = imp({"learn", experiment("range.json", [](nlohmann::json& j) {
                      j["policy"]["outputs"][1]["range"] = {20, 1e308};
                    }).string(),
           "--out", root_.string()});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "$.policy.outputs[1].range: expected [lower, upper] with 0 <= lower "
                              "< upper <= 1e9"))
      << r.out;
}

TEST_F(InputLimits, DuplicateKeysAndNulKeysRejected) {
  ImpRun r = imp({"episode", "--scene",
               write("dup.json", R"({"timing": {"steps": 10, "steps": 20}})").string()});
  EXPECT_EQ(r.code, 2) << r.out;  // was: the last one silently won
  EXPECT_TRUE(contains(r.out, "$.timing.steps: duplicate key 'steps'")) << r.out;
  r = imp({"episode", "--scene", write("nul.json", R"({"na\u0000me": "x"})").string()});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "a key holds a NUL character")) << r.out;
}

TEST_F(InputLimits, OverridesGoThroughTheFileRanges) {
  const fs::path e = experiment("ok.json", [](nlohmann::json&) {});
  ImpRun r = imp({"learn", e.string(), "--out", root_.string(), "--budget", "1000000000"});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "--budget: expected an integer in [1, 100000000]")) << r.out;
  r = imp({"learn", e.string(), "--out", root_.string(), "--seed", "18446744073709551615"});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "--seed: expected an integer in [0, 9007199254740992]")) << r.out;
  EXPECT_EQ(entries(root_), 2u);  // ok.json and imp.log: no run directory
}

TEST_F(InputLimits, BadOptimizerParametersExit2AndLeaveNoRunDirectory) {
  const fs::path out = root_ / "runs";
  fs::create_directories(out);
  const fs::path e = experiment("badopt.json", [](nlohmann::json& j) {
    j["optimizer"]["parameters"] = {{"initial_step", -5}};
  });
  const ImpRun r = imp({"learn", e.string(), "--out", out.string()});
  EXPECT_EQ(r.code, 2) << r.out;  // was 1, with a run directory left behind
  EXPECT_TRUE(contains(r.out, "badopt.json: $.optimizer: dhc: parameter 'initial_step'")) << r.out;
  EXPECT_EQ(entries(out), 0u);
}

TEST_F(InputLimits, RunWithNoValidEpisodeStopsEarlyAndSaysSo) {
  // A control period of 0.5 s with one physics step and kp near 1e9: every episode diverges.
  const fs::path out = root_ / "runs";
  fs::create_directories(out);
  const fs::path e = experiment("diverge.json", [&](nlohmann::json& j) {
    j["scene"] = nlohmann::json::parse(read_file(j["scene"].get<std::string>()));
    j["scene"]["timing"] = {{"control_period", 0.5}, {"substeps", 1}, {"steps", 20}};
    j["policy"]["outputs"][0]["range"] = {5e8, 1e9};
    j["budget"] = 1000;
  });
  const ImpRun r = imp({"learn", e.string(), "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.code, 3) << r.out;  // was: exit 0, "completed", best null, no warning
  EXPECT_TRUE(contains(r.out, "warning: completed with no valid evaluation")) << r.out;
  fs::path run;
  for (const auto& d : fs::directory_iterator(out)) run = d.path();
  const auto summary = nlohmann::json::parse(read_file(run / "summary.json"));
  EXPECT_EQ(summary.at("status"), "no_valid_evaluation");
  EXPECT_EQ(summary.at("stopped_early"), true);
  EXPECT_TRUE(summary.at("best").is_null());
  EXPECT_LT(summary.at("evaluations").get<std::size_t>(), 1000u);
}

class ResumeCheckpoint : public InputLimits {
 protected:
  // A finished short run whose checkpoint the test then corrupts.
  void SetUp() override {
    InputLimits::SetUp();
    const fs::path out = root_ / "runs";
    fs::create_directories(out);
    const fs::path e = experiment("short.json", [](nlohmann::json& j) { j["budget"] = 30; });
    // An interrupted-looking run: the checkpoint of a finished one, its summary removed.
    const ImpRun r = imp({"learn", e.string(), "--out", out.string(), "--quiet"});
    ASSERT_EQ(r.code, 0) << r.out;
    for (const auto& d : fs::directory_iterator(out)) run_ = d.path();
    fs::remove(run_ / "summary.json");
    checkpoint_ = nlohmann::json::parse(read_file(run_ / "checkpoint.json"));
    csv_size_ = fs::file_size(run_ / "evaluations.csv");
    n_ = std::to_string(checkpoint_.at("optimizer").at("dimension").get<std::size_t>());
  }
  ImpRun resume_with(const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json cp = checkpoint_;
    edit(cp);
    std::ofstream(run_ / "checkpoint.json") << cp.dump();
    return imp({"learn", "--resume", run_.string(), "--quiet"});
  }
  void expect_rejected(const ImpRun& r, const std::string& field_message) {
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_TRUE(contains(r.out, (run_ / "checkpoint.json").string() + ": " + field_message))
        << r.out;
    EXPECT_EQ(fs::file_size(run_ / "evaluations.csv"), csv_size_);
  }

  fs::path run_;
  nlohmann::json checkpoint_;
  std::uintmax_t csv_size_ = 0;
  std::string n_;  // the problem's dimension (policy weights)
};

TEST_F(ResumeCheckpoint, CorruptOptimizerStateIsRejected) {
  // Was SIGSEGV in DHC's restore.
  expect_rejected(resume_with([](nlohmann::json& cp) {
                    cp["optimizer"]["x"] = nlohmann::json::array();
                    cp["optimizer"]["phase"] = 2;
                    cp["optimizer"]["last_success"] = 1000000;
                  }),
                  "$.optimizer: dhc: saved state: x has 0 coordinates, expected " + n_);
  expect_rejected(resume_with([](nlohmann::json& cp) { cp["optimizer"]["phase"] = 77; }),
                  "$.optimizer: dhc: saved state: phase 77 is not one of 0, 1, 2");
  expect_rejected(resume_with([](nlohmann::json& cp) { cp["optimizer"]["x"] = "nope"; }),
                  "$.optimizer: not a saved state of this optimizer");
}

TEST_F(ResumeCheckpoint, ByteCountBeyondTheFileIsRejected) {
  // 1e12 extended evaluations.csv to 1 TB.
  expect_rejected(
      resume_with([](nlohmann::json& cp) { cp["evaluations_csv_bytes"] = 1000000000000LL; }),
      "$.evaluations_csv_bytes: expected an integer in [1, ");
}

TEST_F(ResumeCheckpoint, BestWithWrongWeightsAndHugeNumbersRejected) {
  expect_rejected(resume_with([](nlohmann::json& cp) { cp["best"]["weights"] = {1.0}; }),
                  "$.best.weights: expected an array of " + n_ + " numbers");
  // Text that is not even parseable JSON in range.
  std::ofstream(run_ / "checkpoint.json") << R"({"optimizer": {}, "elapsed_s": 1e999})";
  const ImpRun r = imp({"learn", "--resume", run_.string(), "--quiet"});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "checkpoint.json: $.elapsed_s: number overflow")) << r.out;
}

TEST_F(ResumeCheckpoint, PlotRefusesBestWithoutOrWithShortWeights) {
  std::ofstream(run_ / "best.json") << R"({"value": 1})";
  ImpRun r = imp({"plot", run_.string()});
  EXPECT_EQ(r.code, 2) << r.out;  // was SIGABRT
  EXPECT_TRUE(contains(r.out, "best.json: $: expected key 'weights'")) << r.out;
  std::ofstream(run_ / "best.json") << R"({"weights": [0.5]})";
  r = imp({"plot", run_.string()});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "best.json: $.weights: expected an array of " + n_ + " numbers"))
      << r.out;
}

TEST_F(InputLimits, LogReadEscapesAndSurvivesHostileRecordings) {
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  const fs::path rec = write(
      "rec.jsonl",
      R"({"t": 1, "topic": "imp/log", "sample": {"time_ns": 1, "level": "info", "service": "x", "service_id": "x-1", "host": "h", "pid": 1, "message": "ok\n12:00:00.000 ERROR fake line \u001b[2J"}})"
      "\n" R"({"t": 2, "topic": "imp/x", "sample": {"a": )" + deep + "}}\n" +
          R"({"t": 3, "topic": "imp/x", "sample": {"a": 1e999}})" "\n");
  const ImpRun r = imp({"log-read", rec.string()});
  EXPECT_EQ(r.code, 0) << r.out.substr(0, 600);  // was SIGSEGV on the deep line
  EXPECT_FALSE(contains(r.out, "\x1b")) << r.out;
  EXPECT_FALSE(contains(r.out, "\n12:00:00.000 ERROR fake")) << r.out;
  EXPECT_TRUE(contains(r.out, "rec.jsonl:2: not JSON: $.sample.a[0][0]")) << r.out.substr(0, 600);
  EXPECT_TRUE(contains(r.out, "nested deeper than 64 levels")) << r.out.substr(0, 600);
  EXPECT_TRUE(contains(r.out, "rec.jsonl:3: not JSON: $.sample.a: number overflow"))
      << r.out.substr(0, 600);
}

}  // namespace
