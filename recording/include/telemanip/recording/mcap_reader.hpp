#pragma once
// Reads an MCAP file's data section in order (https://mcap.dev/spec): Schema, Channel and
// Message records, inside zstd or stored Chunks or not, and Metadata records. Each chunk's
// CRC is checked when it has one. For telemanip_replay and the tests; a viewer's seeking
// through the summary is not needed to replay a run from its start. Throws ConfigError with
// one line on a file that is not MCAP, or is damaged before the data ends (a file cut off
// mid-write keeps what its complete records hold: read with allow_truncated).
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "telemanip/recording/mcap_writer.hpp"

namespace telemanip::recording {

struct McapChannelInfo {
  std::uint16_t id = 0;
  std::string topic, message_encoding, schema_name;
};

struct McapMessageView {
  const McapChannelInfo& channel;
  std::uint32_t sequence;
  std::uint64_t log_time_ns, publish_time_ns;
  std::string_view data;
};

struct McapReadSummary {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  bool complete = false;  // the Data End record was reached
  std::map<std::string, KeyValues> metadata;
};

// f(message) for every message in file order.
McapReadSummary read_mcap(const std::string& path, const std::function<void(const McapMessageView&)>& f,
                          bool allow_truncated = false);

// The metadata records alone: the chunks are skipped, not decompressed (messages stays 0).
McapReadSummary read_mcap_metadata(const std::string& path);

// The value of key in a metadata record, or "" if either is absent.
std::string metadata_value(const McapReadSummary& s, const std::string& record, const std::string& key);

}  // namespace telemanip::recording
