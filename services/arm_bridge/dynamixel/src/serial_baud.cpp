// termios2 and serial_struct: kept apart from <termios.h>, whose struct termios clashes with
// the kernel's <asm/termbits.h>.
#include "imp/dynamixel/serial_port.hpp"

#include <asm/termbits.h>
#include <linux/serial.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstring>

namespace imp::dynamixel::detail {

std::string set_baud_termios2(int fd, int baud) {
  struct termios2 tio;
  if (ioctl(fd, TCGETS2, &tio) != 0) return std::string("TCGETS2: ") + std::strerror(errno);
  tio.c_cflag &= ~static_cast<tcflag_t>(CBAUD);
  tio.c_cflag |= BOTHER;
  tio.c_ispeed = static_cast<speed_t>(baud);
  tio.c_ospeed = static_cast<speed_t>(baud);
  if (ioctl(fd, TCSETS2, &tio) != 0) return std::string("TCSETS2: ") + std::strerror(errno);
  struct termios2 back;
  if (ioctl(fd, TCGETS2, &back) != 0) return std::string("TCGETS2 (read back): ") + std::strerror(errno);
  if (back.c_ospeed != static_cast<speed_t>(baud)) {
    return "the driver set " + std::to_string(back.c_ospeed) + " bit/s instead";
  }
  return "";
}

std::string set_low_latency(int fd) {
  struct serial_struct ss;
  if (ioctl(fd, TIOCGSERIAL, &ss) != 0) return std::string("TIOCGSERIAL: ") + std::strerror(errno);
  ss.flags |= ASYNC_LOW_LATENCY;
  if (ioctl(fd, TIOCSSERIAL, &ss) != 0) return std::string("TIOCSSERIAL: ") + std::strerror(errno);
  return "";
}

}  // namespace imp::dynamixel::detail
