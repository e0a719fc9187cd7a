#include "link_emulation.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace imp::netns {
namespace {

constexpr std::size_t kIfNameMax = 15;  // IFNAMSIZ - 1

std::string quoted(const std::string& s) { return "'" + s + "'"; }

double parse_number(const std::string& option, const std::string& text, double lo, double hi,
                    const char* what) {
  const std::string message = option + ": expected " + what + ", got " + quoted(text);
  if (text.empty() || text.find_first_not_of("0123456789.") != std::string::npos) {
    throw OptionError(message);
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v) || v < lo || v > hi) {
    throw OptionError(message);
  }
  return v;
}

std::uint64_t parse_unsigned(const std::string& option, const std::string& text, std::uint64_t lo,
                             std::uint64_t hi, const char* what) {
  const std::string message = option + ": expected " + what + ", got " + quoted(text);
  if (text.empty() || text.size() > 20 ||
      text.find_first_not_of("0123456789") != std::string::npos) {
    throw OptionError(message);
  }
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (errno != 0 || end != text.c_str() + text.size() || v < lo || v > hi) {
    throw OptionError(message);
  }
  return v;
}

std::string parse_interface(const std::string& option, const std::string& text) {
  if (text.empty() || text.size() > kIfNameMax || text == "." || text == ".." ||
      text.find_first_of("/: \t\n") != std::string::npos) {
    throw OptionError(option +
                      ": expected an interface name (1 to 15 characters, no '/', ':' or "
                      "space), got " +
                      quoted(text));
  }
  return text;
}

}  // namespace

std::string usage() {
  return "imp-link-emulator: forwards Ethernet frames between two interfaces (AF_PACKET raw\n"
         "sockets, both promiscuous) with a constant delay and random loss each way.\n"
         "\n"
         "  imp-link-emulator --a IF --b IF --delay-ms N --loss PCT [--seed S] [--limit N]\n"
         "                    [--max-seconds T]\n"
         "\n"
         "  --a IF, --b IF     the two interfaces (distinct; root or CAP_NET_RAW)\n"
         "  --delay-ms N       one-way delay in milliseconds, each way (0..600000, decimals "
         "allowed)\n"
         "  --loss PCT         percentage of frames lost, each way (0..100)\n"
         "  --seed S           seed of the loss's random numbers (default 1)\n"
         "  --limit N          frames held per direction; more are dropped (default 10000)\n"
         "  --max-seconds T    stops by itself after T seconds (default 3600)\n"
         "  --help             this text\n"
         "\n"
         "Frames it sends itself (PACKET_OUTGOING) are not forwarded back. SIGUSR1 prints the\n"
         "counters; SIGTERM, SIGINT, the time limit or an interface that disappears or goes down\n"
         "print them and exit 0. Exit 2: a bad option; exit 1: a socket that cannot be opened.\n";
}

