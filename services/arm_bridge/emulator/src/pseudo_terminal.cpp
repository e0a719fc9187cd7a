#include "imp/arm_emulator/pseudo_terminal.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace imp::arm_emulator {

namespace {
std::runtime_error failure(const std::string& what) {
  return std::runtime_error("pseudo-terminal: " + what + ": " + std::strerror(errno));
}
}  // namespace

PseudoTerminal::PseudoTerminal(const std::string& link_path) {
  master_ = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (master_ < 0) throw failure("posix_openpt");
  char name[128];
  if (grantpt(master_) != 0 || unlockpt(master_) != 0 || ptsname_r(master_, name, sizeof name) != 0) {
    const auto e = failure("grantpt/unlockpt/ptsname");
    ::close(master_);
    throw e;
  }
  slave_path_ = name;
  slave_ = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (slave_ < 0) {
    const auto e = failure("open " + slave_path_);
    ::close(master_);
    throw e;
  }
  struct termios tio;
  if (tcgetattr(slave_, &tio) == 0) {
    cfmakeraw(&tio);  // no echo, no line editing, no CR/LF mapping: bytes pass as they are
    tcsetattr(slave_, TCSANOW, &tio);
  }
  if (!link_path.empty()) {
    struct stat st;
    if (lstat(link_path.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode)) {
        ::close(slave_);
        ::close(master_);
        throw std::runtime_error("--link " + link_path + ": exists and is not a symlink (not replaced)");
      }
      ::unlink(link_path.c_str());
    }
    if (::symlink(slave_path_.c_str(), link_path.c_str()) != 0) {
      const auto e = failure("symlink " + link_path + " -> " + slave_path_);
      ::close(slave_);
      ::close(master_);
      throw e;
    }
    link_path_ = link_path;
  }
}

PseudoTerminal::~PseudoTerminal() {
  if (!link_path_.empty()) {
    char target[256];
    const ssize_t n = ::readlink(link_path_.c_str(), target, sizeof target - 1);
    // Remove the link only if it still points at this pty (another emulator may own it now).
    if (n > 0 && slave_path_ == std::string(target, static_cast<std::size_t>(n))) ::unlink(link_path_.c_str());
  }
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
}

}  // namespace imp::arm_emulator
