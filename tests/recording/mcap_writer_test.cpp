// The MCAP writer against the specification's conformance vectors (foxglove/mcap,
// tests/conformance/data: NoData, OneMessage and their -st-sum, -ch-chx-mx-st-sum and
// -ch-chx-mx-rch-rsh-st-sum variants): the same records at the same offsets with the same
// CRC-32s; zstd chunks that decompress to records whose CRC matches their chunk's; and a file
// cut off mid-write whose complete chunks still parse.
#include <gtest/gtest.h>
#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <map>
#include <vector>

#include "telemanip/recording/mcap_writer.hpp"

using namespace telemanip::recording;

namespace {
using Bytes = std::vector<std::uint8_t>;

std::uint64_t le(const Bytes& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
  return v;
}

struct RecordAt {
  std::uint8_t opcode;
  std::size_t offset;  // of the opcode
  std::size_t length;  // of the content
};

// Walks the records between the magics; stops at the first that does not fit (a cut-off file).
std::vector<RecordAt> walk(const Bytes& b, std::size_t from = 8, std::size_t to = SIZE_MAX) {
  std::vector<RecordAt> out;
  std::size_t at = from;
  while (at + 9 <= std::min(b.size(), to)) {
    const std::size_t n = le(b, at + 1, 8);
    if (at + 9 + n > std::min(b.size(), to)) break;
    out.push_back({b[at], at, n});
    if (b[at] == 0x02) break;  // Footer
    at += 9 + n;
  }
  return out;
}

const RecordAt* find(const std::vector<RecordAt>& rs, std::uint8_t opcode, int nth = 0) {
  for (const auto& r : rs)
    if (r.opcode == opcode && nth-- == 0) return &r;
  return nullptr;
}

McapOptions conformance(bool chunked, bool summary, bool repeat = false) {
  McapOptions o;
  o.library = "";
  o.chunked = chunked;
  o.compression = Compression::kNone;
  o.message_indexes = chunked;
  o.summary = summary;
  o.repeat_schemas = o.repeat_channels = repeat;
  return o;
}

void one_message(McapWriter& w) {
  const Bytes schema = {4, 5, 6}, data = {1, 2, 3};
  const auto s = w.add_schema("Example", "c", schema);
  const auto c = w.add_channel(s, "example", "a", {{"foo", "bar"}});
  w.write_message(c, 10, 2, 1, data);
}

struct Footer {
  std::uint64_t summary_start, summary_offset_start;
  std::uint32_t crc;
};
Footer footer_of(const Bytes& b) {
  const std::size_t at = b.size() - 8 - 29;
  EXPECT_EQ(b[at], 0x02);
  return {le(b, at + 9, 8), le(b, at + 17, 8), static_cast<std::uint32_t>(le(b, at + 25, 4))};
}
std::uint32_t data_end_crc(const std::vector<RecordAt>& rs, const Bytes& b) {
  const auto* d = find(rs, 0x0F);
  return d ? static_cast<std::uint32_t>(le(b, d->offset + 9, 4)) : 0;
}
}  // namespace

TEST(McapConformance, NoData) {
  VectorSink sink;
  McapWriter(sink, conformance(false, false)).close();
  const Bytes& b = sink.data();
  ASSERT_EQ(b.size(), 75u);  // the vector file's size
  EXPECT_EQ(0, std::memcmp(b.data(), "\x89MCAP0\r\n", 8));
  EXPECT_EQ(0, std::memcmp(b.data() + 67, "\x89MCAP0\r\n", 8));
  const auto rs = walk(b);
  EXPECT_EQ(data_end_crc(rs, b), 3959079795u);
  const Footer f = footer_of(b);
  EXPECT_EQ(f.summary_start, 0u);
  EXPECT_EQ(f.summary_offset_start, 0u);
  EXPECT_EQ(f.crc, 1875167664u);
}

TEST(McapConformance, NoDataWithStatisticsAndSummaryOffsets) {
  VectorSink sink;
  McapWriter(sink, conformance(false, true)).close();
  const Bytes& b = sink.data();
  const auto rs = walk(b);
  EXPECT_EQ(data_end_crc(rs, b), 3959079795u);
  const auto* st = find(rs, 0x0B);
  ASSERT_NE(st, nullptr);
  EXPECT_EQ(st->offset, 38u);
  EXPECT_EQ(st->length + 9, 55u);
  const Footer f = footer_of(b);
  EXPECT_EQ(f.summary_start, 38u);
  EXPECT_EQ(f.summary_offset_start, 93u);
  EXPECT_EQ(f.crc, 430344505u);
}

TEST(McapConformance, OneMessage) {
  VectorSink sink;
  McapWriter w(sink, conformance(false, false));
  one_message(w);
  ASSERT_TRUE(w.close());
  const auto rs = walk(sink.data());
  EXPECT_EQ(data_end_crc(rs, sink.data()), 4213219615u);
  EXPECT_EQ(footer_of(sink.data()).crc, 1875167664u);
}

