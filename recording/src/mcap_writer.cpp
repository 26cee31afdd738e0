#include "telemanip/recording/mcap_writer.hpp"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "telemanip/common/config_error.hpp"
#include "telemanip/recording/mcap_format.hpp"

namespace telemanip::recording {

namespace {
constexpr auto& kMagic = kMcapMagic;

// One record: opcode, u64 content length, content; every integer little-endian, strings and
// byte arrays prefixed with their u32 length, maps with their u32 byte length.
class Record {
 public:
  explicit Record(std::uint8_t opcode) : bytes_(9, 0) { bytes_[0] = opcode; }
  Record& u8(std::uint8_t v) { return le(v, 1); }
  Record& u16(std::uint16_t v) { return le(v, 2); }
  Record& u32(std::uint32_t v) { return le(v, 4); }
  Record& u64(std::uint64_t v) { return le(v, 8); }
  Record& raw(std::span<const std::uint8_t> b) {
    bytes_.insert(bytes_.end(), b.begin(), b.end());
    return *this;
  }
  Record& str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    return raw({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
  }
  Record& bytes32(std::span<const std::uint8_t> b) {
    u32(static_cast<std::uint32_t>(b.size()));
    return raw(b);
  }
  Record& string_map(const KeyValues& kv) {
    const std::size_t at = begin_length();
    for (const auto& [k, v] : kv) str(k).str(v);
    return end_length(at);
  }
  Record& u16_u64_map(const std::vector<std::pair<std::uint16_t, std::uint64_t>>& m) {
    const std::size_t at = begin_length();
    for (const auto& [k, v] : m) u16(k).u64(v);
    return end_length(at);
  }
  std::size_t begin_length() {
    const std::size_t at = bytes_.size();
    u32(0);
    return at;
  }
  Record& end_length(std::size_t at) {
    const auto n = static_cast<std::uint32_t>(bytes_.size() - at - 4);
    for (int i = 0; i < 4; ++i) bytes_[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(n >> (8 * i));
    return *this;
  }
  // The finished record (its length field filled in).
  const std::vector<std::uint8_t>& done() {
    const std::uint64_t n = bytes_.size() - 9;
    for (int i = 0; i < 8; ++i) bytes_[1 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(n >> (8 * i));
    return bytes_;
  }

 private:
  Record& le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  std::vector<std::uint8_t> bytes_;
};

std::uint32_t crc_update(std::uint32_t crc, std::span<const std::uint8_t> b) {
  return static_cast<std::uint32_t>(::crc32(crc, b.data(), static_cast<uInt>(b.size())));
}
}  // namespace

FileSink::FileSink(const std::string& path) : file_(std::fopen(path.c_str(), "wbx")) {
  if (file_ == nullptr) throw ConfigError("--record '" + path + "': " + std::strerror(errno));
}
FileSink::~FileSink() {
  if (file_ != nullptr) std::fclose(file_);
}
bool FileSink::write(std::span<const std::uint8_t> b) {
  if (!failed_ && std::fwrite(b.data(), 1, b.size(), file_) != b.size()) failed_ = true;
  return !failed_;
}
bool FileSink::flush() {
  if (!failed_ && std::fflush(file_) != 0) failed_ = true;
  return !failed_;
}

McapWriter::McapWriter(ByteSink& sink, McapOptions options) : sink_(sink), opt_(std::move(options)) {
  emit(kMagic);
  Record r(kHeader);
  emit(r.str(opt_.profile).str(opt_.library).done());
}

McapWriter::~McapWriter() {
  if (!closed_) close();
}

void McapWriter::emit(std::span<const std::uint8_t> bytes) {
  ok_ = sink_.write(bytes) && ok_;
  position_ += bytes.size();
  counts_.bytes_written += bytes.size();
  if (in_summary_) {
    summary_crc_ = crc_update(summary_crc_, bytes);
  } else {
    data_crc_ = crc_update(data_crc_, bytes);
  }
}

void McapWriter::data_record(const std::vector<std::uint8_t>& record) {
  if (!opt_.chunked) {
    emit(record);
    return;
  }
  chunk_.insert(chunk_.end(), record.begin(), record.end());
  if (chunk_.size() >= opt_.chunk_size) close_chunk();
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                     std::span<const std::uint8_t> data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  schemas_[id] = {std::string(name), std::string(encoding), {data.begin(), data.end()}};
  Record r(kSchema);
  data_record(r.u16(id).str(name).str(encoding).bytes32(data).done());
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic,
                                      std::string_view message_encoding, const KeyValues& metadata) {
  const auto id = static_cast<std::uint16_t>(channels_.size() + 1);
  channels_[id] = {schema_id, std::string(topic), std::string(message_encoding), metadata};
  Record r(kChannel);
  data_record(r.u16(id).u16(schema_id).str(topic).str(message_encoding).string_map(metadata).done());
  return id;
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                               std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  Record r(kMessage);
  const auto& rec = r.u16(channel_id).u32(sequence).u64(log_time_ns).u64(publish_time_ns).raw(data).done();
  if (counts_.messages == 0 || log_time_ns < message_start_) message_start_ = log_time_ns;
  message_end_ = std::max(message_end_, log_time_ns);
  ++counts_.messages;
  ++channel_message_counts_[channel_id];
  if (opt_.chunked) {
    if (!chunk_has_message_ || log_time_ns < chunk_start_) chunk_start_ = log_time_ns;
    chunk_end_ = chunk_has_message_ ? std::max(chunk_end_, log_time_ns) : log_time_ns;
    chunk_has_message_ = true;
    chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  }
  data_record(rec);
}

void McapWriter::write_metadata(std::string_view name, const KeyValues& metadata) {
  if (opt_.chunked) close_chunk();  // Metadata lives outside chunks
  Record r(kMetadata);
  const auto& rec = r.str(name).string_map(metadata).done();
  metadata_indexes_.push_back({position_, rec.size(), std::string(name)});
  emit(rec);
}

void McapWriter::close_chunk() {
  if (chunk_.empty()) return;
  const std::uint32_t uncompressed_crc = crc_update(0, chunk_);
  std::vector<std::uint8_t> compressed;
  std::span<const std::uint8_t> stored = chunk_;
  const bool zstd = opt_.compression == Compression::kZstd;
  if (zstd) {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), 3);
    if (ZSTD_isError(n)) {
      ok_ = false;
      return;
    }
    compressed.resize(n);
    stored = compressed;
  }
  ChunkIndexEntry idx{};
  idx.start_time = chunk_start_;
  idx.end_time = chunk_end_;
  idx.offset = position_;
  idx.uncompressed = chunk_.size();
  idx.compressed = stored.size();
  Record r(kChunk);
  r.u64(chunk_start_).u64(chunk_end_).u64(chunk_.size()).u32(uncompressed_crc).str(zstd ? "zstd" : "");
  r.u64(stored.size()).raw(stored);
  emit(r.done());
  idx.length = position_ - idx.offset;
  const std::uint64_t indexes_start = position_;
  if (opt_.message_indexes) {
    for (const auto& [channel, entries] : chunk_index_) {
      idx.message_index_offsets.emplace_back(channel, position_);
      Record mi(kMessageIndex);
      mi.u16(channel);
      const std::size_t at = mi.begin_length();
      for (const auto& [t, off] : entries) mi.u64(t).u64(off);
      emit(mi.end_length(at).done());
    }
  }
  idx.message_index_length = position_ - indexes_start;
  chunk_indexes_.push_back(std::move(idx));
  ++counts_.chunks;
  counts_.uncompressed_chunk_bytes += chunk_.size();
  counts_.compressed_chunk_bytes += stored.size();
  ok_ = sink_.flush() && ok_;  // a recording cut off keeps every chunk written so far
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_message_ = false;
}

bool McapWriter::close() {
  if (closed_) return ok_;
  closed_ = true;
  close_chunk();
  Record end(kDataEnd);
  emit(end.u32(data_crc_).done());
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  if (opt_.summary) {
    in_summary_ = true;
    summary_start = position_;
    struct Group {
      std::uint8_t opcode;
      std::uint64_t start, length;
    };
    std::vector<Group> groups;
    auto group = [&](std::uint8_t opcode, auto&& write_all) {
      const std::uint64_t start = position_;
      write_all();
      if (position_ > start) groups.push_back({opcode, start, position_ - start});
    };
    if (opt_.repeat_schemas) {
      group(kSchema, [&] {
        for (const auto& [id, s] : schemas_) {
          Record r(kSchema);
          emit(r.u16(id).str(s.name).str(s.encoding).bytes32(s.data).done());
        }
      });
    }
    if (opt_.repeat_channels) {
      group(kChannel, [&] {
        for (const auto& [id, c] : channels_) {
          Record r(kChannel);
          emit(r.u16(id).u16(c.schema_id).str(c.topic).str(c.encoding).string_map(c.metadata).done());
        }
      });
    }
    group(kStatistics, [&] {
      Record r(kStatistics);
      r.u64(counts_.messages).u16(static_cast<std::uint16_t>(schemas_.size()));
      r.u32(static_cast<std::uint32_t>(channels_.size())).u32(0);  // channels, attachments
      r.u32(static_cast<std::uint32_t>(metadata_indexes_.size())).u32(counts_.chunks);
      r.u64(counts_.messages ? message_start_ : 0).u64(counts_.messages ? message_end_ : 0);
      emit(r.u16_u64_map({channel_message_counts_.begin(), channel_message_counts_.end()}).done());
    });
    group(kMetadataIndex, [&] {
      for (const auto& m : metadata_indexes_) {
        Record r(kMetadataIndex);
        emit(r.u64(m.offset).u64(m.length).str(m.name).done());
      }
    });
    group(kChunkIndex, [&] {
      for (const auto& c : chunk_indexes_) {
        Record r(kChunkIndex);
        r.u64(c.start_time).u64(c.end_time).u64(c.offset).u64(c.length).u16_u64_map(c.message_index_offsets);
        r.u64(c.message_index_length).str(opt_.compression == Compression::kZstd ? "zstd" : "");
        emit(r.u64(c.compressed).u64(c.uncompressed).done());
      }
    });
    summary_offset_start = position_;
    for (const auto& g : groups) {
      Record r(kSummaryOffset);
      emit(r.u8(g.opcode).u64(g.start).u64(g.length).done());
    }
  }
  // The summary CRC covers the summary and summary offset sections and the Footer up to its
  // own CRC field (none: it starts from the Footer).
  Record footer(kFooter);
  const auto& f = footer.u64(summary_start).u64(summary_offset_start).u32(0).done();
  in_summary_ = true;
  emit(std::span(f).first(f.size() - 4));
  in_summary_ = false;
  const std::uint32_t crc = summary_crc_;
  const std::array<std::uint8_t, 4> crc_bytes = {static_cast<std::uint8_t>(crc), static_cast<std::uint8_t>(crc >> 8),
                                                 static_cast<std::uint8_t>(crc >> 16),
                                                 static_cast<std::uint8_t>(crc >> 24)};
  emit(crc_bytes);
  emit(kMagic);
  ok_ = sink_.flush() && ok_;
  return ok_;
}

}  // namespace telemanip::recording
