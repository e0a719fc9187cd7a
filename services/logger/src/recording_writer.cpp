#include "imp/logger/recording.hpp"

#include "file_error.hpp"
#include "recording_names.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace imp::logger {

namespace fs = std::filesystem;

std::string encode_record(const Record& r) {
  nlohmann::json line{{"t", r.t}, {"topic", r.topic}, {"sample", r.sample}};
  return line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string recording_stem(std::int64_t time_ns) {
  const std::time_t t = static_cast<std::time_t>(time_ns / 1000000000);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[40];
  std::snprintf(buf, sizeof buf, "imp-%04d%02d%02d-%02d%02d%02d", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec);
  return buf;
}

RecordingWriter::RecordingWriter(RecordingOptions options, std::string stem)
    : options_(std::move(options)), stem_(std::move(stem)) {
  if (options_.max_bytes == 0) throw std::invalid_argument("max-bytes: expected > 0, got 0");
  if (options_.keep == 0) throw std::invalid_argument("keep: expected >= 1, got 0");
  if (stem_.empty()) {
    stem_ = recording_stem(std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count());
  }
  std::error_code ec;
  fs::create_directories(options_.dir, ec);
  if (ec || !fs::is_directory(options_.dir)) {
    throw std::runtime_error("recording directory " + options_.dir + ": cannot create it (" +
                             (ec ? ec.message() : std::string("not a directory")) + ")");
  }
  path_ = part(0);
  open();
}

RecordingWriter::~RecordingWriter() {
  if (out_.is_open()) out_.flush();
}

std::string RecordingWriter::part(unsigned i) const {
  return (fs::path(options_.dir) / detail::part_name(stem_, i, ".jsonl")).string();
}

void RecordingWriter::open() {
  errno = 0;  // an ofstream sets no error of its own: what the failed system call left
  out_.open(path_, std::ios::out | std::ios::app | std::ios::binary);
  if (!out_) throw detail::file_error(path_, "cannot open it for writing");
  std::error_code ec;
  const auto existing = fs::file_size(path_, ec);
  size_ = ec ? 0 : existing;
}

void RecordingWriter::rotate() {
  out_.flush();
  out_.close();
  detail::shift_parts(options_.dir, stem_, ".jsonl", options_.keep);
  ++rotations_;
  open();
}

void RecordingWriter::write(const Record& r) {
  const std::string line = encode_record(r) + "\n";
  if (size_ > 0 && size_ + line.size() > options_.max_bytes) rotate();
  errno = 0;
  out_.write(line.data(), static_cast<std::streamsize>(line.size()));
  if (!out_) throw detail::file_error(path_, "write failed");
  size_ += line.size();
  ++records_;
}

void RecordingWriter::flush() {
  errno = 0;
  out_.flush();
  if (!out_) throw detail::file_error(path_, "flush failed");
}

}  // namespace imp::logger
