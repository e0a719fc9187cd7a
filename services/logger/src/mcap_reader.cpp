#include "imp/logger/mcap_reader.hpp"

#include "imp/common/regular_file.hpp"
#include "imp/logger/mcap_writer.hpp"
#include "mcap_format.hpp"

#include <zstd.h>

#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace imp::logger {

namespace {

/// The largest chunk a reader decompresses (a chunk of imp-logger holds about 1 MiB).
constexpr std::uint64_t max_uncompressed_chunk = 1ull << 30;

/// Bounds-checked reads from one record's content; any overrun sets `bad`.
struct Cursor {
  const unsigned char* p;
  std::size_t left;
  bool bad = false;
  template <class T>
  T num() {
    if (left < sizeof(T)) {
      bad = true;
      left = 0;
      return 0;
    }
    const T v = mcap::get_le<T>(p);
    p += sizeof(T);
    left -= sizeof(T);
    return v;
  }
  std::string bytes(std::uint64_t n) {
    if (n > left) {
      bad = true;
      left = 0;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(p), n);
    p += n;
    left -= n;
    return s;
  }
  std::string str() { return bytes(num<std::uint32_t>()); }
};

std::string hex(std::uint8_t op) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02X", op);
  return b;
}

// The file as a stream, once it is known to be a regular file: an ifstream on a FIFO blocks
// in the open until a writer comes, and a device never ends.
std::ifstream open_regular(const std::string& path) {
  const std::string why = files::not_regular_reason(path);
  if (why == "missing") throw std::runtime_error(path + ": cannot open it (no such file)");
  if (!why.empty()) throw std::runtime_error(path + ": not a regular file (" + why + ")");
  return std::ifstream(path, std::ios::binary);
}

}  // namespace

bool is_mcap_file(const std::string& path) {
  if (!files::not_regular_reason(path).empty()) return false;  // a FIFO would block the open
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  return in.read(head, 8) && std::memcmp(head, mcap::magic, 8) == 0;
}

McapReader::McapReader(const std::string& path) : path_(path), in_(open_regular(path)) {
  if (!in_) throw std::runtime_error(path + ": cannot open it");
  std::error_code ec;
  size_ = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot read its size (" + ec.message() + ")");
  char head[8] = {};
  if (!in_.read(head, 8) || std::memcmp(head, mcap::magic, 8) != 0)
    throw std::runtime_error(path + ": not an MCAP file (no MCAP magic at its start)");
  offset_ = 8;
}

void McapReader::warn(std::uint64_t at, const std::string& why) {
  warnings_.push_back(path_ + ": byte " + std::to_string(at) + ": " + why);
}

bool McapReader::next(McapMessage& out) {
  while (pending_.empty()) {
    if (done_ || !read_record()) {
      done_ = true;
      return false;
    }
  }
  out = std::move(pending_.front());
  pending_.pop_front();
  return true;
}

bool McapReader::read_record() {
  const std::uint64_t at = offset_;
  if (size_ - offset_ < 9) {
    if (size_ != offset_)
      warn(at, "file ends inside a record header (still being written, or its writer was "
               "stopped before finishing it): read up to here");
    else
      warn(at, "file ends without Data End and footer (still being written, or its writer was "
               "stopped before finishing it): read up to here");
    return false;
  }
  unsigned char head[9];
  if (!in_.read(reinterpret_cast<char*>(head), 9)) {
    warn(at, "read failed");
    return false;
  }
  const std::uint8_t op = head[0];
  const auto length = mcap::get_le<std::uint64_t>(head + 1);
  if (op == 0) {
    warn(at, "record opcode 0x00 (not a record): the file is damaged here, reading stops");
    return false;
  }
  if (length > size_ - offset_ - 9) {
    warn(at, "record " + hex(op) + " of " + std::to_string(length) + " bytes but only " +
                 std::to_string(size_ - offset_ - 9) +
                 " left: cut short (still being written, or its writer was stopped), read up to "
                 "here");
    return false;
  }
  std::string content(length, '\0');
  if (length > 0 && !in_.read(content.data(), static_cast<std::streamsize>(length))) {
    warn(at, "read failed");
    return false;
  }
  offset_ += 9 + length;
  if (op == mcap::data_end) {
    // The summary repeats what the data section held; the footer says the file is complete.
    char tail[8] = {};
    complete_ = size_ >= offset_ + 8 && in_.seekg(static_cast<std::streamoff>(size_ - 8)) &&
                in_.read(tail, 8) && std::memcmp(tail, mcap::magic, 8) == 0;
    if (!complete_) warn(offset_, "Data End is not followed by a footer and the closing magic");
    return false;
  }
  return handle(op, content, at, false);
}

