#pragma once
// The recording: JSON lines, one record per line (docs/logger.md):
//   {"t": <receive time, ns since the Unix epoch>, "topic": "imp/...", "sample": {...}}
// RecordingWriter appends and rotates by size; RecordingReader iterates a file or a rotated set
// and skips (with a warning, never an exception) lines that are not records, such as a last
// line cut short by a crash. Plain files, no DDS.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace imp::logger {

struct Record {
  std::int64_t t = 0;  ///< receive time, ns since the Unix epoch
  std::string topic;
  nlohmann::json sample;
  bool operator==(const Record& o) const {
    return t == o.t && topic == o.topic && sample == o.sample;
  }
};

/// One line of the recording (no trailing newline). Invalid UTF-8 in strings is replaced by
/// U+FFFD rather than failing.
std::string encode_record(const Record& r);

struct RecordingOptions {
  std::string dir = "runs/logs";
  std::uint64_t max_bytes = 64ull << 20;  ///< rotate before a line would take a file past this
  unsigned keep = 10;                     ///< files of one recording kept, the active one included
};

/// "imp-YYYYMMDD-HHMMSS" (local time) of `time_ns`.
std::string recording_stem(std::int64_t time_ns);

/// Writes <dir>/<stem>.jsonl; when the next line would take it past max_bytes (and it holds
/// at least one line), it is rotated logrotate-style: <stem>.jsonl -> <stem>.1.jsonl,
/// .1 -> .2, ..., and the oldest beyond `keep` files is deleted. The active file is always
/// <stem>.jsonl. An existing file of the same name is appended to. Not thread-safe.
class RecordingWriter {
 public:
  /// Creates `dir` if needed. Throws std::invalid_argument (max_bytes or keep 0) and
  /// std::runtime_error (cannot create the directory or open the file, naming it).
  explicit RecordingWriter(RecordingOptions options, std::string stem = "");
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Appends one record (and rotates first if needed). Throws std::runtime_error on I/O errors.
  void write(const Record& r);
  /// Pushes buffered lines to the file.
  void flush();

  const std::string& path() const { return path_; }   ///< the active file
  std::uint64_t records() const { return records_; }  ///< written since construction
  std::uint64_t rotations() const { return rotations_; }

 private:
  void open();
  void rotate();
  std::string part(unsigned i) const;  ///< 0: the active file

  RecordingOptions options_;
  std::string stem_;
  std::string path_;
  std::ofstream out_;
  std::uint64_t size_ = 0;
  std::uint64_t records_ = 0;
  std::uint64_t rotations_ = 0;
};

/// Every existing file of the rotated set `path` belongs to (path may name the active file or
/// any part), oldest first: <stem>.N.jsonl ... <stem>.1.jsonl, <stem>.jsonl.
std::vector<std::string> recording_set(const std::string& path);

/// Reads records in order from one or more files (e.g. recording_set()).
class RecordingReader {
 public:
  explicit RecordingReader(std::vector<std::string> files);
  explicit RecordingReader(const std::string& file)
      : RecordingReader(std::vector<std::string>{file}) {}

  /// The next record; false at the end of the last file. A file that cannot be opened, and a
  /// line that is not a record, add a warning and are skipped.
  bool next(Record& out);
  /// "file:line: why" for everything skipped so far.
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  bool open_next_file();

  std::vector<std::string> files_;
  std::size_t index_ = 0;
  std::ifstream in_;
  std::string current_;
  std::size_t line_ = 0;
  std::vector<std::string> warnings_;
};

/// Reads a whole file (or set) at once; warnings are appended to `warnings` when given.
std::vector<Record> read_recording(const std::vector<std::string>& files,
                                   std::vector<std::string>* warnings = nullptr);

}  // namespace imp::logger
