#pragma once
// A small MCAP writer (https://mcap.dev/spec, format version 0): schemas and channels at the
// start of the data section, messages in zstd-compressed chunks, each chunk followed by its
// message indexes, then Data End and a summary (schemas, channels, chunk indexes, statistics,
// summary offsets) and the footer. A chunk is written out (and flushed to the kernel) when it
// is closed, so a writer killed with SIGKILL leaves a file that is readable up to its last
// complete chunk (McapReader recovers such a file by scanning). Plain files, no DDS.

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace imp::logger {

struct McapChunkOptions {
  std::uint64_t max_chunk_bytes = 1u << 20;  ///< close a chunk at this much uncompressed data
  int zstd_level = 3;                        ///< zstd compression level (1..19); 0: uncompressed
};

/// One MCAP file. Not thread-safe. Throws std::runtime_error (naming the file) on I/O errors.
class McapWriter {
 public:
  McapWriter(const std::string& path, const std::string& profile, const std::string& library,
             McapChunkOptions options = {});
  /// Finishes the file (finish()) if it was not finished; errors are swallowed here.
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema record, written at once outside any chunk; ids count from 1.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  /// A channel record, written at once outside any chunk; ids count from 1.
  std::uint16_t add_channel(const std::string& topic, std::uint16_t schema_id,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// Appends a message to the open chunk (closing it first when it is full).
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, const std::uint8_t* data, std::size_t size);
  /// Writes out the open chunk (if it holds a message) and its message indexes, and flushes
  /// the file to the kernel.
  void close_chunk();
  /// Closes the chunk, writes Data End, the summary and the footer; the file is complete.
  void finish();

  const std::string& path() const { return path_; }
  /// Bytes in the file plus those of the open chunk (uncompressed): what rotation compares.
  std::uint64_t bytes() const { return offset_ + chunk_.size(); }
  std::uint64_t messages() const { return message_count_; }
  std::uint64_t chunk_bytes() const { return chunk_.size(); }
  std::uint64_t chunks() const { return chunk_indexes_.size(); }  ///< written so far

 private:
  struct ChunkIndex {
    std::uint64_t start_time, end_time, offset, length;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length, compressed_size, uncompressed_size;
    std::string compression;
  };
  void emit(const std::string& bytes);  ///< to the file, updating offset and data CRC

  std::string path_;
  std::FILE* file_ = nullptr;
  McapChunkOptions options_;
  bool finished_ = false;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;  ///< running CRC-32 of everything written before Data End
  std::vector<std::string> schema_records_, channel_records_;

  // The open chunk.
  std::string chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;

  std::vector<ChunkIndex> chunk_indexes_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
};

/// CRC-32 (IEEE 802.3 polynomial, as zlib): `crc` of the bytes so far, updated with `data`.
std::uint32_t crc32_update(std::uint32_t crc, const void* data, std::size_t size);

}  // namespace imp::logger
