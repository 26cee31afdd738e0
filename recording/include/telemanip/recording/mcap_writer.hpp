#pragma once
// An MCAP writer (major version 0, https://mcap.dev/spec), written from the specification:
// the magic, a Header, the data section (Schema, Channel and Message records inside Chunks,
// each Chunk followed by one Message Index per channel it holds; Metadata records outside
// them), Data End with the data section's CRC-32, and a summary section (the Schemas and
// Channels again, Statistics, Metadata Indexes, Chunk Indexes) with its Summary Offsets, so a
// viewer can seek without reading the data; then the Footer with the summary's CRC-32, and the
// magic again. Chunks are closed at chunk_size uncompressed bytes and compressed with zstd
// (libzstd) or stored. A recording cut off (kill -9) keeps every chunk written before.
//
// With chunked = false, summary = false it writes the layout of the specification's
// conformance files without features; tests/recording/mcap_writer_test.cpp reproduces the
// offsets and CRCs of the official conformance vectors this way.
//
// Not thread-safe, and it allocates: it runs on a recorder's own thread, never on a 1 kHz path.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "telemanip/recording/byte_sink.hpp"

namespace telemanip::recording {

enum class Compression { kNone, kZstd };

struct McapOptions {
  std::string profile;  // the Header's profile ("" = none)
  std::string library = "telemanip";
  bool chunked = true;
  std::size_t chunk_size = 1 << 20;  // uncompressed bytes of records before a chunk is closed
  Compression compression = Compression::kZstd;
  bool message_indexes = true;  // a Message Index per channel after each chunk
  bool summary = true;          // Statistics, Chunk and Metadata Indexes, Summary Offsets
  bool repeat_schemas = true;   // the Schemas again in the summary
  bool repeat_channels = true;  // the Channels again in the summary
};

using KeyValues = std::vector<std::pair<std::string, std::string>>;

struct McapCounts {
  std::uint64_t messages = 0;
  std::uint32_t chunks = 0;
  std::uint64_t bytes_written = 0;
  std::uint64_t uncompressed_chunk_bytes = 0;
  std::uint64_t compressed_chunk_bytes = 0;
};

class McapWriter {
 public:
  // Writes the magic and the Header at once.
  McapWriter(ByteSink& sink, McapOptions options = {});
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids start at 1 (a schema id 0 means "no schema").
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::span<const std::uint8_t> data);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const KeyValues& metadata = {});
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, std::span<const std::uint8_t> data);
  void write_metadata(std::string_view name, const KeyValues& metadata);
  // Closes the open chunk and writes Data End, the summary, the Footer and the magic. Returns
  // false when the sink failed at any point. Called by the destructor when not called before.
  bool close();

  bool ok() const { return ok_; }
  const McapCounts& counts() const { return counts_; }

 private:
  struct ChannelInfo {
    std::uint16_t schema_id = 0;
    std::string topic, encoding;
    KeyValues metadata;
  };
  struct SchemaInfo {
    std::string name, encoding;
    std::vector<std::uint8_t> data;
  };
  struct ChunkIndexEntry {
    std::uint64_t start_time, end_time, offset, length, message_index_length, compressed, uncompressed;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> message_index_offsets;
  };
  struct MetadataIndexEntry {
    std::uint64_t offset, length;
    std::string name;
  };

  void emit(std::span<const std::uint8_t> bytes);  // to the file, counted and CRC'd
  // A record into the open chunk (chunked) or the data section.
  void data_record(const std::vector<std::uint8_t>& record);
  void close_chunk();

  ByteSink& sink_;
  McapOptions opt_;
  bool ok_ = true;
  bool closed_ = false;
  std::uint64_t position_ = 0;
  std::uint32_t data_crc_ = 0;
  std::uint32_t summary_crc_ = 0;
  bool in_summary_ = false;
  std::map<std::uint16_t, SchemaInfo> schemas_;
  std::map<std::uint16_t, ChannelInfo> channels_;
  std::vector<std::uint8_t> chunk_;  // the open chunk's uncompressed records
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_message_ = false;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // (log time, offset)
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::vector<MetadataIndexEntry> metadata_indexes_;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts_;
  std::uint64_t message_start_ = 0, message_end_ = 0;
  McapCounts counts_;
};

}  // namespace telemanip::recording
