#pragma once
// The MCAP recording of imp-logger (docs/logger.md): one channel per topic of for_each_topic()
// (topic_types.hpp), message encoding "cdr", schemas "omgidl" holding the IDL text of idl/.
// McapRecorder writes <dir>/<stem>.mcap, closes a chunk every `chunk_ms` (or at
// `max_chunk_bytes`), and rotates by size and/or age logrotate-style (<stem>.mcap ->
// <stem>.1.mcap -> ...), each part a complete MCAP file of its own. McapRecordingReader turns
// one or more recordings back into Records (recording.hpp), decoding the CDR with the type
// supports. Plain files, no DDS.

#include "imp/logger/mcap_reader.hpp"
#include "imp/logger/mcap_writer.hpp"
#include "imp/logger/recording.hpp"

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace imp::logger {

struct McapRecordingOptions {
  std::string dir = "runs/logs";
  std::uint64_t max_bytes = 64ull << 20;  ///< rotate once a file holds this much (0: never)
  double max_seconds = 0;                 ///< rotate a file this old (0: never)
  unsigned keep = 10;                     ///< files of one recording kept, the active one included
  double chunk_ms = 500;                  ///< close a chunk this old (what kill -9 can lose)
  McapChunkOptions chunk;
  std::string library = "imp-logger";     ///< the Header's library field
};

class McapRecorder {
 public:
  /// Creates `dir` if needed. Throws std::invalid_argument (bad options) and
  /// std::runtime_error (cannot create the directory or the file, naming it).
  explicit McapRecorder(McapRecordingOptions options, std::string stem = "");
  McapRecorder(const McapRecorder&) = delete;
  McapRecorder& operator=(const McapRecorder&) = delete;

  /// One message of topic number `topic_index` (for_each_topic's order), received at `t` (ns
  /// since the Unix epoch), as CDR bytes.
  void write(std::size_t topic_index, std::int64_t t, const std::vector<std::uint8_t>& cdr);
  /// Closes the chunk when it is `chunk_ms` old and rotates a file `max_seconds` old; call it
  /// often (the logger does after each pass).
  void tick();
  /// Closes the chunk now (flushed to the kernel).
  void flush();
  /// Finishes the active file (summary, footer); nothing can be written afterwards.
  void finish();

  const std::string& path() const { return path_; }
  std::uint64_t records() const { return records_; }
  std::uint64_t rotations() const { return rotations_; }
  /// Messages per topic, for_each_topic's order (since construction).
  const std::vector<std::uint64_t>& counts() const { return counts_; }
  const std::vector<std::string>& topics() const { return topics_; }

 private:
  void open();
  void rotate();
  std::uint16_t channel(std::size_t topic_index);  ///< registers it on first use
  std::string part(unsigned i) const;

  McapRecordingOptions options_;
  std::string stem_, path_;
  std::unique_ptr<McapWriter> writer_;
  std::vector<std::string> topics_;
  std::vector<std::uint16_t> channel_ids_;  ///< 0: not in the active file yet
  std::map<std::string, std::uint16_t> schema_ids_;
  std::vector<std::uint64_t> counts_;
  std::vector<std::uint32_t> sequences_;
  std::uint64_t records_ = 0, rotations_ = 0;
  std::chrono::steady_clock::time_point opened_, chunk_opened_;
  bool chunk_open_ = false;
};

/// Every existing file of the rotated MCAP recording `path` belongs to, oldest first:
/// <stem>.N.mcap ... <stem>.1.mcap, <stem>.mcap.
std::vector<std::string> mcap_recording_set(const std::string& path);

/// Reads Records (the sample decoded to JSON) from MCAP files in order. A file that cannot be
/// opened, a damaged or cut-short file, and a message that does not decode add warnings and
/// are skipped; next() never throws for bad input.
class McapRecordingReader {
 public:
  explicit McapRecordingReader(std::vector<std::string> files);
  bool next(Record& out);
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  void take_reader_warnings();
  std::vector<std::string> files_;
  std::size_t index_ = 0;
  std::unique_ptr<McapReader> reader_;
  std::size_t reader_warnings_ = 0;
  std::vector<std::string> warnings_;
};

}  // namespace imp::logger
