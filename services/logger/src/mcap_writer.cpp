#include "imp/logger/mcap_writer.hpp"

#include "file_error.hpp"
#include "mcap_format.hpp"

#include <zstd.h>

#include <algorithm>
#include <array>
#include <stdexcept>

namespace imp::logger {

namespace {

using detail::file_error;

std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, const void* data, std::size_t size) {
  static const auto table = make_crc_table();
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

McapWriter::McapWriter(const std::string& path, const std::string& profile,
                       const std::string& library, McapChunkOptions options)
    : path_(path), options_(options) {
  if (options_.zstd_level < 0 || options_.zstd_level > ZSTD_maxCLevel())
    throw std::invalid_argument("zstd level: expected 0.." + std::to_string(ZSTD_maxCLevel()) +
                                ", got " + std::to_string(options_.zstd_level));
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw file_error(path, "cannot open it for writing");
  std::string h;
  mcap::put_string(h, profile);
  mcap::put_string(h, library);
  emit(std::string(mcap::magic, 8) + mcap::record(mcap::header, h));
}

McapWriter::~McapWriter() {
  try {
    finish();
  } catch (...) {
  }
  if (file_) std::fclose(file_);
}

void McapWriter::emit(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw file_error(path_, "write failed");
  data_crc_ = crc32_update(data_crc_, bytes.data(), bytes.size());
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::string c;
  mcap::put_u16(c, id);
  mcap::put_string(c, name);
  mcap::put_string(c, encoding);
  mcap::put_string(c, data);  // u32-prefixed bytes
  schema_records_.push_back(mcap::record(mcap::schema, c));
  emit(schema_records_.back());
  return id;
}

std::uint16_t McapWriter::add_channel(const std::string& topic, std::uint16_t schema_id,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  std::string c;
  mcap::put_u16(c, id);
  mcap::put_u16(c, schema_id);
  mcap::put_string(c, topic);
  mcap::put_string(c, message_encoding);
  std::string map;
  for (const auto& [k, v] : metadata) {
    mcap::put_string(map, k);
    mcap::put_string(map, v);
  }
  mcap::put_string(c, map);  // u32 byte length + entries
  channel_records_.push_back(mcap::record(mcap::channel, c));
  emit(channel_records_.back());
  channel_counts_[id] = 0;
  return id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                       std::uint64_t publish_time, const std::uint8_t* data, std::size_t size) {
  if (finished_) throw std::logic_error("recording file " + path_ + ": written after finish");
  if (channel_id == 0 || channel_id > channel_records_.size())
    throw std::invalid_argument("mcap: unknown channel id " + std::to_string(channel_id));
  if (!chunk_.empty() && chunk_.size() + size + 31 > options_.max_chunk_bytes) close_chunk();
  std::string c;
  c.reserve(22 + size);
  mcap::put_u16(c, channel_id);
  mcap::put_u32(c, sequence);
  mcap::put_u64(c, log_time);
  mcap::put_u64(c, publish_time);
  c.append(reinterpret_cast<const char*>(data), size);
  if (chunk_.empty()) {
    chunk_start_ = chunk_end_ = log_time;
  }
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  chunk_ += mcap::record(mcap::message, c);
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  if (message_count_ == 0) first_time_ = last_time_ = log_time;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  ++message_count_;
  ++channel_counts_[channel_id];
}

void McapWriter::close_chunk() {
  if (finished_) return;
  if (chunk_.empty()) {  // nothing to write, but what was written goes to the kernel
    if (std::fflush(file_) != 0)
      throw file_error(path_, "flush failed");
    return;
  }
  std::string compressed;
  std::string compression;
  if (options_.zstd_level > 0) {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(),
                                        chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n))
      throw std::runtime_error("recording file " + path_ + ": zstd: " + ZSTD_getErrorName(n));
    compressed.resize(n);
    compression = "zstd";
  } else {
    compressed = chunk_;
  }
  std::string c;
  mcap::put_u64(c, chunk_start_);
  mcap::put_u64(c, chunk_end_);
  mcap::put_u64(c, chunk_.size());
  mcap::put_u32(c, crc32_update(0, chunk_.data(), chunk_.size()));
  mcap::put_string(c, compression);
  mcap::put_u64(c, compressed.size());
  c += compressed;

