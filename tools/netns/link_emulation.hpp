#pragma once
// The logic of imp-link-emulator (tools/netns/link_emulator.cpp) that needs no socket: its
// options, the seeded random numbers of the loss, and one direction's delay line (a FIFO of
// frames, each released at its arrival time + the delay, lost or refused over the limit on
// arrival). Times are nanoseconds of a monotonic clock, given by the caller.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace imp::netns {

struct EmulatorOptions {
  std::string a;              // --a IF
  std::string b;              // --b IF
  std::int64_t delay_ns = 0;  // --delay-ms N (decimal allowed), each way
  double loss_pct = 0;        // --loss PCT, 0..100, each way
  std::uint64_t seed = 1;     // --seed S
  std::size_t limit = 10000;  // --limit N frames queued per direction
  double max_seconds = 3600;  // --max-seconds T: stops by itself after T s
  bool help = false;          // --help
};

// A bad command line; what() names the option (the main prints it and exits 2).
class OptionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// args: the command line without the program name. "--opt value" and "--opt=value".
EmulatorOptions parse_options(const std::vector<std::string>& args);
std::string usage();

// splitmix64 (seeds) and xorshift64* (the stream): deterministic for a seed.
std::uint64_t splitmix64(std::uint64_t& state);
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t next();
  double uniform();  // [0, 1), 53 bits
 private:
  std::uint64_t state_;
};

struct DirectionCounters {
  std::uint64_t received = 0;        // frames offered to the line
  std::uint64_t forwarded = 0;       // sent on the other interface
  std::uint64_t dropped_loss = 0;    // lost on purpose (--loss)
  std::uint64_t dropped_limit = 0;   // queue full (--limit)
  std::uint64_t send_errors = 0;     // the kernel refused the send (counted by the caller)
  std::uint64_t too_big = 0;         // over the buffer (counted by the caller)
  std::uint64_t dropped_socket = 0;  // the kernel dropped them before they were read: the
                                     // receive buffer was full (PACKET_STATISTICS, by the caller)
};

enum class Verdict { queued, dropped_loss, dropped_limit };

struct Frame {
  std::int64_t release_ns;
  std::vector<std::uint8_t> bytes;
};

// One direction: a frame that arrives at t leaves at t + delay, in arrival order (the delay is
// constant, so a FIFO is ordered by release time).
class DelayLine {
 public:
  // stream: tells the directions apart (each has its own random numbers from one seed).
  DelayLine(std::int64_t delay_ns, double loss_pct, std::size_t limit, std::uint64_t seed,
            std::uint64_t stream);
  // A frame arrived at now_ns: lost (loss is decided first), refused (queue full) or queued.
  Verdict offer(std::int64_t now_ns, const std::uint8_t* data, std::size_t size);
  // The release time of the oldest frame, none when empty.
  std::optional<std::int64_t> next_release_ns() const;
  bool due(std::int64_t now_ns) const;
  const Frame& front() const { return queue_.front(); }
  // Removes the front frame (after sending it); counts it forwarded when sent.
  void pop(bool sent);
  std::size_t size() const { return queue_.size(); }
  DirectionCounters& counters() { return counters_; }
  const DirectionCounters& counters() const { return counters_; }

 private:
  std::int64_t delay_ns_;
  double loss_;  // probability 0..1
  std::size_t limit_;
  Rng rng_;
  std::deque<Frame> queue_;
  DirectionCounters counters_;
};

// "NAME forwarded=.. dropped-loss=.. dropped-limit=.. dropped-socket=.. send-errors=.. too-big=..
// queued=.."
std::string format_counters(const std::string& name, const DelayLine& line);

}  // namespace imp::netns