TEST(McapConformance, OneMessageChunkedIndexedWithStatisticsAndSummary) {
  VectorSink sink;
  McapWriter w(sink, conformance(true, true));
  one_message(w);
  ASSERT_TRUE(w.close());
  const Bytes& b = sink.data();
  const auto rs = walk(b);
  const auto* chunk = find(rs, 0x06);
  const auto* mi = find(rs, 0x07);
  ASSERT_TRUE(chunk && mi);
  EXPECT_EQ(chunk->offset, 25u);
  EXPECT_EQ(chunk->length + 9, 164u);
  EXPECT_EQ(mi->offset, 189u);
  EXPECT_EQ(mi->length + 9, 31u);
  EXPECT_EQ(data_end_crc(rs, b), 1703938896u);
  const auto* st = find(rs, 0x0B);
  const auto* ci = find(rs, 0x08);
  ASSERT_TRUE(st && ci);
  EXPECT_EQ(st->offset, 233u);
  EXPECT_EQ(ci->offset, 298u);
  EXPECT_EQ(ci->length + 9, 83u);
  // The chunk index's fields: start 25, length 164, message index at 189, 31 bytes, 115 bytes.
  EXPECT_EQ(le(b, ci->offset + 9 + 16, 8), 25u);
  EXPECT_EQ(le(b, ci->offset + 9 + 24, 8), 164u);
  EXPECT_EQ(le(b, ci->offset + 9 + 32 + 4 + 2, 8), 189u);
  const Footer f = footer_of(b);
  EXPECT_EQ(f.summary_start, 233u);
  EXPECT_EQ(f.summary_offset_start, 381u);
  EXPECT_EQ(f.crc, 272497481u);
}

TEST(McapConformance, OneMessageWithSchemasAndChannelsRepeatedInTheSummary) {
  VectorSink sink;
  McapWriter w(sink, conformance(true, true, true));
  one_message(w);
  ASSERT_TRUE(w.close());
  const Bytes& b = sink.data();
  const auto rs = walk(b);
  EXPECT_EQ(data_end_crc(rs, b), 1703938896u);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> groups;  // (opcode, start) of each summary offset
  for (const auto& r : rs)
    if (r.opcode == 0x0E) groups.emplace_back(b[r.offset + 9], le(b, r.offset + 10, 8));
  const std::vector<std::pair<std::uint64_t, std::uint64_t>> want = {{3, 233}, {4, 267}, {11, 314}, {8, 379}};
  EXPECT_EQ(groups, want);
  const Footer f = footer_of(b);
  EXPECT_EQ(f.summary_offset_start, 462u);
  EXPECT_EQ(f.crc, 3886418329u);
}

TEST(McapWriter, ZstdChunksDecompressToRecordsTheirCrcVouchesFor) {
  VectorSink sink;
  McapOptions o;
  o.chunk_size = 4096;
  McapWriter w(sink, o);
  const auto s = w.add_schema("s", "jsonschema", Bytes{'{', '}'});
  const auto c = w.add_channel(s, "/t", "json");
  for (std::uint32_t i = 0; i < 2000; ++i) {
    const std::string m = R"({"i":)" + std::to_string(i) + R"(,"gamma_rad":0.125})";
    w.write_message(c, i, 1000 + i, 1000 + i, {reinterpret_cast<const std::uint8_t*>(m.data()), m.size()});
  }
  w.write_metadata("run", {{"object", "box40"}});
  ASSERT_TRUE(w.close());
  const Bytes& b = sink.data();
  const auto rs = walk(b);
  std::size_t messages = 0, chunks = 0;
  for (const auto& r : rs) {
    if (r.opcode != 0x06) continue;
    ++chunks;
    const std::size_t at = r.offset + 9;
    const std::uint64_t uncompressed = le(b, at + 16, 8);
    const auto crc = static_cast<std::uint32_t>(le(b, at + 24, 4));
    const std::size_t clen = le(b, at + 28, 4);
    ASSERT_EQ(std::string(reinterpret_cast<const char*>(&b[at + 32]), clen), "zstd");
    const std::size_t rlen = le(b, at + 32 + clen, 8);
    Bytes records(uncompressed);
    ASSERT_EQ(ZSTD_decompress(records.data(), records.size(), &b[at + 40 + clen], rlen), uncompressed);
    EXPECT_EQ(crc32(0, records.data(), static_cast<uInt>(records.size())), crc);
    EXPECT_LT(rlen * 3, uncompressed);  // at least 3x smaller
    for (const auto& inner : walk(records, 0)) messages += inner.opcode == 0x05;
  }
  EXPECT_EQ(messages, 2000u);
  EXPECT_EQ(chunks, w.counts().chunks);
  EXPECT_GT(chunks, 5u);
  EXPECT_NE(find(rs, 0x0C), nullptr);  // the metadata record
  EXPECT_NE(find(rs, 0x0D), nullptr);  // and its index in the summary
}

TEST(McapWriter, AFileCutOffMidWriteKeepsEveryChunkWrittenBefore) {
  VectorSink sink;
  McapOptions o;
  o.chunk_size = 1024;
  McapWriter w(sink, o);
  const auto c = w.add_channel(0, "/t", "json");
  for (std::uint32_t i = 0; i < 500; ++i) w.write_message(c, i, i, i, Bytes(40, 'x'));
  // What a kill -9 leaves: the bytes flushed so far, the open chunk lost.
  const Bytes cut(sink.data().begin(), sink.data().end() - 7);
  const auto rs = walk(cut);
  std::size_t chunks = 0;
  for (const auto& r : rs) chunks += r.opcode == 0x06;
  EXPECT_GE(chunks + 1, w.counts().chunks);
  EXPECT_GT(chunks, 10u);
}