  ChunkIndex index{chunk_start_, chunk_end_, offset_, 0, {}, 0, compressed.size(), chunk_.size(),
                   compression};
  std::string out = mcap::record(mcap::chunk, c);
  index.length = out.size();
  std::uint64_t at = offset_ + out.size();
  for (const auto& [channel, entries] : chunk_index_) {
    std::string m;
    mcap::put_u16(m, channel);
    mcap::put_u32(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, off] : entries) {
      mcap::put_u64(m, time);
      mcap::put_u64(m, off);
    }
    const std::string r = mcap::record(mcap::message_index, m);
    index.index_offsets[channel] = at;
    index.index_length += r.size();
    at += r.size();
    out += r;
  }
  emit(out);
  if (std::fflush(file_) != 0) throw file_error(path_, "flush failed");
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::finish() {
  if (finished_) return;
  close_chunk();
  std::string d;
  mcap::put_u32(d, data_crc_);
  emit(mcap::record(mcap::data_end, d));
  finished_ = true;

  // The summary, grouped by opcode; each group's place goes into a Summary Offset record.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  std::string offsets;
  auto group = [&](mcap::Op op, const std::string& bytes) {
    if (bytes.empty()) return;
    std::string o;
    mcap::put_u8(o, op);
    mcap::put_u64(o, summary_start + summary.size());
    mcap::put_u64(o, bytes.size());
    offsets += mcap::record(mcap::summary_offset, o);
    summary += bytes;
  };
  std::string schemas, channels, indexes;
  for (const auto& r : schema_records_) schemas += r;
  for (const auto& r : channel_records_) channels += r;
  for (const auto& ci : chunk_indexes_) {
    std::string c;
    mcap::put_u64(c, ci.start_time);
    mcap::put_u64(c, ci.end_time);
    mcap::put_u64(c, ci.offset);
    mcap::put_u64(c, ci.length);
    mcap::put_u32(c, static_cast<std::uint32_t>(ci.index_offsets.size() * 10));
    for (const auto& [channel, off] : ci.index_offsets) {
      mcap::put_u16(c, channel);
      mcap::put_u64(c, off);
    }
    mcap::put_u64(c, ci.index_length);
    mcap::put_string(c, ci.compression);
    mcap::put_u64(c, ci.compressed_size);
    mcap::put_u64(c, ci.uncompressed_size);
    indexes += mcap::record(mcap::chunk_index, c);
  }
  std::string s;
  mcap::put_u64(s, message_count_);
  mcap::put_u16(s, static_cast<std::uint16_t>(schema_records_.size()));
  mcap::put_u32(s, static_cast<std::uint32_t>(channel_records_.size()));
  mcap::put_u32(s, 0);  // attachments
  mcap::put_u32(s, 0);  // metadata
  mcap::put_u32(s, static_cast<std::uint32_t>(chunk_indexes_.size()));
  mcap::put_u64(s, first_time_);
  mcap::put_u64(s, last_time_);
  mcap::put_u32(s, static_cast<std::uint32_t>(channel_counts_.size() * 10));
  for (const auto& [channel, n] : channel_counts_) {
    mcap::put_u16(s, channel);
    mcap::put_u64(s, n);
  }
  group(mcap::schema, schemas);
  group(mcap::channel, channels);
  group(mcap::chunk_index, indexes);
  group(mcap::statistics, mcap::record(mcap::statistics, s));

  const std::uint64_t offsets_start = summary_start + summary.size();
  std::string tail = summary + offsets;
  // Footer: summary_start, summary_offset_start, then the CRC of everything from the summary's
  // start through summary_offset_start.
  std::string f;
  mcap::put_u64(f, summary_start);
  mcap::put_u64(f, offsets_start);
  std::string footer_head;
  mcap::put_u8(footer_head, mcap::footer);
  mcap::put_u64(footer_head, 8 + 8 + 4);
  footer_head += f;
  std::string crc_input = tail + footer_head;
  mcap::put_u32(footer_head, crc32_update(0, crc_input.data(), crc_input.size()));
  emit(tail + footer_head + std::string(mcap::magic, 8));
  if (std::fflush(file_) != 0) throw file_error(path_, "flush failed");
}

}  // namespace imp::logger
