#pragma once
// A serial line set up as the DynamixelSDK does it (DYNAMIXEL-FACTS.md §7.1): raw, 8N1, no
// flow control, modem lines ignored, non-blocking; reads wait with poll(). The standard rates
// use the B-constants; any other rate (e.g. 4.5 Mbps) goes through termios2 with BOTHER.
// ASYNC_LOW_LATENCY is requested where the driver has it (not on a pty); an FTDI adapter's
// latency_timer (sysfs) is reported, not changed (that needs root: see docs/arm-bridge.md).
//
// Opening is configuration: it throws std::runtime_error naming the device path. Reads and
// writes are in the control loop: they return status, never throw.

#include <cstddef>
#include <cstdint>
#include <string>

namespace imp::dynamixel {

class SerialPort {
 public:
  SerialPort(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  const std::string& path() const { return path_; }
  int baud() const { return baud_; }
  /// How the rate was set, e.g. "B1000000" or "termios2 BOTHER 4500000".
  const std::string& baud_method() const { return baud_method_; }
  /// "ASYNC_LOW_LATENCY set", or why not (a pty has no serial_struct).
  const std::string& low_latency() const { return low_latency_; }
  /// The USB adapter's latency timer in ms from sysfs, or -1 when there is none (a pty).
  int latency_timer_ms() const { return latency_timer_ms_; }

  /// Writes every byte, waiting at most timeout_ms for the driver to take them.
  /// Returns "" or the error (naming the device).
  std::string write_all(const std::uint8_t* data, std::size_t n, int timeout_ms = 100);
  /// Waits up to timeout_us for input and reads what is there (at most cap bytes).
  /// Returns the byte count (0: nothing within the timeout) or -1 with error() set.
  long read_some(std::uint8_t* buf, std::size_t cap, long timeout_us);
  /// Drops unread input (tcflush TCIFLUSH), as the SDK does before every transmission.
  void flush_input();
  const std::string& error() const { return error_; }
  int fd() const { return fd_; }

 private:
  std::string path_;
  int baud_;
  int fd_ = -1;
  std::string baud_method_;
  std::string low_latency_;
  int latency_timer_ms_ = -1;
  std::string error_;
};

namespace detail {
// In serial_baud.cpp, which uses <asm/termbits.h> (it cannot share a file with <termios.h>).
/// Sets an arbitrary rate with TCGETS2/TCSETS2 and BOTHER; "" or why it failed.
std::string set_baud_termios2(int fd, int baud);
/// Sets ASYNC_LOW_LATENCY with TIOCGSERIAL/TIOCSSERIAL; "" or why it failed.
std::string set_low_latency(int fd);
}  // namespace detail

}  // namespace imp::dynamixel
