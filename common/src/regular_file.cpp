#include "imp/common/regular_file.hpp"

#include "imp/common/json_config.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace imp::files {
namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// Closes the descriptor on every path out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string not_regular_reason(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno == ENOENT ? "missing" : std::strerror(errno);
  return S_ISREG(st.st_mode) ? "" : kind_of(st.st_mode);
}

std::string read_regular_file(const std::string& path, std::size_t max_bytes) {
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC)};
  if (f.fd < 0) {
    // A missing file is the common case and says enough; other reasons are named.
    throw config::ConfigError(path + ": cannot open file" +
                              (errno == ENOENT ? std::string() : " (" + std::string(std::strerror(errno)) + ")"));
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) {
    throw config::ConfigError(path + ": cannot stat it (" + std::strerror(errno) + ")");
  }
  if (!S_ISREG(st.st_mode)) {
    throw config::ConfigError(path + ": not a regular file (" + kind_of(st.st_mode) + ")");
  }
  const auto too_large = [&](std::size_t size) {
    return config::ConfigError(path + ": too large (" + std::to_string(size) +
                               " bytes, at most " + std::to_string(max_bytes) + ")");
  };
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    throw too_large(static_cast<std::size_t>(st.st_size));
  }
  // Read to the end, not to st_size: a file that grows meanwhile is still cut at max_bytes.
  std::string out;
  out.reserve(static_cast<std::size_t>(st.st_size));
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw config::ConfigError(path + ": cannot read it (" + std::strerror(errno) + ")");
    }
    if (n == 0) break;
    if (out.size() + static_cast<std::size_t>(n) > max_bytes) {
      throw too_large(out.size() + static_cast<std::size_t>(n));
    }
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

std::string regular_file_check(const std::string& path) {
  const std::string why = not_regular_reason(path);
  if (why.empty()) return "";
  if (why == "missing") return "File does not exist: " + path;
  return path + " is not a regular file (" + why + ")";
}

}  // namespace imp::files
