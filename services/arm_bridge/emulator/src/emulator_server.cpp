#include "imp/arm_emulator/emulator_server.hpp"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <deque>

namespace imp::arm_emulator {

namespace dxl = imp::dynamixel;

EmulatorServer::EmulatorServer(EmulatorConfig config, const std::string& link_path)
    : bus_(std::move(config)), pty_(link_path) {}

EmulatorServer::~EmulatorServer() { stop(); }

void EmulatorServer::start() {
  stop_ = false;
  thread_ = std::thread([this] { run(stop_); });
}

void EmulatorServer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

ServerStats EmulatorServer::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void EmulatorServer::run(const std::atomic<bool>& stop) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  double offset = 0.0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    offset = bus_.time();  // a restarted server continues the bus's clock
  }
  auto now = [&] { return offset + std::chrono::duration<double>(Clock::now() - t0).count(); };
  dxl::StreamParser parser(dxl::ParserOptions{false, dxl::kMaxPacketLength});
  std::deque<Reply> pending;
  std::uint8_t buf[4096];
  const int fd = pty_.master_fd();
  while (!stop.load()) {
    // 1. Instructions from the host.
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n <= 0) break;
      const double t = now();
      std::lock_guard<std::mutex> lock(mutex_);
      parser.feed(buf, static_cast<std::size_t>(n), [&](const dxl::Packet& p) {
        auto replies = bus_.handle(p, dxl::encode(p).size(), t);
        for (auto& r : replies) {
          bus_.apply_byte_faults(r.bytes);
          pending.push_back(std::move(r));
        }
      });
      stats_.parser = parser.stats();
      stats_.instructions = bus_.instructions();
    }
    // 2. Replies whose time on the wire is over.
    const double t = now();
    while (!pending.empty() && pending.front().due <= t) {
      const auto& bytes = pending.front().bytes;
      const ssize_t w = bytes.empty() ? 0 : ::write(fd, bytes.data(), bytes.size());
      std::lock_guard<std::mutex> lock(mutex_);
      if (w == static_cast<ssize_t>(bytes.size())) {
        ++stats_.replies_sent;
      } else {
        ++stats_.replies_dropped;
      }
      pending.pop_front();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      bus_.advance(t);
    }
    // 3. Sleep until input, the next reply, or 10 ms.
    double wake = t + 0.010;
    if (!pending.empty()) wake = std::min(wake, pending.front().due);
    const double wait = std::max(0.0, wake - now());
    struct pollfd p{fd, POLLIN, 0};
    struct timespec ts{static_cast<time_t>(wait), static_cast<long>((wait - static_cast<double>(static_cast<time_t>(wait))) * 1e9)};
    ::ppoll(&p, 1, &ts, nullptr);
  }
}

}  // namespace imp::arm_emulator
