#include "telemanip/recording/mcap_reader.hpp"

#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "telemanip/common/config_error.hpp"
#include "telemanip/recording/mcap_format.hpp"

namespace telemanip::recording {

namespace {

// A bounds-checked little-endian cursor over one record's content.
class Cursor {
 public:
  Cursor(std::string_view bytes, const std::string& path) : b_(bytes), path_(path) {}
  template <typename T>
  T le() {
    need(sizeof(T));
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<T>(static_cast<T>(static_cast<std::uint8_t>(b_[at_ + i])) << (8 * i));
    at_ += sizeof(T);
    return v;
  }
  std::string_view take(std::size_t n) {
    need(n);
    const auto s = b_.substr(at_, n);
    at_ += n;
    return s;
  }
  std::string_view str() { return take(le<std::uint32_t>()); }
  KeyValues string_map() {
    Cursor m(take(le<std::uint32_t>()), path_);
    KeyValues kv;
    while (!m.done()) {
      std::string k(m.str());
      kv.emplace_back(std::move(k), std::string(m.str()));
    }
    return kv;
  }
  std::string_view rest() { return take(b_.size() - at_); }
  bool done() const { return at_ == b_.size(); }
  std::size_t left() const { return b_.size() - at_; }

 private:
  void need(std::size_t n) const {
    if (b_.size() - at_ < n) throw ConfigError(path_ + ": a damaged MCAP record (it ends early)");
  }
  std::string_view b_;
  std::size_t at_ = 0;
  const std::string& path_;
};

class Reader {
 public:
  // Without f, the chunks (the messages) are skipped unread: metadata only.
  Reader(const std::string& path, const std::function<void(const McapMessageView&)>* f) : path_(path), f_(f) {}

  // Records one after the other; false once Data End is reached.
  bool records(std::string_view bytes, bool top_level, bool allow_truncated) {
    Cursor c(bytes, path_);
    while (!c.done()) {
      if (c.left() < 9) {
        if (allow_truncated) return true;
        throw ConfigError(path_ + ": the MCAP file ends inside a record");
      }
      const auto op = c.le<std::uint8_t>();
      const auto len = c.le<std::uint64_t>();
      if (len > c.left()) {
        if (allow_truncated) return true;
        throw ConfigError(path_ + ": the MCAP file ends inside a record");
      }
      Cursor r(c.take(len), path_);
      if (op == kDataEnd && top_level) {
        summary_.complete = true;
        return false;
      }
      record(op, r);
    }
    return true;
  }
  McapReadSummary& summary() { return summary_; }

 private:
  void record(std::uint8_t op, Cursor& r) {
    switch (op) {
      case kSchema: {
        const auto id = r.le<std::uint16_t>();
        schemas_[id] = std::string(r.str());
        break;
      }
      case kChannel: {
        McapChannelInfo ch;
        ch.id = r.le<std::uint16_t>();
        const auto schema = r.le<std::uint16_t>();
        ch.topic = r.str();
        ch.message_encoding = r.str();
        ch.schema_name = schemas_.count(schema) ? schemas_[schema] : "";
        channels_[ch.id] = ch;
        break;
      }
      case kMessage: {
        const auto id = r.le<std::uint16_t>();
        const auto seq = r.le<std::uint32_t>();
        const auto log = r.le<std::uint64_t>();
        const auto pub = r.le<std::uint64_t>();
        const auto it = channels_.find(id);
        if (it == channels_.end()) throw ConfigError(path_ + ": a message on a channel never defined");
        ++summary_.messages;
        (*f_)(McapMessageView{it->second, seq, log, pub, r.rest()});
        break;
      }
      case kChunk:
        ++summary_.chunks;
        if (f_ != nullptr) chunk(r);
        break;
      case kMetadata: {
        std::string name(r.str());
        summary_.metadata[name] = r.string_map();
        break;
      }
      default:
        break;  // Header, Message Index, Attachments: nothing to replay
    }
  }
  void chunk(Cursor& r) {
    r.le<std::uint64_t>();  // message start time
    r.le<std::uint64_t>();  // message end time
    const auto size = r.le<std::uint64_t>();
    const auto crc = r.le<std::uint32_t>();
    const std::string compression(r.str());
    const auto stored = r.take(r.le<std::uint64_t>());
    std::string_view records_view = stored;
    if (compression == "zstd") {
      plain_.resize(size);
      const std::size_t n = ZSTD_decompress(plain_.data(), size, stored.data(), stored.size());
      if (ZSTD_isError(n) || n != size) throw ConfigError(path_ + ": a zstd chunk does not decompress");
      records_view = plain_;
    } else if (!compression.empty()) {
      throw ConfigError(path_ + ": chunks compressed with '" + compression + "' are not supported (zstd or none)");
    }
    if (crc != 0) {
      const auto got = static_cast<std::uint32_t>(
          crc32(0, reinterpret_cast<const Bytef*>(records_view.data()), static_cast<uInt>(records_view.size())));
      if (got != crc) throw ConfigError(path_ + ": a chunk's CRC does not match its records");
    }
    records(records_view, false, false);  // done before the next chunk reuses plain_
  }

  const std::string& path_;
  const std::function<void(const McapMessageView&)>* f_;
  std::map<std::uint16_t, std::string> schemas_;
  std::map<std::uint16_t, McapChannelInfo> channels_;
  std::string plain_;
  McapReadSummary summary_;
};

}  // namespace

namespace {
McapReadSummary read_file(const std::string& path, const std::function<void(const McapMessageView&)>* f,
                          bool allow_truncated) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot be opened");
  const std::string file{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (file.size() < kMcapMagic.size() || std::memcmp(file.data(), kMcapMagic.data(), kMcapMagic.size()) != 0)
    throw ConfigError(path + ": not an MCAP file (no magic)");
  Reader reader(path, f);
  reader.records(std::string_view(file).substr(kMcapMagic.size()), true, allow_truncated);
  if (!reader.summary().complete && !allow_truncated)
    throw ConfigError(path + ": the MCAP file has no Data End (cut off while it was written?)");
  return std::move(reader.summary());
}
}  // namespace

McapReadSummary read_mcap(const std::string& path, const std::function<void(const McapMessageView&)>& f,
                          bool allow_truncated) {
  return read_file(path, &f, allow_truncated);
}

McapReadSummary read_mcap_metadata(const std::string& path) {
  return read_file(path, nullptr, true);
}

std::string metadata_value(const McapReadSummary& s, const std::string& record, const std::string& key) {
  const auto it = s.metadata.find(record);
  if (it == s.metadata.end()) return "";
  for (const auto& [k, v] : it->second)
    if (k == key) return v;
  return "";
}

}  // namespace telemanip::recording