bool McapReader::handle(std::uint8_t op, const std::string& content, std::uint64_t at,
                        bool in_chunk) {
  Cursor c{reinterpret_cast<const unsigned char*>(content.data()), content.size()};
  switch (op) {
    case mcap::header:
    case mcap::message_index:
    case mcap::chunk_index:
    case mcap::statistics:
    case mcap::summary_offset:
      return true;
    case mcap::schema: {
      const auto id = c.num<std::uint16_t>();
      std::string name = c.str();
      if (c.bad || id == 0) {
        warn(at, "malformed Schema record: skipped");
        return true;
      }
      schemas_[id] = std::move(name);
      return true;
    }
    case mcap::channel: {
      const auto id = c.num<std::uint16_t>();
      Channel ch;
      ch.schema_id = c.num<std::uint16_t>();
      ch.topic = c.str();
      ch.encoding = c.str();
      if (c.bad) {
        warn(at, "malformed Channel record: skipped");
        return true;
      }
      channels_[id] = std::move(ch);
      return true;
    }
    case mcap::message: {
      McapMessage m;
      m.channel_id = c.num<std::uint16_t>();
      m.sequence = c.num<std::uint32_t>();
      m.log_time = c.num<std::uint64_t>();
      m.publish_time = c.num<std::uint64_t>();
      if (c.bad) {
        warn(at, "Message record shorter than its fixed fields: skipped");
        return true;
      }
      const auto ch = channels_.find(m.channel_id);
      if (ch == channels_.end()) {
        warn(at, "Message on channel " + std::to_string(m.channel_id) +
                     ", which no Channel record before it defines: skipped");
        return true;
      }
      m.topic = ch->second.topic;
      m.message_encoding = ch->second.encoding;
      const auto s = schemas_.find(ch->second.schema_id);
      if (s != schemas_.end()) m.schema_name = s->second;
      m.data.assign(c.p, c.p + c.left);
      pending_.push_back(std::move(m));
      return true;
    }
    case mcap::chunk:
      if (in_chunk) {
        warn(at, "a chunk inside a chunk: skipped");
        return true;
      }
      return handle_chunk(content, at);
    case mcap::footer:
      warn(at, "footer before Data End: reading stops");
      return false;
    default:
      return true;  // attachments, metadata and extension records: not needed here
  }
}

bool McapReader::handle_chunk(const std::string& content, std::uint64_t at) {
  Cursor c{reinterpret_cast<const unsigned char*>(content.data()), content.size()};
  c.num<std::uint64_t>();  // start time
  c.num<std::uint64_t>();  // end time
  const auto uncompressed_size = c.num<std::uint64_t>();
  const auto crc = c.num<std::uint32_t>();
  const std::string compression = c.str();
  const auto records_size = c.num<std::uint64_t>();
  if (c.bad || records_size != c.left) {
    warn(at, "malformed Chunk record (its records field does not fill it): skipped");
    return true;
  }
  if (uncompressed_size > max_uncompressed_chunk) {
    warn(at, "Chunk of " + std::to_string(uncompressed_size) + " bytes uncompressed (more than " +
                 std::to_string(max_uncompressed_chunk) + "): skipped");
    return true;
  }
  std::string records;
  if (compression.empty()) {
    records.assign(reinterpret_cast<const char*>(c.p), c.left);
  } else if (compression == "zstd") {
    records.resize(uncompressed_size);
    const std::size_t n = ZSTD_decompress(records.data(), records.size(), c.p, c.left);
    if (ZSTD_isError(n)) {
      warn(at, std::string("Chunk does not decompress (zstd: ") + ZSTD_getErrorName(n) +
                   "): skipped");
      return true;
    }
    records.resize(n);
  } else {
    warn(at, "Chunk compressed with '" + compression + "' (this reader knows zstd): skipped");
    return true;
  }
  if (records.size() != uncompressed_size) {
    warn(at, "Chunk holds " + std::to_string(records.size()) + " bytes, its header says " +
                 std::to_string(uncompressed_size) + ": skipped");
    return true;
  }
  if (crc != 0 && crc32_update(0, records.data(), records.size()) != crc) {
    warn(at, "Chunk CRC mismatch: skipped");
    return true;
  }
  std::size_t pos = 0;
  while (pos < records.size()) {
    if (records.size() - pos < 9) {
      warn(at, "Chunk ends inside a record header: the rest of the chunk skipped");
      break;
    }
    const auto* p = reinterpret_cast<const unsigned char*>(records.data() + pos);
    const std::uint8_t op = p[0];
    const auto length = mcap::get_le<std::uint64_t>(p + 1);
    if (length > records.size() - pos - 9) {
      warn(at, "a record in the Chunk overruns it: the rest of the chunk skipped");
      break;
    }
    if (!handle(op, records.substr(pos + 9, length), at, true)) return false;
    pos += 9 + length;
  }
  return true;
}

}  // namespace imp::logger
