#include "imp/logger/mcap_recording.hpp"

#include "recording_names.hpp"

#include "imp/logger/topic_types.hpp"

#include <filesystem>
#include <map>
#include <stdexcept>
#include <system_error>

namespace imp::logger {

namespace fs = std::filesystem;

namespace {

const char* qos_name(TopicQos q) {
  switch (q) {
    case TopicQos::state: return "state";
    case TopicQos::stream: return "stream";
    case TopicQos::log: return "log";
    case TopicQos::sample: return "sample";
    case TopicQos::command: return "command";
  }
  return "?";
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

McapRecorder::McapRecorder(McapRecordingOptions options, std::string stem)
    : options_(std::move(options)), stem_(std::move(stem)) {
  if (options_.keep == 0) throw std::invalid_argument("keep: expected >= 1, got 0");
  if (!(options_.max_seconds >= 0))
    throw std::invalid_argument("max-seconds: expected >= 0");
  if (!(options_.chunk_ms > 0)) throw std::invalid_argument("chunk-ms: expected > 0");
  if (options_.chunk.max_chunk_bytes == 0)
    throw std::invalid_argument("chunk-bytes: expected > 0, got 0");
  if (stem_.empty()) stem_ = recording_stem(now_ns());
  std::error_code ec;
  fs::create_directories(options_.dir, ec);
  if (ec || !fs::is_directory(options_.dir)) {
    throw std::runtime_error("recording directory " + options_.dir + ": cannot create it (" +
                             (ec ? ec.message() : std::string("not a directory")) + ")");
  }
  for_each_topic([&](const TopicInfo& info, auto) { topics_.push_back(info.topic); });
  counts_.assign(topics_.size(), 0);
  sequences_.assign(topics_.size(), 0);
  path_ = part(0);
  // A recording never appends to an older file of the same name (an MCAP file is finished
  // once): that one is rotated away first.
  if (fs::exists(path_)) rotate();
  else open();
}

std::string McapRecorder::part(unsigned i) const {
  return (fs::path(options_.dir) / detail::part_name(stem_, i, ".mcap")).string();
}

void McapRecorder::open() {
  writer_ = std::make_unique<McapWriter>(path_, "", options_.library, options_.chunk);
  channel_ids_.assign(topics_.size(), 0);
  schema_ids_.clear();
  writer_->close_chunk();  // flushes the header
  opened_ = std::chrono::steady_clock::now();
  chunk_open_ = false;
}

std::uint16_t McapRecorder::channel(std::size_t topic_index) {
  if (channel_ids_[topic_index] != 0) return channel_ids_[topic_index];
  // A topic's schema and channel go into the file before its first message (and so before
  // the chunk that holds it): topics nobody published cost nothing.
  std::size_t i = 0;
  for_each_topic([&](const TopicInfo& info, auto tag) {
    if (i++ != topic_index) return;
    typename decltype(tag)::pubsub type;
    const std::string name = type.getName();
    auto it = schema_ids_.find(name);
    if (it == schema_ids_.end())
      it = schema_ids_.emplace(name, writer_->add_schema(name, "omgidl", schema_text(info.idl)))
               .first;
    channel_ids_[topic_index] =
        writer_->add_channel(info.topic, it->second, "cdr", {{"qos", qos_name(info.qos)}});
  });
  return channel_ids_[topic_index];
}

void McapRecorder::rotate() {
  if (writer_) writer_->finish();
  writer_.reset();
  detail::shift_parts(options_.dir, stem_, ".mcap", options_.keep);
  std::error_code ec;
  if (fs::exists(path_)) fs::remove(path_, ec);  // keep 1: started afresh
  ++rotations_;
  open();
}

void McapRecorder::write(std::size_t topic_index, std::int64_t t,
                         const std::vector<std::uint8_t>& cdr) {
  if (!writer_) throw std::logic_error("recording " + path_ + ": written after finish");
  if (topic_index >= topics_.size())
    throw std::invalid_argument("mcap recording: no topic number " + std::to_string(topic_index));
  if (options_.max_bytes > 0 && writer_->messages() > 0 &&
      writer_->bytes() + cdr.size() > options_.max_bytes) {
    rotate();
  }
  const auto time = static_cast<std::uint64_t>(t < 0 ? 0 : t);
  const std::uint64_t chunks_before = writer_->chunks();
  writer_->write(channel(topic_index), ++sequences_[topic_index], time, time, cdr.data(),
                 cdr.size());
  // A new chunk began with this message (the first, or the previous one filled up): its
  // age counts from now.
  if (!chunk_open_ || writer_->chunks() != chunks_before) {
    chunk_open_ = true;
    chunk_opened_ = std::chrono::steady_clock::now();
  }
  ++counts_[topic_index];
  ++records_;
}

void McapRecorder::tick() {
  if (!writer_) return;
  const auto now = std::chrono::steady_clock::now();
  if (chunk_open_ && std::chrono::duration<double, std::milli>(now - chunk_opened_).count() >=
                         options_.chunk_ms) {
    flush();
  }
  if (options_.max_seconds > 0 &&
      std::chrono::duration<double>(now - opened_).count() >= options_.max_seconds &&
      writer_->messages() > 0) {
    rotate();
  }
}

void McapRecorder::flush() {
  if (!writer_) return;
  writer_->close_chunk();
  chunk_open_ = false;
}

void McapRecorder::finish() {
  if (writer_) writer_->finish();
  writer_.reset();
}

std::vector<std::string> mcap_recording_set(const std::string& path) {
  return detail::recording_parts(path, ".mcap");
}

McapRecordingReader::McapRecordingReader(std::vector<std::string> files)
    : files_(std::move(files)) {}

void McapRecordingReader::take_reader_warnings() {
  if (!reader_) return;
  for (; reader_warnings_ < reader_->warnings().size(); ++reader_warnings_)
    warnings_.push_back(reader_->warnings()[reader_warnings_]);
}

bool McapRecordingReader::next(Record& out) {
  for (;;) {
    if (!reader_) {
      if (index_ >= files_.size()) return false;
      try {
        reader_ = std::make_unique<McapReader>(files_[index_++]);
        reader_warnings_ = 0;
      } catch (const std::exception& e) {
        warnings_.push_back(e.what());
        continue;
      }
    }
    McapMessage m;
    const bool got = reader_->next(m);
    take_reader_warnings();
    if (!got) {
      reader_.reset();
      continue;
    }
    if (m.message_encoding != "cdr") {
      warnings_.push_back(files_[index_ - 1] + ": a message on " + m.topic + " encoded as '" +
                          m.message_encoding + "' (expected cdr): skipped");
      continue;
    }
    try {
      out.sample = decode_cdr_json(m.schema_name, m.data.data(), m.data.size());
    } catch (const std::exception& e) {
      warnings_.push_back(files_[index_ - 1] + ": message " + std::to_string(m.sequence) +
                          " on " + m.topic + ": " + e.what() + ": skipped");
      continue;
    }
    out.t = static_cast<std::int64_t>(m.log_time);
    out.topic = m.topic;
    return true;
  }
}

}  // namespace imp::logger
