#include "imp/dynamixel/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace imp::dynamixel {
namespace {

speed_t standard_speed(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1152000: return B1152000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 2500000: return B2500000;
    case 3000000: return B3000000;
    case 3500000: return B3500000;
    case 4000000: return B4000000;
    default: return B0;
  }
}

// /sys/bus/usb-serial/devices/ttyUSB0/latency_timer for /dev/ttyUSB0 (through symlinks).
int read_latency_timer(const std::string& path) {
  char real[PATH_MAX];
  if (!realpath(path.c_str(), real)) return -1;
  const std::string dev(real);
  const auto slash = dev.rfind('/');
  const std::string name = slash == std::string::npos ? dev : dev.substr(slash + 1);
  std::ifstream in("/sys/bus/usb-serial/devices/" + name + "/latency_timer");
  int ms = -1;
  if (in >> ms) return ms;
  return -1;
}

}  // namespace

SerialPort::SerialPort(const std::string& path, int baud) : path_(path), baud_(baud) {
  if (baud <= 0) throw std::runtime_error(path + ": baud rate must be positive, got " + std::to_string(baud));
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open serial port: " + std::strerror(errno));
  struct termios tio;
  std::memset(&tio, 0, sizeof tio);
  const speed_t speed = standard_speed(baud);
  // 8 data bits, no parity, 1 stop bit, receiver on, modem lines ignored, no flow control;
  // raw input and output, no echo; VMIN = VTIME = 0 (reads are polled).
  tio.c_cflag = CS8 | CLOCAL | CREAD;
  tio.c_iflag = IGNPAR;
  tio.c_oflag = 0;
  tio.c_lflag = 0;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  cfsetispeed(&tio, speed == B0 ? B38400 : speed);
  cfsetospeed(&tio, speed == B0 ? B38400 : speed);
  tcflush(fd_, TCIFLUSH);
  if (tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error(path + ": cannot configure the serial port (tcsetattr): " + why);
  }
  if (speed != B0) {
    baud_method_ = "B" + std::to_string(baud);
  } else {
    const std::string why = detail::set_baud_termios2(fd_, baud);
    if (!why.empty()) {
      ::close(fd_);
      throw std::runtime_error(path + ": cannot set " + std::to_string(baud) +
                               " bit/s (not a standard rate, termios2 BOTHER failed: " + why + ")");
    }
    baud_method_ = "termios2 BOTHER " + std::to_string(baud);
  }
  const std::string why = detail::set_low_latency(fd_);
  low_latency_ = why.empty() ? "ASYNC_LOW_LATENCY set" : "ASYNC_LOW_LATENCY not applicable (" + why + ")";
  latency_timer_ms_ = read_latency_timer(path);
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

std::string SerialPort::write_all(const std::uint8_t* data, std::size_t n, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (n > 0) {
    const ssize_t w = ::write(fd_, data, n);
    if (w > 0) {
      data += w;
      n -= static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) {
      return path_ + ": write failed: " + std::strerror(errno);
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) return path_ + ": write timed out after " + std::to_string(timeout_ms) + " ms";
    struct pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(left));
  }
  return "";
}

long SerialPort::read_some(std::uint8_t* buf, std::size_t cap, long timeout_us) {
  for (;;) {
    const ssize_t r = ::read(fd_, buf, cap);
    if (r > 0) return static_cast<long>(r);
    if (r < 0 && errno != EAGAIN && errno != EINTR) {
      error_ = path_ + ": read failed: " + std::strerror(errno);
      return -1;
    }
    if (timeout_us <= 0) return 0;
    struct pollfd p{fd_, POLLIN, 0};
    struct timespec ts{timeout_us / 1000000, (timeout_us % 1000000) * 1000};
    const auto start = std::chrono::steady_clock::now();
    const int rc = ::ppoll(&p, 1, &ts, nullptr);
    if (rc < 0 && errno != EINTR) {
      error_ = path_ + ": poll failed: " + std::strerror(errno);
      return -1;
    }
    if (rc > 0 && (p.revents & (POLLERR | POLLNVAL))) {
      error_ = path_ + ": the serial line reported an error (device gone?)";
      return -1;
    }
    const long spent = static_cast<long>(std::chrono::duration_cast<std::chrono::microseconds>(
        std::chrono::steady_clock::now() - start).count());
    timeout_us -= std::max(spent, 1L);
    if (rc == 0) timeout_us = 0;
  }
}

void SerialPort::flush_input() { tcflush(fd_, TCIFLUSH); }

}  // namespace imp::dynamixel
