#pragma once
// The rogue's flooding and hostile-field modes (rogue.cpp is the program; docs/security.md).
//   flood-requests: episode requests at a fixed rate, copied from a real one it has seen
//     (real scene, policy, trajectory and weights, so each costs the worker a real episode),
//     under `learner_ids` spoofed learner ids, addressed to one worker;
//   hostile-fields: typed samples with over-long, out-of-range or control-character fields
//     on every topic of idl/imp.idl and idl/live.idl (and, asked for, a fake worker);
//   flood-logs: log records on imp/log at a fixed rate under `ids` fake service ids
//     ("rogue-log-0", ...), each with its own seq 1, 2, 3... (as a real sender's), one writer
//     per 256 ids (a writer holds at most 256 instances of the log kind);
//   hostile-raw: undecodable or over-sized payloads under every topic's type name. To find
//     which payload hurts: IMP_ROGUE_RAW_ONLY=i sends only the i-th of the list in
//     hostile_raw, IMP_ROGUE_RAW_LEN=n sets the length of its over-long first string (1000);
//     a first string over 255 characters was the one that killed services (endpoints.hpp);
//   hostile-arm: commands, setpoints and e-stops for one arm that are well formed but for one
//     id: an allowed commander's (or operator's, or the arm's) id followed by a NUL and more,
//     or by more characters up to 70 (what a decoder that cuts string<64> would read as the
//     allowed id), and decodable near misses (another commander, the allowed id with a space,
//     upper case, one character short); each otherwise a valid activation towards a target.
//     Written as raw CDR by its own encoder, which it first checks byte for byte against the
//     generated serializer on the allowed ids (report: encoder_matches_generated), and it
//     reports whether the generated decoder refuses each forged payload (decoder_refuses).
// Each fills `report` with what it did and returns when `running()` turns false.

#include "imp/dds/participant.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace imp::rogue {

struct FloodOptions {
  double rate = 10000;           ///< requests per second
  std::uint32_t learner_ids = 1; ///< spoofed learner ids, used in turn
  std::string to;                ///< the worker addressed; empty: that of the first real request
};

struct LogFloodOptions {
  double rate = 10000;      ///< log records per second, all ids together
  std::uint32_t ids = 1;    ///< distinct fake service ids, used in turn
  std::uint32_t message_bytes = 100;  ///< length of each record's message
};

void flood_requests(imp::dds::Node& node, const FloodOptions& options,
                    const std::function<bool()>& running, nlohmann::json& report);
void flood_logs(imp::dds::Node& node, const LogFloodOptions& options,
                const std::function<bool()>& running, nlohmann::json& report);
/// `fake_worker`: also announce a worker "rogue-slots..." with 100000 slots, stamped
/// INT64_MAX, that never answers (measured apart: docs/security.md).
void hostile_fields(imp::dds::Node& node, bool fake_worker, const std::function<bool()>& running,
                    nlohmann::json& report);
void hostile_raw(imp::dds::Node& node, const std::function<bool()>& running,
                 nlohmann::json& report);

struct ArmAttackOptions {
  std::string arm = "omx";               ///< the arm attacked
  std::vector<std::string> allowed;      ///< the bridge's allowed commanders, forged around
  double interval_s = 0.02;              ///< between two samples
};
void hostile_arm(imp::dds::Node& node, const ArmAttackOptions& options,
                 const std::function<bool()>& running, nlohmann::json& report);

}  // namespace imp::rogue
