#pragma once
// A pseudo-terminal pair for the emulator: the master side is the servos' end of the "wire",
// the slave path (/dev/pts/N) is what the bridge opens as its serial port. The slave is set
// raw with echo off, and the emulator keeps it open so the master never sees a hangup while
// no host is connected. An optional symlink gives users a stable path.

#include <string>

namespace imp::arm_emulator {

class PseudoTerminal {
 public:
  /// Throws std::runtime_error naming what failed (posix_openpt, grantpt, ..., the link path).
  explicit PseudoTerminal(const std::string& link_path = "");
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  int master_fd() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }
  /// The symlink if one was asked for, else the slave path.
  const std::string& device_path() const { return link_path_.empty() ? slave_path_ : link_path_; }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace imp::arm_emulator
