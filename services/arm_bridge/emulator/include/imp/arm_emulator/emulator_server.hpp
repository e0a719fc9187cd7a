#pragma once
// The emulator in real time: an EmulatedBus answering on a pseudo-terminal. One thread: it
// reads instruction packets from the pty master, lets the bus answer them, and writes each
// reply when its last byte would have arrived over the wire (EmulatedBus's timing model).
// Physics is advanced to the present at every packet and at least every 10 ms.

#include "imp/arm_emulator/emulated_bus.hpp"
#include "imp/arm_emulator/pseudo_terminal.hpp"
#include "imp/dynamixel/stream_parser.hpp"

#include <atomic>
#include <mutex>
#include <thread>

namespace imp::arm_emulator {

struct ServerStats {
  std::uint64_t instructions = 0;
  std::uint64_t replies_sent = 0;
  std::uint64_t replies_dropped = 0;   // the pty buffer was full (the host stopped reading)
  imp::dynamixel::ParserStats parser;  // what arrived from the host
};

class EmulatorServer {
 public:
  /// Throws on a bad configuration (std::invalid_argument) or a pty failure (std::runtime_error).
  EmulatorServer(EmulatorConfig config, const std::string& link_path = "");
  ~EmulatorServer();

  /// The path a host opens (the symlink if any).
  const std::string& device_path() const { return pty_.device_path(); }
  const std::string& slave_path() const { return pty_.slave_path(); }

  /// Runs in the calling thread until `stop` is set.
  void run(const std::atomic<bool>& stop);
  /// Or in a thread of its own (tests, benchmarks).
  void start();
  void stop();

  /// Runs f(bus) under the server's lock (run-time fault injection, inspection).
  template <typename F>
  auto with_bus(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    return f(bus_);
  }
  ServerStats stats() const;

 private:
  EmulatedBus bus_;
  PseudoTerminal pty_;
  mutable std::mutex mutex_;
  ServerStats stats_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace imp::arm_emulator
