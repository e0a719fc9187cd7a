// The options every service shares (common/include/imp/dds/service_runtime.hpp), parsed
// without starting anything: --config files are bounded and checked like every other input.
#include "imp/dds/service_runtime.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

class ServiceOptions : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imp-service-options-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  // The exit code parse_service_command_line asks for (-1: none, the service would start) and
  // what it printed on stderr.
  struct Parsed {
    int code = -1;
    std::string err;
    imp::dds::ServiceOptions options;
  };
  Parsed parse(std::vector<std::string> args) {
    Parsed out;
    CLI::App app{"test service"};
    imp::dds::add_service_options(app, out.options);
    args.insert(args.begin(), "/some/dir/imp-test");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    ::testing::internal::CaptureStderr();
    const auto code = imp::dds::parse_service_command_line(app, static_cast<int>(argv.size()),
                                                           argv.data());
    out.err = ::testing::internal::GetCapturedStderr();
    out.code = code ? *code : -1;
    return out;
  }

  fs::path dir_;
};

TEST_F(ServiceOptions, AConfigFileSetsTheOptionsItNames) {
  const fs::path f = write("ok.ini", "log-level = \"warn\"\nid = \"physics-lab-3\"\n");
  const Parsed p = parse({"--config", f.string()});
  EXPECT_EQ(p.code, -1) << p.err;
  EXPECT_EQ(p.options.log_level, "warn");
  EXPECT_EQ(p.options.id, "physics-lab-3");
  EXPECT_EQ(parse({"--config=" + f.string()}).options.id, "physics-lab-3");
}

TEST_F(ServiceOptions, AKeyThatNamesNoOptionIsAnError) {
  // Was: skipped without a word, so a misspelt key was a setting the user did not have.
  const Parsed p = parse({"--config", write("typo.ini", "log-levl = \"warn\"\n").string()});
  EXPECT_EQ(p.code, 2);
  EXPECT_NE(p.err.find("log-levl"), std::string::npos) << p.err;
}

TEST_F(ServiceOptions, AConfigThatIsNotABoundedRegularFileIsRefusedWithoutReadingIt) {
  // Was: CLI11 opened it with an ifstream before any check: a FIFO blocked the service for
  // ever and /dev/zero was read until memory ran out.
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto parsed = std::async(std::launch::async, [&] { return parse({"--config", fifo.string()}); });
  if (parsed.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    // Unblock the open (a writer appears, then leaves: end of file) so that the test fails
    // instead of hanging.
    const int w = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (w >= 0) ::close(w);
    FAIL() << "parse blocked on a FIFO";
  }
  const Parsed p = parsed.get();
  EXPECT_EQ(p.code, 2);
  EXPECT_NE(p.err.find("imp-test: --config: " + fifo.string() + " is not a regular file (a FIFO)"),
            std::string::npos)
      << p.err;

  const Parsed zero = parse({"--config=/dev/zero"});
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.err.find("not a regular file (a character device)"), std::string::npos) << zero.err;

  const fs::path big = write("big.ini", "# " + std::string(2 << 20, 'x') + "\n");
  const Parsed large = parse({"--config", big.string()});
  EXPECT_EQ(large.code, 2);
  EXPECT_NE(large.err.find("is larger than 1048576 bytes"), std::string::npos) << large.err;
}

TEST_F(ServiceOptions, AProfileMustBeARegularFile) {
  const Parsed p = parse({"--dds-profile", "/dev/zero"});
  EXPECT_EQ(p.code, 2);
  EXPECT_NE(p.err.find("not a regular file"), std::string::npos) << p.err;
}

}  // namespace
