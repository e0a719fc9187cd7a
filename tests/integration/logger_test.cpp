// imp-logger for real, on loopback: it records (MCAP, its default) a service's log records and
// status, `imp log-read` prints them, `imp ps` lists the service and the logger, SIGTERM stops it with 0.
#include "imp/dds/service_runtime.hpp"
#include "imp/logger/log_format.hpp"
#include "imp/logger/mcap_recording.hpp"
#include "imp/logger/msg_json.hpp"
#include "imp/logger/recording.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

/// A domain of its own (from the pid), so that concurrent test runs never meet.
int test_domain() { return 100 + static_cast<int>(::getpid() % 100); }

/// Runs `command` through the shell (bounded by `timeout`), returns its stdout and exit code.
std::string run(const std::string& command, int& rc) {
  std::string out;
  FILE* pipe = ::popen(("timeout 20 " + command).c_str(), "r");
  if (!pipe) {
    rc = -1;
    return out;
  }
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  const int status = ::pclose(pipe);
  rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

/// imp-logger as a child process; killed (SIGKILL) if the test did not stop it.
class LoggerProcess {
 public:
  LoggerProcess(const std::string& dir, int domain, const std::string& stderr_file) {
    const std::string domain_arg = std::to_string(domain);
    pid_ = ::fork();
    if (pid_ == 0) {
      std::FILE* err = std::freopen(stderr_file.c_str(), "w", stderr);
      (void)err;
      ::execl(IMP_LOGGER_PATH, IMP_LOGGER_PATH, "--dir", dir.c_str(), "--domain",
              domain_arg.c_str(), "--id", "logger-under-test", static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~LoggerProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  /// SIGTERM, then waits up to `timeout`; the exit code, or -1 (killed, signalled or stuck).
  int terminate(std::chrono::milliseconds timeout) {
    ::kill(pid_, SIGTERM);
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(20ms);
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

std::vector<imp::logger::Record> recorded(const std::string& dir) {
  std::vector<imp::logger::Record> all;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".jsonl") {
      auto part = imp::logger::read_recording({e.path().string()});
      all.insert(all.end(), part.begin(), part.end());
    } else if (e.path().extension() == ".mcap") {
      // Also while the logger writes it: read up to its last closed chunk.
      imp::logger::McapRecordingReader reader({e.path().string()});
      for (imp::logger::Record r; reader.next(r);) all.push_back(r);
    }
  }
  return all;
}

struct Seen {
  int messages = 0;  ///< of the 3 the test worker logged
  bool status = false;
  std::string file;
};

Seen inspect(const std::string& dir) {
  Seen seen;
  for (const auto& r : recorded(dir)) {
    if (r.topic == "imp/log" && r.sample.value("service_id", "") == "test-worker" &&
        r.sample.value("message", "").rfind("integration message ", 0) == 0) {
      ++seen.messages;
    }
    if (r.topic == "imp/service/status" && r.sample.value("service_id", "") == "test-worker") {
      seen.status = true;
    }
  }
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".mcap") seen.file = e.path().string();  // the default format
  }
  return seen;
}

}  // namespace

TEST(LoggerIntegration, RecordsLogsAndStatusAndTheCliReadsThem) {
  const fs::path dir = fs::temp_directory_path() / ("imp-logger-it-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int domain = test_domain();
  const std::string logger_err = (dir / "logger.stderr").string();
  const std::string rec_dir = (dir / "logs").string();

  LoggerProcess logger(rec_dir, domain, logger_err);
  ASSERT_TRUE(logger.started());

  imp::dds::ServiceOptions options;
  options.id = "test-worker";
  options.dds.domain = domain;
  options.log_level = "info";
  auto worker = std::make_unique<imp::dds::ServiceRuntime>("physics", options);
  for (int i = 1; i <= 3; ++i) worker->log().info("integration message {}", i);
  worker->publish_status("idle", 2, 0, 5);

  // Bounded wait: the records are kept by the worker's writers (transient-local), so the
  // logger gets them whenever it discovers the worker.
  Seen seen;
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < end) {
    seen = inspect(rec_dir);
    if (seen.messages >= 3 && seen.status) break;
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(seen.messages, 3);
  EXPECT_TRUE(seen.status);
  ASSERT_FALSE(seen.file.empty());
  EXPECT_EQ(fs::path(seen.file).filename().string().rfind("imp-", 0), 0u) << seen.file;

  int rc = 0;
  const std::string cli = IMP_CLI_PATH;
  const std::string host = imp::dds::host_name();
  const std::string logs = run(cli + " log-read " + seen.file + " --topic imp/log", rc);
  EXPECT_EQ(rc, 0);
  for (int i = 1; i <= 3; ++i) {
    EXPECT_NE(logs.find("INFO  test-worker@" + host + ": integration message " + std::to_string(i)),
              std::string::npos)
        << logs;
  }
  const std::string filtered = run(cli + " log-read " + seen.file + " --service logger", rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(filtered.find("test-worker"), std::string::npos) << filtered;
  EXPECT_NE(filtered.find("logger-under-test@"), std::string::npos) << filtered;
  const std::string all = run(cli + " log-read " + seen.file, rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(all.find(" imp/service/status {"), std::string::npos) << all;
  EXPECT_NE(all.find("\"service_id\":\"test-worker\""), std::string::npos) << all;

  // Like a real service, keep the status fresh (< 2 s old) while ps looks.
  std::atomic<bool> looking{true};
  std::thread heartbeat([&] {
    while (looking) {
      worker->publish_status("idle", 2, 0, 5);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
  });
  // Discovery can take a few seconds when the machine is loaded (ctest -j2 with other
  // process-heavy tests): ask again, a bounded number of times, before judging the table.
  std::string ps;
  for (int attempt = 0; attempt < 4; ++attempt) {
    ps = run(cli + " ps --wait 3 --domain " + std::to_string(domain), rc);
    if (ps.find("test-worker") != std::string::npos &&
        ps.find("logger-under-test") != std::string::npos) {
      break;
    }
  }
  looking = false;
  heartbeat.join();
  EXPECT_EQ(rc, 0);
  EXPECT_NE(ps.find("KIND"), std::string::npos) << ps;
  EXPECT_NE(ps.find("test-worker"), std::string::npos) << ps;
  EXPECT_NE(ps.find("logger-under-test"), std::string::npos) << ps;
  EXPECT_NE(ps.find("no learners"), std::string::npos) << ps;

  const std::string tail =
      run(cli + " tail --duration 5 --id test-worker --domain " + std::to_string(domain), rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(tail.find("test-worker@" + host + ": integration message 3"), std::string::npos)
      << tail;

  worker.reset();
  EXPECT_EQ(logger.terminate(10s), 0) << std::ifstream(logger_err).rdbuf();
  // The file was flushed on the way out: the logger's own last record is in it.
  bool stopping_logged = false;
  for (const auto& r : recorded(rec_dir)) {
    if (r.topic == "imp/log" && r.sample.value("message", "").rfind("stopping: recorded", 0) == 0) {
      stopping_logged = true;
    }
  }
  EXPECT_TRUE(stopping_logged);
  fs::remove_all(dir);
}
