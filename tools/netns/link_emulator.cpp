// imp-link-emulator: a link with a constant delay and random loss, in user space, for kernels
// without the netem qdisc (deploy/netns/lib.sh inserts it into a test cluster's link). It
// forwards Ethernet frames between two interfaces through AF_PACKET raw sockets: a frame read
// on one waits in that direction's FIFO until arrival + delay, then is written to the other;
// loss and the queue limit are decided on arrival (link_emulation.hpp). One thread, ppoll()
// with a timeout to the next release.
//
// Checksums and segmentation: a frame that a host sent through a veth may still carry a
// partial checksum (CHECKSUM_PARTIAL, completed by "hardware" later) or be a GSO super-frame
// of up to 64 KiB. Both sockets therefore use PACKET_VNET_HDR: each read frame comes with its
// virtio-net header (checksum start/offset, GSO type and size) and is written with it, so the
// kernel completes the checksum and segments as it would have on the direct path. Without it
// (a kernel that refuses the option) frames go as read, and UDP/TCP with offloaded checksums
// arrive with bad checksums; the start-up line says which.
#include <fcntl.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <arpa/inet.h>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "link_emulation.hpp"

namespace {

using imp::netns::DelayLine;

// sizeof(struct virtio_net_hdr) (<linux/virtio_net.h> is not valid C++: a member named class):
// flags, gso_type, hdr_len, gso_size, csum_start, csum_offset.
constexpr std::size_t kVnetHeaderSize = 10;

volatile sig_atomic_t g_stop_signal = 0;
volatile sig_atomic_t g_print_counters = 0;

void on_stop(int sig) { g_stop_signal = sig; }
void on_usr1(int) { g_print_counters = 1; }

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

bool interface_gone(int err) { return err == ENXIO || err == ENODEV || err == ENETDOWN; }

struct Port {
  std::string name;
  int fd = -1;
  int ifindex = 0;
};

[[noreturn]] void socket_failure(const std::string& name, const char* what, int err) {
  std::fprintf(stderr, "imp-link-emulator: interface '%s': %s: %s\n", name.c_str(), what,
               std::strerror(err));
  std::exit(1);
}

Port open_port(const std::string& name) {
  Port p;
  p.name = name;
  p.ifindex = static_cast<int>(if_nametoindex(name.c_str()));
  if (p.ifindex == 0) socket_failure(name, "no such interface", errno);
  // Protocol 0 until bound: nothing from other interfaces is queued before bind().
  p.fd = socket(AF_PACKET, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (p.fd < 0) socket_failure(name, "socket(AF_PACKET, SOCK_RAW)", errno);
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, IFNAMSIZ, "%s", name.c_str());
  if (ioctl(p.fd, SIOCGIFFLAGS, &ifr) < 0) socket_failure(name, "SIOCGIFFLAGS", errno);
  if (!(ifr.ifr_flags & IFF_UP)) {
    std::fprintf(stderr, "imp-link-emulator: interface '%s' is down\n", name.c_str());
    std::exit(1);
  }
  sockaddr_ll addr{};
  addr.sll_family = AF_PACKET;
  addr.sll_protocol = htons(ETH_P_ALL);
  addr.sll_ifindex = p.ifindex;
  if (bind(p.fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    socket_failure(name, "bind(ETH_P_ALL)", errno);
  }
  packet_mreq mreq{};
  mreq.mr_ifindex = p.ifindex;
  mreq.mr_type = PACKET_MR_PROMISC;
  if (setsockopt(p.fd, SOL_PACKET, PACKET_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0) {
    socket_failure(name, "PACKET_ADD_MEMBERSHIP(PACKET_MR_PROMISC)", errno);
  }
#ifdef PACKET_IGNORE_OUTGOING
  // What this socket (or anyone) sends on the interface is not looped back to it; the
  // sll_pkttype check below stays for kernels without the option.
  int one = 1;
  (void)setsockopt(p.fd, SOL_PACKET, PACKET_IGNORE_OUTGOING, &one, sizeof one);
#endif
  // Bursts (a DDS sample in 64 KiB of fragments) wait here while frames are released.
  int bytes = 8 << 20;
  if (setsockopt(p.fd, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes) < 0) {
    (void)setsockopt(p.fd, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
  }
  if (setsockopt(p.fd, SOL_SOCKET, SO_SNDBUFFORCE, &bytes, sizeof bytes) < 0) {
    (void)setsockopt(p.fd, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
  }
  return p;
}

bool set_vnet_header(int fd, int on) {
  return setsockopt(fd, SOL_PACKET, PACKET_VNET_HDR, &on, sizeof on) == 0;
}

struct Emulator {
  Port a, b;
  DelayLine ab, ba;  // ab: read on a, written to b
  std::string name_ab, name_ba;
  std::vector<std::uint8_t> buffer;
  std::string gone;  // the interface that disappeared, with the error

  // What the kernel dropped at each socket since the last call (the statistics reset on read).
  void collect_socket_drops() {
    for (auto [port, line] : {std::pair<const Port*, DelayLine*>{&a, &ab}, {&b, &ba}}) {
      tpacket_stats st{};
      socklen_t len = sizeof st;
      if (getsockopt(port->fd, SOL_PACKET, PACKET_STATISTICS, &st, &len) == 0) {
        line->counters().dropped_socket += st.tp_drops;
      }
    }
  }

  void print_counters(const char* why) {
    collect_socket_drops();
    std::fprintf(stderr, "imp-link-emulator: %s; %s (%s)\n",
                 imp::netns::format_counters(name_ab, ab).c_str(),
                 imp::netns::format_counters(name_ba, ba).c_str(), why);
    std::fflush(stderr);
  }

  // Sends every due frame of the line to `out`. False when `out` disappeared.
  bool release(DelayLine& line, const Port& out) {
    const std::int64_t now = now_ns();
    while (line.due(now)) {
      const auto& f = line.front();
      const ssize_t n = send(out.fd, f.bytes.data(), f.bytes.size(), MSG_DONTWAIT);
      if (n < 0) {
        const int err = errno;
        if (err == EINTR) continue;
        if (interface_gone(err)) {
          gone = "'" + out.name + "': " + std::strerror(err);
          return false;
        }
        ++line.counters().send_errors;  // EAGAIN/ENOBUFS (full), EMSGSIZE, ...: the frame is lost
        line.pop(false);
        continue;
      }
      line.pop(true);
    }
    return true;
  }

  // Reads what `in` has (at most a bounded batch, so releases stay on time) into the line.
  bool receive(const Port& in, DelayLine& line) {
    for (int i = 0; i < 256; ++i) {
      sockaddr_ll from{};
      iovec iov{buffer.data(), buffer.size()};
      msghdr msg{};
      msg.msg_name = &from;
      msg.msg_namelen = sizeof from;
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      const ssize_t n = recvmsg(in.fd, &msg, MSG_DONTWAIT | MSG_TRUNC);
      if (n < 0) {
        const int err = errno;
        if (err == EINTR) continue;
        if (err == EAGAIN || err == EWOULDBLOCK) return true;
        if (interface_gone(err)) {
          gone = "'" + in.name + "': " + std::strerror(err);
          return false;
        }
        std::fprintf(stderr, "imp-link-emulator: recv on '%s': %s\n", in.name.c_str(),
                     std::strerror(err));
        return true;
      }
      if (from.sll_pkttype == PACKET_OUTGOING) continue;  // our own sends (and the host's)
      if (static_cast<std::size_t>(n) > buffer.size()) {
        ++line.counters().received;
        ++line.counters().too_big;
        continue;
      }
      line.offer(now_ns(), buffer.data(), static_cast<std::size_t>(n));
    }
    return true;
  }
};

}  // namespace

int main(int argc, char** argv) {
  imp::netns::EmulatorOptions opt;
  try {
    opt = imp::netns::parse_options(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const imp::netns::OptionError& e) {
    std::fprintf(stderr, "imp-link-emulator: %s (see --help)\n", e.what());
    return 2;
  }
  if (opt.help) {
    std::fputs(imp::netns::usage().c_str(), stdout);
    return 0;
  }

  // The stop signals are blocked except inside ppoll(): none is lost between a check and the wait.
  sigset_t blocked, wait_mask;
  sigemptyset(&blocked);
  sigaddset(&blocked, SIGTERM);
  sigaddset(&blocked, SIGINT);
  sigaddset(&blocked, SIGUSR1);
  sigprocmask(SIG_BLOCK, &blocked, &wait_mask);
  sigdelset(&wait_mask, SIGTERM);
  sigdelset(&wait_mask, SIGINT);
  sigdelset(&wait_mask, SIGUSR1);
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);  // also when the shell started us with SIGINT ignored
  sa.sa_handler = on_usr1;
  sigaction(SIGUSR1, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  Port a = open_port(opt.a);
  Port b = open_port(opt.b);
  bool vnet = set_vnet_header(a.fd, 1) && set_vnet_header(b.fd, 1);
  if (!vnet) {
    set_vnet_header(a.fd, 0);
    set_vnet_header(b.fd, 0);
  }
  const std::size_t header = vnet ? kVnetHeaderSize : 0;

  Emulator em{a,
              b,
              DelayLine(opt.delay_ns, opt.loss_pct, opt.limit, opt.seed, 1),
              DelayLine(opt.delay_ns, opt.loss_pct, opt.limit, opt.seed, 2),
              opt.a + "->" + opt.b,
              opt.b + "->" + opt.a,
              std::vector<std::uint8_t>(header + 65535),
              {}};
  std::fprintf(stderr,
               "imp-link-emulator: forwarding %s <-> %s, delay %.3f ms and loss %g %% each way, "
               "limit %zu frames per direction, seed %llu, for at most %g s (%s)\n",
               opt.a.c_str(), opt.b.c_str(), static_cast<double>(opt.delay_ns) / 1e6, opt.loss_pct,
               opt.limit, static_cast<unsigned long long>(opt.seed), opt.max_seconds,
               vnet ? "virtio-net headers: offloaded checksums and GSO kept"
                    : "WARNING: no PACKET_VNET_HDR, offloaded checksums are not completed");
  std::fflush(stderr);

  const std::int64_t deadline = now_ns() + static_cast<std::int64_t>(opt.max_seconds * 1e9);
  const char* why = "time limit";
  pollfd fds[2] = {{a.fd, POLLIN, 0}, {b.fd, POLLIN, 0}};
  for (;;) {
    if (g_stop_signal) {
      why = g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
      break;
    }
    if (g_print_counters) {
      g_print_counters = 0;
      em.print_counters("SIGUSR1");
    }
    if (!em.release(em.ab, em.b) || !em.release(em.ba, em.a)) break;
    const std::int64_t now = now_ns();
    if (now >= deadline) break;
    std::int64_t next = deadline;
    if (auto t = em.ab.next_release_ns()) next = std::min(next, *t);
    if (auto t = em.ba.next_release_ns()) next = std::min(next, *t);
    const std::int64_t wait = std::max<std::int64_t>(0, next - now);
    timespec ts{static_cast<time_t>(wait / 1000000000LL), static_cast<long>(wait % 1000000000LL)};
    const int r = ppoll(fds, 2, &ts, &wait_mask);
    if (r < 0) {
      if (errno == EINTR) continue;
      std::fprintf(stderr, "imp-link-emulator: ppoll: %s\n", std::strerror(errno));
      em.print_counters("ppoll failed");
      return 1;
    }
    if (r == 0) continue;
    if (fds[0].revents && !em.receive(em.a, em.ab)) break;
    if (fds[1].revents && !em.receive(em.b, em.ba)) break;
  }
  std::string reason = em.gone.empty() ? std::string(why) : "interface " + em.gone;
  em.print_counters(reason.c_str());
  close(a.fd);
  close(b.fd);
  return 0;
}
