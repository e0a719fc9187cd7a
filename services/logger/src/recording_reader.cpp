#include "imp/logger/recording.hpp"

#include "recording_names.hpp"

#include "imp/common/input_limits.hpp"
#include "imp/common/json_config.hpp"
#include "imp/common/regular_file.hpp"

#include <cctype>
#include <filesystem>
#include <system_error>

namespace imp::logger {

namespace fs = std::filesystem;

namespace detail {

// One line of at most kMaxRecordingLineBytes: a longer one is read to its end without being
// kept (too_long). `complete`: it ended with a newline. False at the end of the file.
bool read_bounded_line(std::istream& in, std::string& line, bool& complete, bool& too_long) {
  line.clear();
  complete = false;
  too_long = false;
  std::streambuf* buf = in.rdbuf();
  bool any = false;
  for (;;) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return any;
    }
    any = true;
    if (c == '\n') {
      complete = true;
      return true;
    }
    if (too_long) continue;
    if (line.size() < limits::kMaxRecordingLineBytes) {
      line.push_back(static_cast<char>(c));
    } else {
      too_long = true;
      line.clear();
      line.shrink_to_fit();
    }
  }
}

}  // namespace detail

std::vector<std::string> recording_set(const std::string& path) {
  return detail::recording_parts(path, ".jsonl");
}

RecordingReader::RecordingReader(std::vector<std::string> files) : files_(std::move(files)) {}

bool RecordingReader::open_next_file() {
  while (index_ < files_.size()) {
    current_ = files_[index_++];
    in_.close();
    in_.clear();
    // A FIFO or a device would block the open or never end.
    const std::string why = files::not_regular_reason(current_);
    if (!why.empty() && why != "missing") {
      warnings_.push_back(current_ + ": not a regular file (" + why + "), skipped");
      continue;
    }
    in_.open(current_, std::ios::in | std::ios::binary);
    line_ = 0;
    if (in_) return true;
    warnings_.push_back(current_ + ": cannot open it, skipped");
  }
  return false;
}

bool RecordingReader::next(Record& out) {
  for (;;) {
    if (!in_.is_open() || !in_) {
      if (!open_next_file()) return false;
    }
    std::string line;
    bool complete = false;
    bool too_long = false;
    if (!detail::read_bounded_line(in_, line, complete, too_long)) {
      in_.close();
      continue;
    }
    ++line_;
    const std::string where = current_ + ":" + std::to_string(line_) + ": ";
    if (too_long) {
      warnings_.push_back(where + "longer than " + std::to_string(limits::kMaxRecordingLineBytes) +
                          " bytes, skipped");
      continue;
    }
    if (line.empty()) continue;
    // The project's one JSON reading path: bounded depth (200000 levels overflowed the stack
    // here), numbers within the double range, no duplicate keys.
    nlohmann::json j;
    try {
      j = config::parse_json_text(line, current_ + ":" + std::to_string(line_));
    } catch (const config::ConfigError& e) {
      // e.what() starts with the origin given above, which `where` already says.
      const std::string origin = current_ + ":" + std::to_string(line_) + ": ";
      std::string why = e.what();
      if (why.rfind(origin, 0) == 0) why = why.substr(origin.size());
      warnings_.push_back(where + (complete ? "not JSON: " + why + ", skipped"
                                            : std::string("truncated last line (no newline), skipped")));
      continue;
    }
    const auto t = j.find("t");
    const auto topic = j.find("topic");
    const auto sample = j.find("sample");
    if (!j.is_object() || t == j.end() || !t->is_number_integer() || topic == j.end() ||
        !topic->is_string() || sample == j.end() || !sample->is_object()) {
      warnings_.push_back(
          where + "expected {\"t\": integer, \"topic\": string, \"sample\": object}, skipped");
      continue;
    }
    out.t = t->get<std::int64_t>();
    out.topic = topic->get<std::string>();
    out.sample = std::move(*sample);
    return true;
  }
}

std::vector<Record> read_recording(const std::vector<std::string>& files,
                                   std::vector<std::string>* warnings) {
  RecordingReader reader(files);
  std::vector<Record> out;
  Record r;
  while (reader.next(r)) out.push_back(r);
  if (warnings)
    warnings->insert(warnings->end(), reader.warnings().begin(), reader.warnings().end());
  return out;
}

}  // namespace imp::logger
