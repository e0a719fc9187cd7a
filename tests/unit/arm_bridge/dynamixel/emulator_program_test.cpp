// The imp-arm-emulator program itself: --help, exit 2 on bad configuration, the pty path on
// stdout and the --link symlink, DynamixelArm against it, faults from flags (a servo that goes
// silent, an overload after T s), and a clean stop on SIGTERM that removes the link.
#include "imp/dynamixel/dynamixel_arm.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace imp::dynamixel {
namespace {

struct Child {
  pid_t pid = -1;
  int out = -1;  // its stdout
};

Child spawn(const std::vector<std::string>& args) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 2);
    close(fds[0]);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(fds[1]);
  return {pid, fds[0]};
}

int wait_exit(pid_t pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

std::string first_line(int fd, double timeout_s) {
  std::string line;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    struct pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 50) > 0) {
      char c;
      if (read(fd, &c, 1) != 1) break;
      if (c == '\n') return line;
      line += c;
    }
  }
  return line;
}

const std::string kProgram = IMP_EMULATOR_PATH;

TEST(EmulatorProgram, HelpAndBadConfigurationExitCodes) {
  Child help = spawn({kProgram, "--help"});
  EXPECT_EQ(wait_exit(help.pid, 10), 0);
  close(help.out);
  for (const auto& bad : std::vector<std::vector<std::string>>{
           {kProgram, "--baud", "12345"},
           {kProgram, "--ids", "1,2"},
           {kProgram, "--silent", "x:1"},
           {kProgram, "--scene", "/nonexistent/scene.json"},
           {kProgram, "--no-such-flag"}}) {
    Child c = spawn(bad);
    EXPECT_EQ(wait_exit(c.pid, 10), 2) << bad[1] << " " << bad[2 % bad.size()];
    close(c.out);
  }
}

TEST(EmulatorProgram, ServesALinkInjectsFlagFaultsAndStopsCleanlyOnSigterm) {
  const std::string link = "/tmp/imp-dxl-emulator-test-" + std::to_string(getpid());
  Child c = spawn({kProgram, "--link", link, "--return-delay-us", "0", "--overload", "2:1.0", "--silent", "3:3.0"});
  const std::string path = first_line(c.out, 10);
  const auto t0 = std::chrono::steady_clock::now();  // the emulator's clock starts about now
  ASSERT_EQ(path.rfind("/dev/pts/", 0), 0u) << path;
  char target[256] = {0};
  ASSERT_GT(readlink(link.c_str(), target, sizeof target - 1), 0);
  EXPECT_EQ(path, target);
  {
    DynamixelArmConfig a;
    a.device = link;
    a.latency_timer_ms = 40;
    DynamixelArm arm(a);
    arm_bridge::DriverSetup s;
    s.current_limit_a = {1.0, 1.0, 1.0};
    s.min_position_rad = {-1.5, -1.5, -1.5};
    s.max_position_rad = {1.5, 1.4, 1.9};
    ASSERT_EQ(arm.configure(s), "");
    ASSERT_EQ(arm.set_torque(true), "");
    EXPECT_TRUE(arm.read().ok);
    std::this_thread::sleep_until(t0 + std::chrono::milliseconds(1500));
    auto r = arm.read();
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.joints[1].hardware_error, 0x20);
    EXPECT_NE(r.error.find("servo 2: hardware error: Overload Error"), std::string::npos) << r.error;
    std::this_thread::sleep_until(t0 + std::chrono::milliseconds(3500));
    r = arm.read();
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find("servo 3"), std::string::npos) << r.error;
  }
  kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_exit(c.pid, 10), 0);
  struct stat st;
  EXPECT_NE(lstat(link.c_str(), &st), 0);  // the link is gone
  close(c.out);
}

}  // namespace
}  // namespace imp::dynamixel
