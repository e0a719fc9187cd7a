#pragma once
// Reads an MCAP file's messages in file order by scanning its data section (schemas, channels,
// chunks and loose messages), so a file without summary and footer — its writer killed — is
// read up to its last complete record. Every size read from the file is checked against what
// is left of the file before anything is allocated; problems end the scan with a warning
// naming the file and byte offset, never with an exception or a crash. Plain files, no DDS.

#include <cstdint>
#include <fstream>
#include <deque>
#include <map>
#include <string>
#include <vector>

namespace imp::logger {

struct McapMessage {
  std::uint16_t channel_id = 0;
  std::string topic;
  std::string message_encoding;  ///< e.g. "cdr"
  std::string schema_name;       ///< e.g. "imp::msg::EpisodeResult"; empty: no schema
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;  ///< ns (imp-logger: receive time since the Unix epoch)
  std::uint64_t publish_time = 0;
  std::vector<std::uint8_t> data;
};

/// True when `path` starts with the MCAP magic.
bool is_mcap_file(const std::string& path);

class McapReader {
 public:
  /// Throws std::runtime_error naming the file when it cannot be opened or is not MCAP.
  explicit McapReader(const std::string& path);
  /// The next message; false at the end of the data (or where the scan had to stop).
  bool next(McapMessage& out);
  /// "file: byte N: why" for what was skipped or where the scan stopped.
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// True once the footer and closing magic were read: the file was finished by its writer.
  bool complete() const { return complete_; }

 private:
  struct Channel {
    std::string topic, encoding;
    std::uint16_t schema_id = 0;
  };
  bool read_record();  ///< false: stop
  /// Handles one record's content; `in_chunk` for records inside a chunk.
  bool handle(std::uint8_t op, const std::string& content, std::uint64_t at, bool in_chunk);
  bool handle_chunk(const std::string& content, std::uint64_t at);
  void warn(std::uint64_t at, const std::string& why);

  std::string path_;
  std::ifstream in_;
  std::uint64_t size_ = 0, offset_ = 0;
  bool done_ = false, complete_ = false;
  std::map<std::uint16_t, std::string> schemas_;  ///< id -> name
  std::map<std::uint16_t, Channel> channels_;
  std::deque<McapMessage> pending_;
  std::vector<std::string> warnings_;
};

}  // namespace imp::logger
