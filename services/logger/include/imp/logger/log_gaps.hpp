#pragma once
// What the logger lost of each imp/log sender: every LogRecord carries its sender's seq (1, 2,
// 3... per writing process, idl/imp.idl), so a jump from 7 to 10 is 2 records that never
// reached the logger (a flood, a lossy link). LogGapTracker counts them per service_id in a
// bounded table; LossWarnings turns new losses into at most one warning line per interval.
// No DDS here: imp-logger (main.cpp) feeds it what it takes from imp/log (docs/logger.md).

#include <chrono>
#include <cstdint>
#include <list>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace imp::logger {

class LogGapTracker {
 public:
  /// At most `max_senders` senders are tracked; past that, the one heard from least recently
  /// is forgotten (its losses stay in lost(); a later record of it starts it afresh), so a
  /// rogue inventing service ids costs bounded memory.
  explicit LogGapTracker(std::size_t max_senders = 4096);

  /// One record of `sender` numbered `seq`; returns how many of its records this one shows
  /// lost (the gap since its previous record). The first record of a sender is its baseline
  /// (records before it, e.g. sent before the logger started, are not counted). A seq not
  /// above the previous one means the sender restarted (a new process under the same id): a
  /// new baseline, no loss. seq 0: a sender that does not number its records (not tracked).
  std::uint64_t observe(const std::string& sender, std::uint64_t seq);

  std::uint64_t lost() const { return lost_; }                  ///< all senders, since start
  std::uint64_t senders_with_losses() const { return lossy_; }  ///< forgotten ones included
  std::uint64_t unnumbered() const { return unnumbered_; }      ///< records with seq 0
  std::uint64_t restarts() const { return restarts_; }
  std::uint64_t forgotten() const { return forgotten_; }        ///< senders dropped from the table
  std::size_t senders() const { return index_.size(); }         ///< tracked now

  /// The tracked senders with losses, most first (ties by id): {service_id, lost}.
  std::vector<std::pair<std::string, std::uint64_t>> lost_by_sender() const;
  /// Losses found since the last call, most first, and resets them (for LossWarnings).
  std::vector<std::pair<std::string, std::uint64_t>> take_new_losses();
  std::uint64_t new_losses() const { return new_lost_; }

  /// One line for the logger's stop summary: "lost N imp/log record(s) of K sender(s) (gaps in
  /// their seq): ID n, ID n (...)", or "lost 0 imp/log records (...)"; at most `max_named` ids.
  std::string summary(std::size_t max_named = 20) const;

 private:
  struct Sender {
    std::string id;
    std::uint64_t last_seq = 0;
    std::uint64_t lost = 0;
    std::uint64_t new_lost = 0;  ///< since the last take_new_losses()
  };
  std::size_t max_senders_;
  std::list<Sender> lru_;  ///< most recently heard first
  std::unordered_map<std::string, std::list<Sender>::iterator> index_;
  std::uint64_t lost_ = 0, new_lost_ = 0, lossy_ = 0, unnumbered_ = 0, restarts_ = 0,
                forgotten_ = 0;
};

/// At most one warning per `interval` about the losses found since the last one.
class LossWarnings {
 public:
  using Clock = std::chrono::steady_clock;
  explicit LossWarnings(Clock::duration interval = std::chrono::seconds(10),
                        std::size_t max_named = 5)
      : interval_(interval), max_named_(max_named) {}
  /// The warning to log now, if there are new losses and the last warning is `interval` old.
  std::optional<std::string> poll(LogGapTracker& gaps, Clock::time_point now);

 private:
  Clock::duration interval_;
  std::size_t max_named_;
  std::optional<Clock::time_point> last_;
};

}  // namespace imp::logger