EmulatorOptions parse_options(const std::vector<std::string>& args) {
  EmulatorOptions o;
  bool have_a = false, have_b = false, have_delay = false, have_loss = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string name = args[i], value;
    bool inline_value = false;
    if (name.rfind("--", 0) == 0) {
      const auto eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
    }
    if (name == "--help" || name == "-h") {
      if (inline_value) throw OptionError("--help takes no value");
      o.help = true;
      continue;
    }
    static const char* const kWithValue[] = {"--a",    "--b",     "--delay-ms",   "--loss",
                                             "--seed", "--limit", "--max-seconds"};
    bool known = false;
    for (const char* k : kWithValue) known = known || name == k;
    if (!known) throw OptionError("unknown option " + quoted(args[i]) + " (see --help)");
    if (!inline_value) {
      if (i + 1 >= args.size()) throw OptionError(name + ": missing value");
      value = args[++i];
    }
    if (name == "--a") {
      o.a = parse_interface(name, value);
      have_a = true;
    } else if (name == "--b") {
      o.b = parse_interface(name, value);
      have_b = true;
    } else if (name == "--delay-ms") {
      const double ms = parse_number(name, value, 0, 600000, "milliseconds 0..600000");
      o.delay_ns = static_cast<std::int64_t>(std::llround(ms * 1e6));
      have_delay = true;
    } else if (name == "--loss") {
      o.loss_pct = parse_number(name, value, 0, 100, "a percentage 0..100");
      have_loss = true;
    } else if (name == "--seed") {
      o.seed = parse_unsigned(name, value, 0, UINT64_MAX, "an unsigned 64-bit integer");
    } else if (name == "--limit") {
      o.limit = static_cast<std::size_t>(
          parse_unsigned(name, value, 1, 10000000, "a number of frames 1..10000000"));
    } else {
      o.max_seconds = parse_number(name, value, 0, 31536000, "seconds 0..31536000 (> 0)");
      if (!(o.max_seconds > 0)) {
        throw OptionError(name + ": expected seconds 0..31536000 (> 0), got " + quoted(value));
      }
    }
  }
  if (o.help) return o;
  if (!have_a) throw OptionError("--a: missing (the first interface)");
  if (!have_b) throw OptionError("--b: missing (the second interface)");
  if (!have_delay) throw OptionError("--delay-ms: missing (0 for none)");
  if (!have_loss) throw OptionError("--loss: missing (0 for none)");
  if (o.a == o.b) throw OptionError("--b: must differ from --a (both are " + quoted(o.a) + ")");
  return o;
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

Rng::Rng(std::uint64_t seed) {
  std::uint64_t s = seed;
  state_ = splitmix64(s);
  if (state_ == 0) state_ = 0x9E3779B97F4A7C15ULL;  // xorshift's one fixed point
}

std::uint64_t Rng::next() {
  state_ ^= state_ >> 12;
  state_ ^= state_ << 25;
  state_ ^= state_ >> 27;
  return state_ * 0x2545F4914F6CDD1DULL;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

DelayLine::DelayLine(std::int64_t delay_ns, double loss_pct, std::size_t limit, std::uint64_t seed,
                     std::uint64_t stream)
    : delay_ns_(delay_ns),
      loss_(loss_pct / 100.0),
      limit_(limit),
      rng_(seed ^ (stream * 0xD1B54A32D192ED03ULL)) {}

Verdict DelayLine::offer(std::int64_t now_ns, const std::uint8_t* data, std::size_t size) {
  ++counters_.received;
  // Loss first: the link loses a frame whether or not the queue has room for it. 100 % loses
  // all; 0 % none (uniform() is in [0, 1)).
  if (loss_ > 0 && rng_.uniform() < loss_) {
    ++counters_.dropped_loss;
    return Verdict::dropped_loss;
  }
  if (queue_.size() >= limit_) {
    ++counters_.dropped_limit;
    return Verdict::dropped_limit;
  }
  queue_.push_back(Frame{now_ns + delay_ns_, std::vector<std::uint8_t>(data, data + size)});
  return Verdict::queued;
}

std::optional<std::int64_t> DelayLine::next_release_ns() const {
  if (queue_.empty()) return std::nullopt;
  return queue_.front().release_ns;
}

bool DelayLine::due(std::int64_t now_ns) const {
  return !queue_.empty() && queue_.front().release_ns <= now_ns;
}

void DelayLine::pop(bool sent) {
  if (sent) ++counters_.forwarded;
  queue_.pop_front();
}

std::string format_counters(const std::string& name, const DelayLine& line) {
  const DirectionCounters& c = line.counters();
  std::ostringstream s;
  s << name << " forwarded=" << c.forwarded << " dropped-loss=" << c.dropped_loss
    << " dropped-limit=" << c.dropped_limit << " dropped-socket=" << c.dropped_socket
    << " send-errors=" << c.send_errors << " too-big=" << c.too_big << " queued=" << line.size();
  return s.str();
}

}  // namespace imp::netns
